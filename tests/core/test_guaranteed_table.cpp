// The midpoint marching-cubes table, checked exhaustively: all 256 corner
// configurations, both ambiguous-face rules and both triangulation policies.
#include "remesh/guaranteed/midpoint_cubes.h"

#include "quality/mesh_quality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

constexpr double kTol = 1e-9;  // degrees; exact right angles count as in bound

using Edge = std::pair<int, int>;  // directed, cube-local codes

bool is_in(int config, int corner) {
  return ((config >> corner) & 1) != 0;
}

bool edge_changes(int config, int e) {
  const auto c = cube_edge_corners(e);
  return is_in(config, c[0]) != is_in(config, c[1]);
}

// Faces 2 * axis + side that a code's point lies on (none for the centre).
std::vector<int> faces_of(int code) {
  std::vector<int> f;
  const Vec3 p = midpoint_cube_vertex(code);
  for (int a = 0; a < 3; ++a) {
    if (p[a] == 0) f.push_back(2 * a);
    if (p[a] == 1) f.push_back(2 * a + 1);
  }
  return f;
}

int common_face(int a, int b) {
  for (int fa : faces_of(a))
    for (int fb : faces_of(b))
      if (fa == fb) return fa;
  return -1;
}

// Directed boundary edges of a case (edges used by one triangle).
std::vector<Edge> boundary_edges(const MidpointCase& c) {
  std::map<Edge, int> directed;
  for (const auto& t : c.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  std::vector<Edge> out;
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) out.push_back(e);
  return out;
}

// The code at the same point translated by -1 along `axis` (face side 1 of
// one cube is face side 0 of the next).
int translated(int code, int axis) {
  Vec3 p = midpoint_cube_vertex(code);
  p[axis] -= 1;
  for (int e = 0; e < 12; ++e)
    if ((midpoint_cube_vertex(e) - p).sqrnorm() < 1e-12) return e;
  return -1;
}

struct TableCase {
  AmbiguousFaceRule rule;
  TriangulationPolicy policy;
};

class GuaranteedTable : public ::testing::TestWithParam<TableCase> {};

TEST_P(GuaranteedTable, EveryTriangleInBound) {
  const MidpointCaseTable table = build_midpoint_case_table(GetParam().rule, GetParam().policy);
  double lo = 180, hi = 0;
  for (int config = 0; config < 256; ++config) {
    const MidpointCase& c = table.cases[config];
    EXPECT_EQ(c.triangles.empty(), config == 0 || config == 255) << "case " << config;
    EXPECT_TRUE(c.in_bound) << "case " << config;
    for (const auto& t : c.triangles) {
      const TriangleAngles a = triangle_angles(
          midpoint_cube_vertex(t[0]), midpoint_cube_vertex(t[1]), midpoint_cube_vertex(t[2]));
      EXPECT_GE(a.min_deg, 30 - kTol) << "case " << config;
      EXPECT_LE(a.max_deg, 90 + kTol) << "case " << config;
      lo = std::min(lo, a.min_deg);
      hi = std::max(hi, a.max_deg);
    }
  }
  std::cout << "table (rule " << int(GetParam().rule) << ", policy " << int(GetParam().policy)
            << "): angles [" << lo << "°, " << hi << "°], " << table.configurations_with_centre
            << " cases use the centre, " << table.configurations_needing_centre
            << " need it, min dihedral " << table.min_dihedral_deg << "°\n";
  EXPECT_NEAR(hi, 90, kTol);  // the case 2 and case 8 quads
  EXPECT_NEAR(table.min_angle_deg, lo, 1e-12);
  if (GetParam().policy == TriangulationPolicy::kBestMinAngle) {
    EXPECT_NEAR(lo, std::atan(1 / std::sqrt(2.0)) * 180 / M_PI, 1e-9);  // 35.26°
  } else {
    EXPECT_GE(lo, 30 - kTol);
  }
  EXPECT_GT(table.min_dihedral_deg, 60);
}

// The centre fan is needed exactly for the regular hexagon (case 9, and case
// 7 on the joined side) and the case-3 hexagon: 8 + 8 + 12 configurations for
// either rule, and there the fan is six equilateral triangles.
TEST_P(GuaranteedTable, CentreFanOnlyForTheHexagons) {
  const MidpointCaseTable table = build_midpoint_case_table(GetParam().rule, GetParam().policy);
  EXPECT_EQ(table.configurations_needing_centre, 28);
  std::ostringstream needing;
  for (int config = 0; config < 256; ++config) {
    const MidpointCase& c = table.cases[config];
    if (!c.needs_centre) continue;
    needing << config << " ";
    EXPECT_EQ(c.centre_fans, 1) << "case " << config;
    int fan = 0;
    for (const auto& t : c.triangles) {
      if (t[0] != kCubeCentre && t[1] != kCubeCentre && t[2] != kCubeCentre) continue;
      ++fan;
      const TriangleAngles a = triangle_angles(
          midpoint_cube_vertex(t[0]), midpoint_cube_vertex(t[1]), midpoint_cube_vertex(t[2]));
      EXPECT_NEAR(a.min_deg, 60, 1e-9) << "case " << config;
      EXPECT_NEAR(a.max_deg, 60, 1e-9) << "case " << config;
    }
    EXPECT_EQ(fan, 6) << "case " << config;
  }
  std::cout << "cases needing the centre fan: " << needing.str() << "\n";
  if (GetParam().policy == TriangulationPolicy::kFewestVertices) {
    EXPECT_EQ(table.configurations_with_centre, 28);
  }
}

// Within one cube the surface is a set of discs whose boundaries run over
// the cube faces: interior edges are used twice in opposite directions, the
// boundary edges lie in a cube face, every sign-changing edge's midpoint is a
// vertex with exactly one boundary edge in and one out (one in each of its
// two faces), nothing else is a vertex, and the centre, when used, is the
// apex of one closed fan.
TEST_P(GuaranteedTable, EachCaseClosedWithinTheCube) {
  const MidpointCaseTable table = build_midpoint_case_table(GetParam().rule, GetParam().policy);
  for (int config = 1; config < 255; ++config) {
    const MidpointCase& c = table.cases[config];
    std::map<Edge, int> directed;
    std::set<int> used;
    for (const auto& t : c.triangles) {
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
      for (int k = 0; k < 3; ++k) {
        ++directed[{t[k], t[(k + 1) % 3]}];
        used.insert(t[k]);
      }
    }
    for (const auto& [e, n] : directed) {
      EXPECT_EQ(n, 1) << "case " << config << ": edge " << e.first << "-" << e.second
                      << " used twice in one direction";
      if (!directed.count({e.second, e.first})) {
        EXPECT_NE(e.first, kCubeCentre);
        EXPECT_NE(e.second, kCubeCentre);
        EXPECT_GE(common_face(e.first, e.second), 0)
            << "case " << config << ": boundary edge off the cube faces";
      } else {
        EXPECT_LT(common_face(e.first, e.second), 0)
            << "case " << config << ": interior edge " << e.first << "-" << e.second
            << " lies in a cube face";
      }
    }
    for (int e = 0; e < 12; ++e) EXPECT_EQ(used.count(e) == 1, edge_changes(config, e));
    std::map<int, int> out_deg, in_deg;
    for (const Edge& b : boundary_edges(c)) {
      ++out_deg[b.first];
      ++in_deg[b.second];
    }
    for (int e = 0; e < 12; ++e) {
      if (!edge_changes(config, e)) continue;
      EXPECT_EQ(out_deg[e], 1) << "case " << config << " edge " << e;
      EXPECT_EQ(in_deg[e], 1) << "case " << config << " edge " << e;
    }
    if (used.count(kCubeCentre)) {
      int fan = 0;
      for (const auto& [e, n] : directed) fan += e.first == kCubeCentre;
      int tris = 0;
      for (const auto& t : c.triangles)
        tris += t[0] == kCubeCentre || t[1] == kCubeCentre || t[2] == kCubeCentre;
      EXPECT_EQ(fan, tris) << "case " << config << ": the centre is not one closed fan";
    }
  }
}

// The boundary edges a case puts on a cube face depend only on that face's
// four corners, and the cube on the other side of the face (any
// configuration agreeing on those corners) puts the same edges there in the
// opposite direction: this is what makes the grid's surface welded, closed
// and consistently oriented.
TEST_P(GuaranteedTable, SharedFacesStitch) {
  const MidpointCaseTable table = build_midpoint_case_table(GetParam().rule, GetParam().policy);
  // Per (config, face): the directed boundary edges in that face.
  std::vector<std::array<std::set<Edge>, 6>> on_face(256);
  for (int config = 0; config < 256; ++config)
    for (const Edge& b : boundary_edges(table.cases[config]))
      on_face[config][common_face(b.first, b.second)].insert(b);
  size_t pairs = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int c1 = 0; c1 < 256; ++c1) {
      for (int c2 = 0; c2 < 256; ++c2) {
        bool agree = true;
        for (int corner = 0; corner < 8 && agree; ++corner)
          if ((corner >> axis) & 1) agree = is_in(c1, corner) == is_in(c2, corner ^ (1 << axis));
        if (!agree) continue;
        ++pairs;
        std::set<Edge> expected;
        for (const Edge& e : on_face[c1][2 * axis + 1])
          expected.insert({translated(e.second, axis), translated(e.first, axis)});
        ASSERT_EQ(expected, on_face[c2][2 * axis])
            << "axis " << axis << ", cases " << c1 << " | " << c2;
      }
    }
  }
  EXPECT_EQ(pairs, 3u * 256 * 16);
}

INSTANTIATE_TEST_SUITE_P(
    Guaranteed, GuaranteedTable,
    ::testing::Values(
        TableCase{AmbiguousFaceRule::kSeparateInside, TriangulationPolicy::kBestMinAngle},
        TableCase{AmbiguousFaceRule::kSeparateInside, TriangulationPolicy::kFewestVertices},
        TableCase{AmbiguousFaceRule::kJoinInside, TriangulationPolicy::kBestMinAngle},
        TableCase{AmbiguousFaceRule::kJoinInside, TriangulationPolicy::kFewestVertices}));

TEST(GuaranteedTableGeometry, EdgeNumberingAndCodes) {
  for (int e = 0; e < 12; ++e) {
    const auto c = cube_edge_corners(e);
    EXPECT_EQ(__builtin_popcount(c[0] ^ c[1]), 1);
    EXPECT_EQ(c[0] ^ c[1], 1 << (e / 4));
    EXPECT_LT(c[0], c[1]);
  }
  EXPECT_EQ(midpoint_cube_vertex(kCubeCentre), Vec3(0.5, 0.5, 0.5));
  EXPECT_EQ(midpoint_cube_vertex(0), Vec3(0.5, 0, 0));
  // One inside corner: an equilateral corner cut, counter-clockwise seen from
  // outside, i.e. its normal points away from the corner.
  const MidpointCase& one = midpoint_case_table(AmbiguousFaceRule::kSeparateInside).cases[1];
  ASSERT_EQ(one.triangles.size(), 1u);
  const auto& t = one.triangles[0];
  const Vec3 a = midpoint_cube_vertex(t[0]), b = midpoint_cube_vertex(t[1]),
             c = midpoint_cube_vertex(t[2]);
  EXPECT_GT(OpenMesh::dot(OpenMesh::cross(b - a, c - a), a), 0);
  EXPECT_NEAR(one.min_angle_deg, 60, 1e-9);
}

}  // namespace
}  // namespace nonobtuse
