#include "mesh/affine_transform.h"

namespace nonobtuse {

void transform_positions(std::vector<Vec3>& positions, size_t begin, size_t end,
                         const Eigen::Affine3d& a) {
  for (size_t i = begin; i < end; ++i) {
    const Eigen::Vector3d q =
        a * Eigen::Vector3d(positions[i][0], positions[i][1], positions[i][2]);
    positions[i] = Vec3(q[0], q[1], q[2]);
  }
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3d& a) {
  TriangleMesh out = mesh;
  transform_positions(out.positions, 0, out.positions.size(), a);
  return out;
}

}  // namespace nonobtuse
