// Tests of the quality measurement against hand-computed answers, constructed
// grids with known obtuse counts, and the published numbers of a real mesh.
#include "quality/mesh_quality.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>

namespace nonobtuse {
namespace {

using namespace test;

TriangleMesh make_mesh(std::vector<Vec3> positions, std::vector<Triangle> triangles) {
  return TriangleMesh{std::move(positions), std::move(triangles)};
}

// Unit corner tetrahedron, outward CCW: three right isosceles faces and one
// equilateral; edges 1, 1, 1, √2, √2, √2.
TriangleMesh tetrahedron() {
  return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                   {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

size_t histogram_sum(const MeshQuality& q) {
  return std::accumulate(q.angle_histogram.begin(), q.angle_histogram.end(), size_t{0});
}

// --- triangle_angles and the bound predicates

TEST(MeshQualityAngles, Equilateral) {
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0});
  EXPECT_NEAR(a.min_deg, 60, 1e-12);
  EXPECT_NEAR(a.max_deg, 60, 1e-12);
  EXPECT_FALSE(is_obtuse(a.max_deg));
  EXPECT_FALSE(is_below_min(a.min_deg));
}

TEST(MeshQualityAngles, RightIsoscelesIsNotObtuse) {
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(a.min_deg, 45, 1e-12);
  EXPECT_NEAR(a.max_deg, 90, 1e-12);
  EXPECT_FALSE(is_obtuse(a.max_deg));
  EXPECT_FALSE(is_below_min(a.min_deg));
}

TEST(MeshQualityAngles, RightAnglesFromFloatCoordinatesAreNotObtuse) {
  // Axis-aligned legs stay exactly perpendicular after float rounding; what is
  // left is the rounding of atan2 and of the degree conversion.
  const float xs[] = {0.1f, 0.3f, 1.7f, 1e-3f, 12345.678f};
  for (float x0 : xs) {
    for (float len : xs) {
      const double x = x0, y = 0.7f, l = len, h = 0.3f;
      const auto a = triangle_angles({x, y, 0}, {x + l, y, 0}, {x, y + h, 0});
      EXPECT_FALSE(is_obtuse(a.max_deg)) << std::setprecision(17) << a.max_deg;
      const auto r = triangle_angles({x + l, y + h, 0}, {x, y + h, 0}, {x + l, y, 0});
      EXPECT_FALSE(is_obtuse(r.max_deg)) << std::setprecision(17) << r.max_deg;
    }
  }
  // A right angle rotated out of the axes, computed in double.
  const double c = std::cos(0.3), s = std::sin(0.3);
  const auto a = triangle_angles({0, 0, 0}, {2 * c, 2 * s, 0}, {-s, c, 0});
  EXPECT_NEAR(a.max_deg, 90, 1e-9);
  EXPECT_FALSE(is_obtuse(a.max_deg));
}

TEST(MeshQualityAngles, HundredDegreesIsObtuse) {
  const double t = 100 * M_PI / 180;
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {std::cos(t), std::sin(t), 0});
  EXPECT_NEAR(a.max_deg, 100, 1e-10);
  EXPECT_NEAR(a.min_deg, 40, 1e-10);
  EXPECT_TRUE(is_obtuse(a.max_deg));
  EXPECT_FALSE(is_below_min(a.min_deg));
  EXPECT_FALSE(is_obtuse(a.max_deg, 100.0));  // θmax is configurable
}

TEST(MeshQualityAngles, TwentyDegreesIsBelowMin) {
  // Isosceles with apex 20°: base angles 80°.
  const double t = 20 * M_PI / 180;
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {std::cos(t), std::sin(t), 0});
  EXPECT_NEAR(a.min_deg, 20, 1e-10);
  EXPECT_NEAR(a.max_deg, 80, 1e-10);
  EXPECT_TRUE(is_below_min(a.min_deg));
  EXPECT_FALSE(is_below_min(a.min_deg, 20.0));
  EXPECT_FALSE(is_obtuse(a.max_deg));
}

TEST(MeshQualityAngles, ToleranceIsOneMicroDegree) {
  EXPECT_FALSE(is_obtuse(90 + 0.5e-6));
  EXPECT_TRUE(is_obtuse(90 + 2e-6));
  EXPECT_FALSE(is_below_min(30 - 0.5e-6));
  EXPECT_TRUE(is_below_min(30 - 2e-6));
}

TEST(MeshQualityAngles, DegenerateIsZeroAnd180) {
  const Vec3 p{0.2, 0.4, 0.6};
  for (const auto& a : {triangle_angles(p, p, {1, 0, 0}),                  // repeated vertex
                        triangle_angles(p, p, p),                          // a point
                        triangle_angles({0, 0, 0}, {1, 0, 0}, {2, 0, 0}),  // collinear
                        triangle_angles({0, 0, 0}, {3, 3, 3}, {1, 1, 1}),
                        triangle_angles({0, 0, 0}, {1, 0, 0}, {NAN, 0, 0})}) {
    EXPECT_EQ(a.min_deg, 0);
    EXPECT_EQ(a.max_deg, 180);
    EXPECT_TRUE(is_obtuse(a.max_deg));
    EXPECT_TRUE(is_below_min(a.min_deg));
  }
}

TEST(MeshQualityAngles, NeedleIsThinNotDegenerate) {
  // |cross| = 1e-6 >> 1e-14 * 1^2: a real sliver whose angles atan2 still resolves.
  const auto a = triangle_angles({0, 0, 0}, {1, 0, 0}, {0.5, 1e-6, 0});
  EXPECT_NEAR(a.min_deg, std::atan(2e-6) * 180 / M_PI, 1e-12);
  EXPECT_NEAR(a.max_deg, 180 - 2 * std::atan(2e-6) * 180 / M_PI, 1e-9);
  EXPECT_LT(a.max_deg, 180);
  EXPECT_GT(a.min_deg, 0);
}

TEST(MeshQualityAngles, ScaleFree) {
  for (double s : {1e-9, 1.0, 1e9}) {
    const auto a = triangle_angles({0, 0, 0}, {s, 0, 0}, {0, s, 0});
    EXPECT_NEAR(a.max_deg, 90, 1e-12) << s;
    EXPECT_NEAR(a.min_deg, 45, 1e-12) << s;
  }
}

// --- measure_quality on hand-built meshes

TEST(MeshQuality, EmptyMesh) {
  const MeshQuality q = measure_quality(TriangleMesh{});
  EXPECT_EQ(q.vertices, 0u);
  EXPECT_EQ(q.faces, 0u);
  EXPECT_EQ(q.components, 0u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.boundary_loops, 0u);
  EXPECT_EQ(q.euler_characteristic, 0);
  EXPECT_EQ(q.min_angle_deg, 0);
  EXPECT_EQ(q.max_angle_deg, 0);
  EXPECT_EQ(q.mean_min_angle_deg, 0);
  EXPECT_EQ(q.triangles_outside_bound, 0u);
  EXPECT_EQ(histogram_sum(q), 0u);
  EXPECT_TRUE(q.valence_histogram.empty());
  EXPECT_EQ(q.edge_length.min, 0);
  EXPECT_EQ(q.edge_length.max, 0);
  EXPECT_EQ(q.area, 0);
  EXPECT_EQ(q.bbox_diagonal, 0);
  EXPECT_TRUE(q.bound_met());
  EXPECT_TRUE(faces_outside_bound(TriangleMesh{}).empty());
}

TEST(MeshQuality, PositionsWithoutFacesAreAllUnreferenced) {
  const MeshQuality q = measure_quality(make_mesh({{0, 0, 0}, {1, 2, 3}}, {}));
  EXPECT_EQ(q.vertices, 2u);
  EXPECT_EQ(q.unreferenced_vertices, 2u);
  EXPECT_EQ(q.bbox_diagonal, 0);
  EXPECT_TRUE(q.bound_met());
}

TEST(MeshQuality, Tetrahedron) {
  const MeshQuality q = measure_quality(tetrahedron());
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.vertices, 4u);
  EXPECT_EQ(q.unreferenced_vertices, 0u);
  EXPECT_EQ(q.faces, 4u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.boundary_loops, 0u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.non_manifold_vertices, 0u);
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 2);
  EXPECT_EQ(q.degenerate_faces, 0u);
  EXPECT_NEAR(q.min_angle_deg, 45, 1e-12);
  EXPECT_NEAR(q.max_angle_deg, 90, 1e-12);
  EXPECT_NEAR(q.mean_min_angle_deg, (3 * 45 + 60) / 4.0, 1e-12);
  EXPECT_EQ(q.obtuse_triangles, 0u);
  EXPECT_EQ(q.triangles_below_min_angle, 0u);
  EXPECT_TRUE(q.bound_met());
  EXPECT_EQ(q.valence_histogram, (std::map<size_t, size_t>{{3, 4}}));
  EXPECT_DOUBLE_EQ(q.edge_length.min, 1);
  EXPECT_DOUBLE_EQ(q.edge_length.max, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(q.edge_length.mean, (3 + 3 * std::sqrt(2.0)) / 6);
  EXPECT_DOUBLE_EQ(q.area, 1.5 + std::sqrt(3.0) / 2);
  EXPECT_EQ(q.bbox_min, Vec3(0, 0, 0));
  EXPECT_EQ(q.bbox_max, Vec3(1, 1, 1));
  EXPECT_DOUBLE_EQ(q.bbox_diagonal, std::sqrt(3.0));
  // 45° corners x6 in [40,50), 90° x3 in [90,100), 60° x3 in [60,70).
  std::array<size_t, 18> expected{};
  expected[4] = 6;
  expected[9] = 3;
  expected[6] = 3;
  EXPECT_EQ(q.angle_histogram, expected);
}

TEST(MeshQuality, FlippedFaceInClosedMesh) {
  TriangleMesh m = tetrahedron();
  std::swap(m.triangles[3][1], m.triangles[3][2]);
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.inconsistently_oriented_edges, 3u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.euler_characteristic, 2);
}

TEST(MeshQuality, SingleTriangle) {
  const MeshQuality q = measure_quality(make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}));
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.boundary_edges, 3u);
  EXPECT_EQ(q.boundary_loops, 1u);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 1);
  EXPECT_EQ(q.non_manifold_vertices, 0u);
  EXPECT_EQ(q.valence_histogram, (std::map<size_t, size_t>{{2, 3}}));
  EXPECT_DOUBLE_EQ(q.area, 0.5);
  EXPECT_EQ(histogram_sum(q), 3u);
  EXPECT_TRUE(q.bound_met());
}

TEST(MeshQuality, TwoSeparateTriangles) {
  const MeshQuality q = measure_quality(make_mesh(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}}, {{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(q.components, 2u);
  EXPECT_EQ(q.boundary_edges, 6u);
  EXPECT_EQ(q.boundary_loops, 2u);
  EXPECT_EQ(q.euler_characteristic, 2);
  EXPECT_EQ(q.bbox_max, Vec3(6, 1, 0));
}

TEST(MeshQuality, UnreferencedVertex) {
  const MeshQuality q =
      measure_quality(make_mesh({{0, 0, 0}, {1, 0, 0}, {9, 9, 9}, {0, 1, 0}}, {{0, 1, 3}}));
  EXPECT_EQ(q.vertices, 4u);
  EXPECT_EQ(q.unreferenced_vertices, 1u);
  EXPECT_EQ(q.euler_characteristic, 1);  // counts referenced vertices only
  EXPECT_EQ(q.bbox_max, Vec3(1, 1, 0));  // the unreferenced (9,9,9) is not in the box
  EXPECT_EQ(q.valence_histogram, (std::map<size_t, size_t>{{2, 3}}));
}

TEST(MeshQuality, ThreeTrianglesOnOneEdge) {
  const MeshQuality q =
      measure_quality(make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                                {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.non_manifold_edges, 1u);
  EXPECT_EQ(q.non_manifold_vertices, 0u);  // reported on the edge, not again on its ends
  EXPECT_EQ(q.boundary_edges, 6u);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 5 - 7 + 3);
}

TEST(MeshQuality, BowTie) {
  const MeshQuality q = measure_quality(make_mesh(
      {{0, 0, 0}, {-1, -1, 0}, {-1, 1, 0}, {1, 1, 0}, {1, -1, 0}}, {{0, 2, 1}, {0, 4, 3}}));
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.non_manifold_vertices, 1u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.boundary_edges, 6u);
  EXPECT_EQ(q.boundary_loops, 2u);  // the pinch vertex separates the two loops
  EXPECT_EQ(q.components, 1u);      // faces connect through the shared vertex
  EXPECT_EQ(q.euler_characteristic, 1);
  EXPECT_EQ(q.valence_histogram, (std::map<size_t, size_t>{{2, 4}, {4, 1}}));
}

TEST(MeshQuality, ClosedFansAroundAPinchVertex) {
  // Two tetrahedra glued at one vertex: each fan is closed, still a bow-tie.
  TriangleMesh m = tetrahedron();
  const TriangleMesh t = tetrahedron();
  for (size_t i = 1; i < 4; ++i) m.positions.push_back(-t.positions[i]);
  auto id = [](uint32_t v) { return v == 0 ? 0u : v + 3; };
  for (const Triangle& f : t.triangles) m.triangles.push_back({id(f[0]), id(f[1]), id(f[2])});
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.non_manifold_vertices, 1u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 7 - 12 + 8);
}

TEST(MeshQuality, DegenerateFaces) {
  const MeshQuality q = measure_quality(
      make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 0, 1},  // repeated index
                                                               {0, 1, 2},  // collinear
                                                               {0, 1, 3}}));
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.degenerate_faces, 2u);
  EXPECT_EQ(q.min_angle_deg, 0);
  EXPECT_EQ(q.max_angle_deg, 180);
  EXPECT_EQ(q.obtuse_triangles, 2u);
  EXPECT_EQ(q.triangles_below_min_angle, 2u);
  EXPECT_EQ(q.triangles_outside_bound, 2u);
  EXPECT_FALSE(q.bound_met());
  EXPECT_EQ(histogram_sum(q), 9u);
  EXPECT_EQ(q.angle_histogram[0], 4u);
  EXPECT_EQ(q.angle_histogram[17], 2u);
  EXPECT_NEAR(q.area, 0.5, 1e-15);
  EXPECT_EQ(q.non_manifold_vertices, 0u);  // the repeated corner is one corner
  EXPECT_EQ(faces_outside_bound(make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}},
                                          {{0, 0, 1}, {0, 1, 2}, {0, 1, 3}})),
            (std::vector<uint32_t>{0, 1}));
}

// --- grids with known counts

TEST(MeshQuality, RightTriangleGridHasNoObtuseTriangles) {
  const int n = 8;
  // 1x3 rectangles: 90°, atan(3) = 71.57°, atan(1/3) = 18.43°.
  const MeshQuality q = measure_quality(sheared_grid(n, 1, 3, 0, [](int, int) { return true; }));
  SCOPED_TRACE(::testing::PrintToString(q));
  EXPECT_EQ(q.faces, size_t(2 * n * n));
  EXPECT_EQ(q.obtuse_triangles, 0u);
  EXPECT_EQ(q.triangles_below_min_angle, q.faces);
  EXPECT_NEAR(q.max_angle_deg, 90, 1e-12);
  EXPECT_NEAR(q.min_angle_deg, std::atan(1.0 / 3) * 180 / M_PI, 1e-12);
  EXPECT_EQ(q.angle_histogram[1], q.faces);
  EXPECT_EQ(q.angle_histogram[7], q.faces);
  EXPECT_EQ(q.angle_histogram[9], q.faces);
  EXPECT_EQ(histogram_sum(q), 3 * q.faces);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.boundary_edges, size_t(4 * n));
  EXPECT_EQ(q.boundary_loops, 1u);
  EXPECT_EQ(q.euler_characteristic, 1);
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u);
  EXPECT_DOUBLE_EQ(q.area, 3.0 * n * n);
  EXPECT_DOUBLE_EQ(q.edge_length.min, 1);
  EXPECT_DOUBLE_EQ(q.edge_length.max, std::sqrt(10.0));
  // Interior vertices: 6 neighbours; corners 2 or 3; other boundary vertices 4.
  EXPECT_EQ(q.valence_histogram.at(6), size_t((n - 1) * (n - 1)));
  EXPECT_EQ(q.valence_histogram.at(4), size_t(4 * (n - 1)));
  EXPECT_EQ(q.valence_histogram.at(3), 2u);
  EXPECT_EQ(q.valence_histogram.at(2), 2u);
}

TEST(MeshQuality, FloatRoundedRightTriangleGridHasNoObtuseTriangles) {
  // Coordinates through float32 storage (as glTF keeps them), axis-aligned:
  // right angles survive exactly. The round trip goes through a float array on
  // purpose: GCC 12.2's SLP vectorizer drops the rounding of an in-place
  // `p[k] = static_cast<float>(p[k] + c)` on doubles at -O2/-O3.
  TriangleMesh m = sheared_grid(10, 0.1, 0.3, 0, [](int, int) { return true; });
  std::vector<std::array<float, 3>> stored;
  for (const Vec3& p : m.positions) {
    stored.push_back({static_cast<float>(p[0] + 0.123), static_cast<float>(p[1] + 0.123),
                      static_cast<float>(p[2] + 0.123)});
  }
  for (size_t v = 0; v < stored.size(); ++v) {
    m.positions[v] = Vec3(stored[v][0], stored[v][1], stored[v][2]);
  }
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.obtuse_triangles, 0u);
  EXPECT_EQ(q.angle_histogram[9], q.faces);  // every right angle in [90, 100)
}

TEST(MeshQuality, ShearedGridHasKnownObtuseCount) {
  // Cells are parallelograms spanned by (1,0) and (0.5,1). Split along the long
  // diagonal, both halves are 116.57°, 33.69°, 29.74°; along the short one
  // 63.43°, 63.43°, 53.13°. A checkerboard of the two splits:
  const int n = 5;
  const MeshQuality q =
      measure_quality(sheared_grid(n, 1, 1, 0.5, [](int i, int j) { return (i + j) % 2 == 0; }));
  SCOPED_TRACE(::testing::PrintToString(q));
  const size_t long_cells = (n * n + 1) / 2;
  EXPECT_EQ(q.obtuse_triangles, 2 * long_cells);
  EXPECT_NEAR(q.max_angle_deg, 180 - std::atan2(1, 0.5) * 180 / M_PI, 1e-10);
  EXPECT_EQ(q.triangles_below_min_angle, 2 * long_cells);  // the long split's 29.74° corner
  EXPECT_EQ(q.triangles_outside_bound, 2 * long_cells);
  EXPECT_EQ(
      faces_outside_bound(sheared_grid(n, 1, 1, 0.5, [](int i, int j) { return (i + j) % 2 == 0; }))
          .size(),
      2 * long_cells);
  EXPECT_EQ(histogram_sum(q), 3 * q.faces);
  EXPECT_EQ(q.euler_characteristic, 1);
  EXPECT_EQ(q.boundary_loops, 1u);
  EXPECT_FALSE(q.bound_met());

  // All short diagonals: every triangle inside [30°, 90°].
  const MeshQuality good =
      measure_quality(sheared_grid(n, 1, 1, 0.5, [](int, int) { return false; }));
  EXPECT_EQ(good.obtuse_triangles, 0u);
  EXPECT_EQ(good.triangles_below_min_angle, 0u);
  EXPECT_TRUE(good.bound_met());
  EXPECT_NEAR(good.min_angle_deg, 180 - 2 * std::atan2(1, 0.5) * 180 / M_PI, 1e-10);
}

TEST(MeshQuality, FacesOutsideBoundAreSortedAndMatchCounts) {
  const TriangleMesh m =
      sheared_grid(6, 1, 1, 0.5, [](int i, int j) { return (i * 7 + j * 3) % 4 == 0; });
  const std::vector<uint32_t> out = faces_outside_bound(m);
  EXPECT_TRUE(std::is_sorted(out.begin(), out.end()));
  EXPECT_EQ(out.size(), measure_quality(m).triangles_outside_bound);
  for (uint32_t f : out) {
    const Triangle& t = m.triangles[f];
    const auto a = triangle_angles(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
    EXPECT_TRUE(is_obtuse(a.max_deg) || is_below_min(a.min_deg));
  }
}

TEST(MeshQuality, OptionsAreRecordedAndApplied) {
  const TriangleMesh m = sheared_grid(4, 1, 3, 0, [](int, int) { return true; });
  const MeshQuality q = measure_quality(m, {.min_angle_deg = 15, .max_angle_deg = 85});
  EXPECT_EQ(q.min_angle_bound_deg, 15);
  EXPECT_EQ(q.max_angle_bound_deg, 85);
  EXPECT_EQ(q.triangles_below_min_angle, 0u);
  EXPECT_EQ(q.obtuse_triangles, q.faces);  // "obtuse" means above θmax
}

TEST(MeshQuality, PrintsOneLine) {
  std::ostringstream s;
  s << std::hex << measure_quality(tetrahedron());
  const std::string line = s.str();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_NE(line.find("F=4"), std::string::npos) << line;  // decimal despite std::hex
  EXPECT_NE(line.find("euler=2"), std::string::npos) << line;
  EXPECT_NE(line.find("bound met"), std::string::npos) << line;
}

// Its time is bench material (it ran in about 0.3 s here); this checks the counts at that size.
TEST(MeshQuality, MillionFacesAreCounted) {
  const int n = 708;  // 2 * 708^2 = 1,002,528 faces
  const TriangleMesh m = sheared_grid(n, 1, 1, 0.5, [](int i, int j) { return (i + j) % 2 == 0; });
  const auto start = std::chrono::steady_clock::now();
  const MeshQuality q = measure_quality(m);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[ measure  ] " << q.faces << " faces in " << seconds * 1e3 << " ms\n";
  EXPECT_EQ(q.obtuse_triangles, 2 * size_t((n * n + 1) / 2));
  EXPECT_EQ(q.euler_characteristic, 1);
  EXPECT_EQ(q.boundary_loops, 1u);
  EXPECT_EQ(q.boundary_edges, size_t(4 * n));
}

// --- real data: published numbers of /work/shared/meshes/README.md

TEST(MeshQuality, SpotMatchesPublishedNumbers) {
  const TriangleMesh m = read_shared_obj("spot");
  const MeshQuality q = measure_quality(m);
  std::cout << "[ spot     ] " << q << "\n"
            << "[ spot     ] min " << std::setprecision(8) << q.min_angle_deg << "°, max "
            << q.max_angle_deg << "°, below 30°: " << q.triangles_below_min_angle << " ("
            << 100.0 * q.triangles_below_min_angle / q.faces << " %)\n";
  EXPECT_EQ(q.vertices, 2930u);
  EXPECT_EQ(q.unreferenced_vertices, 0u);
  EXPECT_EQ(q.faces, 5856u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.boundary_loops, 0u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.non_manifold_vertices, 0u);
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(q.degenerate_faces, 0u);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 2);
  EXPECT_NEAR(q.min_angle_deg, 10.21, 0.005);
  EXPECT_NEAR(q.max_angle_deg, 131.72, 0.005);
  EXPECT_EQ(q.obtuse_triangles, 851u);
  EXPECT_GE(q.triangles_below_min_angle, 950u);
  EXPECT_LE(q.triangles_below_min_angle, 960u);
  EXPECT_EQ(histogram_sum(q), 3 * q.faces);
  size_t valence_total = 0;
  for (const auto& [valence, count] : q.valence_histogram) valence_total += count;
  EXPECT_EQ(valence_total, 2930u);
  EXPECT_EQ(faces_outside_bound(m).size(), q.triangles_outside_bound);
}

}  // namespace
}  // namespace nonobtuse
