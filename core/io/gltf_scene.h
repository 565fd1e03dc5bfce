// Internal to core/io: where a glTF document's scenes draw each mesh. A viewer sees a mesh
// through the world matrices of the nodes that reference it, so the angle bound must hold there
// (pipeline/view_space.h decides the space each unit is remeshed in).
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace nonobtuse {

struct MeshInstances {
  // World matrices of the scene nodes that draw each mesh (index = glTF mesh), in traversal
  // order. Skinned nodes are left out: glTF ignores a skinned node's transform (its joints place
  // the vertices, whose bind pose is the mesh's own space).
  std::vector<std::vector<Eigen::Affine3d>> by_mesh;
  std::vector<std::string> warnings;
};

// Walks every scene (or, without a `scenes` array, every parentless node) from its roots.
// Throws InputError (kMalformed) for a node tree that is no forest: a child out of range, a node
// with two parents or one that is its own ancestor; for a `matrix` that is not 16 numbers or a
// TRS field of the wrong size; kNonFinite for a NaN or Inf in either.
MeshInstances read_mesh_instances(const nlohmann::json& doc, const std::string& name);

}  // namespace nonobtuse
