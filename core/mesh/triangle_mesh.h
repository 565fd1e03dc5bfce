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

}  // namespace nonobtuse
