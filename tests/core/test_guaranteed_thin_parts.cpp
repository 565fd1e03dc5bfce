// Parts thinner than a grid cell: recover_thin_parts brings the midpoint
// surface back onto a fin the samples straddle, without starting new parts.
#include "remesh/guaranteed/thin_parts.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/guaranteed_remeshing.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/isotropic_remeshing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace nonobtuse {
namespace {

// The unit cube scaled to `size` and moved to `at` (a closed box).
TriangleMesh box(const Vec3& at, const Vec3& size) {
  TriangleMesh m = test::cube(2);
  for (Vec3& p : m.positions) {
    for (int a = 0; a < 3; ++a) p[a] = at[a] + size[a] * p[a];
  }
  return m;
}

struct Recovered {
  TriangleMesh before, after;
  ThinPartReport report;
  double h = 0;
};

Recovered recover(const TriangleMesh& input, double h) {
  Recovered r;
  VoxelGrid grid = classify_inside_outside(
      input, {.cell_size = h, .absolute_cell_size = true, .float_exact = true});
  r.h = grid.h;
  r.before = extract_midpoint_surface(grid);
  recover_thin_parts(input, r.before, grid, {}, &r.report);
  r.after = extract_midpoint_surface(grid);
  return r;
}

TEST(GuaranteedThinParts, AFinThinnerThanACellComesBack) {
  // A block with a fin a fifth of a cell thick on top: the samples straddle
  // it, so the midpoint surface has no fin at all.
  TriangleMesh input = box({0, 0, 0}, {1, 1, 0.5});
  append(input, box({0.2, 0.47, 0.45}, {0.6, 0.02, 0.45}));
  const Recovered r = recover(input, 0.1);
  const double missed = test::farthest_vertex(input, r.before),
               reached = test::farthest_vertex(input, r.after);
  std::printf(
      "  fin 0.2 h thick: farthest input vertex %.2f h -> %.2f h, %zu of %zu points missed, "
      "%zu samples flipped\n",
      missed / r.h, reached / r.h, r.report.missed_points, r.report.input_points,
      r.report.flipped_samples);
  EXPECT_GT(missed, 2 * r.h);
  EXPECT_GT(r.report.flipped_samples, 0u);
  EXPECT_LT(reached, r.h);
  // Grown from the block: still one closed part, every triangle in bound.
  const MeshQuality q = measure_quality(r.after);
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_GE(q.min_angle_deg, 30.0);
  EXPECT_LE(q.max_angle_deg, 90.0);
}

TEST(GuaranteedThinParts, ASurfaceTheGridResolvesIsLeftAlone) {
  const TriangleMesh sphere = test::icosphere(4);
  const Recovered r = recover(sphere, 0.15);
  EXPECT_EQ(r.report.flipped_samples, 0u) << r.report.missed_points << " points missed";
  EXPECT_GT(r.report.input_points, 0u);
  EXPECT_EQ(r.before.triangles, r.after.triangles);
}

TEST(GuaranteedThinParts, AFlippedSampleNeverStartsANewPart) {
  // A thin plate floating above the block, farther than a cell: its points
  // are missed, but no sample next to it is inside, so nothing is flipped
  // there (an isolated sample would be a new component).
  TriangleMesh input = box({0, 0, 0}, {1, 1, 0.5});
  append(input, box({0.2, 0.2, 0.8}, {0.6, 0.6, 0.02}));
  const Recovered r = recover(input, 0.1);
  EXPECT_GT(r.report.missed_points, 0u);
  EXPECT_EQ(measure_quality(r.after).components, measure_quality(r.before).components);
}

TEST(GuaranteedThinParts, HairIsNotGrownIntoTubes) {
  // Hundreds of hairs far thinner than a cell: grown, each would become a
  // tube a cell thick (many times its area in faces). The method keeps the
  // calibrated size instead, and says what it left out.
  TriangleMesh input = box({0, 0, 0}, {1, 1, 1});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 400; ++i) append(input, box({u(rng), u(rng), 1.0}, {0.002, 0.002, 0.3}));
  const double L = 0.05;
  GuaranteedReport r;
  const TriangleMesh out = remesh_guaranteed(input, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(out);
  const double target =
      kIsotropicFaceExcess * measure_quality(input).area / (std::sqrt(3.0) / 4 * L * L);
  EXPECT_NEAR(double(q.faces), target, 0.1 * target);
  EXPECT_GE(q.min_angle_deg, 30.0);
  EXPECT_LE(q.max_angle_deg, 90.0);
  bool warned = false;
  for (const std::string& w : r.warnings)
    warned = warned || w.rfind("thin parts not recovered", 0) == 0;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace nonobtuse
