// Vertex normals of an indexed triangle mesh, for the writers (glTF NORMAL, Draco) and anyone
// who needs a per-vertex direction.
#pragma once

#include "mesh/triangle_mesh.h"

#include <vector>

namespace nonobtuse {

// Area-weighted unit vertex normals, one per position; (0, 0, 1) where no face gives a
// direction (unreferenced vertices, only degenerate faces around).
std::vector<Vec3> vertex_normals(const TriangleMesh& mesh);

}  // namespace nonobtuse
