// The indexed triangle mesh that flows between core/io, core/quality and the
// remeshers: positions in double precision and triangles as vertex triples.
#pragma once

#include <OpenMesh/Core/Geometry/VectorT.hh>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace nonobtuse {

using Vec3 = OpenMesh::Vec3d;
using Triangle = std::array<uint32_t, 3>;
// An edge named by its two end positions, not by vertex indices, so that a stage that renumbers
// vertices (repair, conversion to a halfedge mesh) cannot misplace it.
using Segment = std::array<Vec3, 2>;

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
};

// Zero area, as every stage counts it: relative to the squared longest edge,
// so the test is scale-free; 1e-14 sits two orders above double rounding of
// the cross product (~1e-16 relative), so rounding noise on an exactly
// collinear triple never reads as a sliver.
inline constexpr double kDegenerateCrossRel = 1e-14;

// Whether (a, b, c) has no area: a zero-length edge, |e1 x e2| <= 1e-14 *
// longest^2 at the corner opposite the longest edge (the least cancellation),
// or a non-finite coordinate.
inline bool is_degenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const double l_ab = ab.sqrnorm(), l_bc = bc.sqrnorm(), l_ca = ca.sqrnorm();
  double longest = l_bc;
  Vec3 u = ab, v = -ca;  // the corner at a, opposite bc
  if (l_ca > longest) longest = l_ca, u = bc, v = -ab;
  if (l_ab > longest) longest = l_ab, u = ca, v = -bc;
  return l_ab == 0 || l_bc == 0 || l_ca == 0 || !((u % v).norm() > kDegenerateCrossRel * longest);
}

// The angle between a and b in radians, [0, π]: atan2 of |a x b| and a . b, exact near 0 and π
// where acos of the cosine loses digits.
inline double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2((a % b).norm(), a | b);
}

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
