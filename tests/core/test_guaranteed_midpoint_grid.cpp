// Midpoint marching cubes on whole grids: random flags, spheres, tori and the
// ambiguous configurations give closed, consistently oriented 2-manifolds
// with the expected Euler characteristic and every angle in [30°, 90°].
#include "remesh/guaranteed/midpoint_cubes.h"

#include "quality/mesh_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace nonobtuse {
namespace {

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles)
    v += OpenMesh::dot(m.positions[t[0]], OpenMesh::cross(m.positions[t[1]], m.positions[t[2]]));
  return v / 6;
}

VoxelGrid grid_from(int n, double h, const std::function<bool(const Vec3&)>& inside) {
  VoxelGrid g(Vec3(-0.5 * h * (n - 1)), h, {n, n, n});
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) g.set(i, j, k, inside(g.point(i, j, k)));
  return g;
}

void expect_closed_manifold_in_bound(const TriangleMesh& m, const char* what) {
  const MeshQuality q = measure_quality(m);
  EXPECT_GT(q.faces, 0u) << what;
  EXPECT_EQ(q.boundary_edges, 0u) << what << ": " << q;
  EXPECT_EQ(q.non_manifold_edges, 0u) << what << ": " << q;
  EXPECT_EQ(q.non_manifold_vertices, 0u) << what << ": " << q;
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u) << what << ": " << q;
  EXPECT_EQ(q.unreferenced_vertices, 0u) << what;
  EXPECT_EQ(q.degenerate_faces, 0u) << what;
  EXPECT_EQ(q.triangles_outside_bound, 0u) << what << ": " << q;
  EXPECT_GE(q.min_angle_deg, 30 - 1e-9) << what;
  EXPECT_LE(q.max_angle_deg, 90 + 1e-9) << what;
  EXPECT_GT(signed_volume(m), 0) << what << ": not oriented outwards";
}

struct Variant {
  AmbiguousFaceRule rule;
  TriangulationPolicy policy;
};
class GuaranteedMidpointGrid : public ::testing::TestWithParam<Variant> {
 protected:
  MidpointCubesOptions options() const {
    return {.ambiguous_faces = GetParam().rule, .policy = GetParam().policy};
  }
};

TEST_P(GuaranteedMidpointGrid, RandomGridsAreClosedManifolds) {
  std::mt19937 rng(20240611);
  for (double p : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    std::bernoulli_distribution coin(p);
    VoxelGrid g(Vec3(0, 0, 0), 0.1, {20, 20, 20});
    for (auto& v : g.inside) v = coin(rng);
    MidpointCubesReport report;
    const TriangleMesh m = extract_midpoint_surface(g, options(), &report);
    expect_closed_manifold_in_bound(m, "random grid");
    EXPECT_EQ(report.faces, m.triangles.size());
    EXPECT_TRUE(report.warnings.empty()) << report;
    if (GetParam().policy == TriangulationPolicy::kBestMinAngle) {
      EXPECT_GE(measure_quality(m).min_angle_deg, 35.26 - 1e-3);
    }
  }
}

TEST_P(GuaranteedMidpointGrid, CheckerboardIsAllAmbiguousAndStillManifold) {
  VoxelGrid g(Vec3(0, 0, 0), 1, {9, 9, 9});
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) g.set(i, j, k, (i + j + k) % 2 == 0);
  expect_closed_manifold_in_bound(extract_midpoint_surface(g, options()), "checkerboard");
}

TEST_P(GuaranteedMidpointGrid, SphereHasGenusZero) {
  const VoxelGrid g = grid_from(24, 0.1, [](const Vec3& p) { return p.norm() < 0.8; });
  const TriangleMesh m = extract_midpoint_surface(g, options());
  expect_closed_manifold_in_bound(m, "sphere");
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 2);
  // Midpoints sit within h/2 of the sampled boundary.
  for (const Vec3& p : m.positions) EXPECT_NEAR(p.norm(), 0.8, 0.1);
}

TEST_P(GuaranteedMidpointGrid, TorusHasGenusOne) {
  const VoxelGrid g = grid_from(30, 0.1, [](const Vec3& p) {
    const double r = std::hypot(p[0], p[1]) - 0.9;
    return r * r + p[2] * p[2] < 0.35 * 0.35;
  });
  const TriangleMesh m = extract_midpoint_surface(g, options());
  expect_closed_manifold_in_bound(m, "torus");
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 0);
}

TEST_P(GuaranteedMidpointGrid, TwoSpheresTwoComponents) {
  const VoxelGrid g = grid_from(30, 0.1, [](const Vec3& p) {
    return (p - Vec3(0.7, 0, 0)).norm() < 0.5 || (p + Vec3(0.7, 0, 0)).norm() < 0.5;
  });
  const MeshQuality q = measure_quality(extract_midpoint_surface(g, options()));
  EXPECT_EQ(q.components, 2u);
  EXPECT_EQ(q.euler_characteristic, 4);
}

INSTANTIATE_TEST_SUITE_P(
    Guaranteed, GuaranteedMidpointGrid,
    ::testing::Values(
        Variant{AmbiguousFaceRule::kSeparateInside, TriangulationPolicy::kBestMinAngle},
        Variant{AmbiguousFaceRule::kSeparateInside, TriangulationPolicy::kFewestVertices},
        Variant{AmbiguousFaceRule::kJoinInside, TriangulationPolicy::kBestMinAngle},
        Variant{AmbiguousFaceRule::kJoinInside, TriangulationPolicy::kFewestVertices}));

TEST(GuaranteedMidpointGridCases, SingleSampleIsAnOctahedron) {
  VoxelGrid g(Vec3(1, 2, 3), 0.5, {1, 1, 1});
  g.set(0, 0, 0, true);
  MidpointCubesReport report;
  const TriangleMesh m = extract_midpoint_surface(g, {}, &report);
  EXPECT_EQ(m.triangles.size(), 8u);
  EXPECT_EQ(m.positions.size(), 6u);
  EXPECT_EQ(report.centre_vertices, 0u);
  EXPECT_NEAR(signed_volume(m), 4.0 / 3 * std::pow(0.25, 3), 1e-12);
  const MeshQuality q = measure_quality(m);
  EXPECT_NEAR(q.min_angle_deg, 60, 1e-9);
  EXPECT_EQ(q.euler_characteristic, 2);
}

// Two samples on a face diagonal: the ambiguous face decides the topology.
TEST(GuaranteedMidpointGridCases, FaceDiagonalFollowsTheRule) {
  VoxelGrid g(Vec3(0, 0, 0), 1, {2, 2, 1});
  g.set(0, 0, 0, true);
  g.set(1, 1, 0, true);
  const MeshQuality apart = measure_quality(
      extract_midpoint_surface(g, {.ambiguous_faces = AmbiguousFaceRule::kSeparateInside}));
  EXPECT_EQ(apart.components, 2u);
  EXPECT_EQ(apart.euler_characteristic, 4);
  MidpointCubesReport report;
  const TriangleMesh joined_mesh =
      extract_midpoint_surface(g, {.ambiguous_faces = AmbiguousFaceRule::kJoinInside}, &report);
  const MeshQuality joined = measure_quality(joined_mesh);
  EXPECT_EQ(joined.components, 1u);
  EXPECT_EQ(joined.euler_characteristic, 2);
  EXPECT_GT(report.centre_vertices, 0u);  // the case-3 hexagons
  expect_closed_manifold_in_bound(joined_mesh, "joined diagonal");
}

TEST(GuaranteedMidpointGridCases, EmptyAndFullGrids) {
  VoxelGrid empty(Vec3(0, 0, 0), 1, {4, 4, 4});
  EXPECT_TRUE(extract_midpoint_surface(empty).empty());
  EXPECT_TRUE(extract_midpoint_surface(VoxelGrid{}).empty());
  VoxelGrid full(Vec3(0, 0, 0), 1, {3, 4, 5});
  for (auto& v : full.inside) v = 1;
  const TriangleMesh box = extract_midpoint_surface(full);
  expect_closed_manifold_in_bound(box, "full grid");
  EXPECT_EQ(measure_quality(box).euler_characteristic, 2);
}

}  // namespace
}  // namespace nonobtuse
