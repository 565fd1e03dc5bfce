// Vec3 (OpenMesh, the meshes') <-> Eigen (the QP's) for the guaranteed
// method's stages, which move between the two at every vertex.
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Core>

namespace nonobtuse {

inline Eigen::Vector3d to_eigen(const Vec3& p) {
  return {p[0], p[1], p[2]};
}
inline Vec3 to_vec3(const Eigen::Vector3d& p) {
  return {p[0], p[1], p[2]};
}

}  // namespace nonobtuse
