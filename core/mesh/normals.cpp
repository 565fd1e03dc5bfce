#include "mesh/normals.h"

#include <cmath>

namespace nonobtuse {

std::vector<Vec3> vertex_normals(const TriangleMesh& mesh) {
  std::vector<Vec3> normals(mesh.positions.size(), Vec3(0, 0, 0));
  for (const Triangle& t : mesh.triangles) {
    const Vec3& a = mesh.positions[t[0]];
    const Vec3 n = OpenMesh::cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a);
    for (uint32_t v : t) normals[v] += n;  // |n| = twice the area: area weighting for free
  }
  for (Vec3& n : normals) {
    const double len = n.norm();
    n = (len > 0 && std::isfinite(len)) ? n / len : Vec3(0, 0, 1);
  }
  return normals;
}

}  // namespace nonobtuse
