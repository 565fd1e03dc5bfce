// The indexed triangle mesh that flows between core/io, core/quality and the
// remeshers: positions in double precision and triangles as vertex triples.
#pragma once

#include <OpenMesh/Core/Geometry/VectorT.hh>

#include <array>
#include <cstdint>
#include <vector>

namespace nonobtuse {

using Vec3 = OpenMesh::Vec3d;
using Triangle = std::array<uint32_t, 3>;

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
};

// Appends `from` to `to` as a separate part (its indices offset).
inline void append(TriangleMesh& to, const TriangleMesh& from) {
  const uint32_t offset = static_cast<uint32_t>(to.positions.size());
  to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
  to.triangles.reserve(to.triangles.size() + from.triangles.size());
  for (const Triangle& t : from.triangles) {
    to.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
}

// 1 for each vertex some triangle uses, 0 for the others.
inline std::vector<uint8_t> referenced_vertices(const TriangleMesh& mesh) {
  std::vector<uint8_t> used(mesh.positions.size(), 0);
  for (const Triangle& t : mesh.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  return used;
}

}  // namespace nonobtuse
