// surface_distance on surfaces with known answers: parallel planes, a shifted
// sphere, a bump on one side only, the mesh against itself.
#include "quality/surface_distance.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace nonobtuse {
namespace {

using namespace test;

void expect_consistent(const SurfaceDistance& d) {
  EXPECT_EQ(d.hausdorff, std::max(d.hausdorff_a_to_b, d.hausdorff_b_to_a));
  EXPECT_EQ(d.rms, std::max(d.rms_a_to_b, d.rms_b_to_a));
  EXPECT_LE(d.mean, d.hausdorff);
  EXPECT_LE(d.rms_a_to_b, d.hausdorff_a_to_b);
  EXPECT_LE(d.rms_b_to_a, d.hausdorff_b_to_a);
  if (d.bbox_diagonal > 0) {
    EXPECT_DOUBLE_EQ(d.hausdorff_percent_bbox, 100 * d.hausdorff / d.bbox_diagonal);
    EXPECT_DOUBLE_EQ(d.rms_percent_bbox, 100 * d.rms / d.bbox_diagonal);
  }
}

TEST(SurfaceDistance, BothEmptyIsAllZeros) {
  const SurfaceDistance d = surface_distance(TriangleMesh{}, TriangleMesh{});
  EXPECT_EQ(d.hausdorff, 0);
  EXPECT_EQ(d.rms, 0);
  EXPECT_EQ(d.mean, 0);
  EXPECT_EQ(d.bbox_diagonal, 0);
  EXPECT_EQ(d.samples_a, 0u);
  EXPECT_EQ(d.samples_b, 0u);
}

TEST(SurfaceDistance, OneEmptyThrows) {
  const TriangleMesh g = grid(2, 1);
  TriangleMesh only_points;  // positions but no triangles is still empty
  only_points.positions = g.positions;
  EXPECT_THROW(surface_distance(g, TriangleMesh{}), std::invalid_argument);
  EXPECT_THROW(surface_distance(only_points, g), std::invalid_argument);
}

TEST(SurfaceDistance, MeshToItselfIsZero) {
  const TriangleMesh sphere = icosphere(3);
  const SurfaceDistance d = surface_distance(sphere, sphere);
  EXPECT_LT(d.hausdorff, 1e-12);
  EXPECT_LT(d.rms, 1e-12);
  EXPECT_LT(d.mean, 1e-12);
  EXPECT_NEAR(d.bbox_diagonal, 2 * std::sqrt(3.0), 0.2);
  EXPECT_GE(d.samples_a, 100000u);
  EXPECT_GE(d.samples_b, 100000u);
  expect_consistent(d);
}

TEST(SurfaceDistance, SharedMeshToItselfIsZero) {
  const std::optional<TriangleMesh> bunny = shared_obj_if_present("fandisk");
  if (!bunny) GTEST_SKIP() << "no shared meshes";
  const SurfaceDistance d = surface_distance(*bunny, *bunny);
  EXPECT_LT(d.hausdorff, 1e-12 * d.bbox_diagonal);
  EXPECT_GT(d.bbox_diagonal, 0);
}

TEST(SurfaceDistance, PlaneTranslatedAlongItsNormal) {
  const TriangleMesh a = grid(40, 2.0);
  for (double t : {0.05, -0.3, 1e-4}) {
    const TriangleMesh b = translated(a, Vec3(0, 0, t));
    const SurfaceDistance d = surface_distance(a, b);
    SCOPED_TRACE(t);
    EXPECT_NEAR(d.hausdorff_a_to_b, std::abs(t), 1e-9 * std::abs(t));
    EXPECT_NEAR(d.hausdorff_b_to_a, std::abs(t), 1e-9 * std::abs(t));
    EXPECT_NEAR(d.rms_a_to_b, std::abs(t), 1e-9 * std::abs(t));
    EXPECT_NEAR(d.rms_b_to_a, std::abs(t), 1e-9 * std::abs(t));
    EXPECT_NEAR(d.mean, std::abs(t), 1e-9 * std::abs(t));
    EXPECT_NEAR(d.bbox_diagonal, 2 * std::sqrt(2.0), 1e-12);
    expect_consistent(d);
  }
}

TEST(SurfaceDistance, SphereTranslated) {
  const TriangleMesh a = icosphere(4);
  // Along a corner of the base icosahedron: the extreme corner in that direction
  // sits in the normal cone, so its distance to the shifted copy is exactly t,
  // and no point can be farther than t.
  const Vec3 dir = Vec3(0, 1, (1 + std::sqrt(5.0)) / 2).normalized();
  for (double t : {0.01, 0.2}) {
    const SurfaceDistance d = surface_distance(a, translated(a, t * dir));
    SCOPED_TRACE(t);
    EXPECT_NEAR(d.hausdorff, t, 1e-3 * t);
    EXPECT_NEAR(d.hausdorff_a_to_b, t, 1e-3 * t);
    EXPECT_NEAR(d.hausdorff_b_to_a, t, 1e-3 * t);
    EXPECT_LE(d.hausdorff, t * (1 + 1e-12));
    // On average a point moves by t |cos| of the angle to the normal: t/2 over a sphere.
    EXPECT_NEAR(d.mean, t / 2, 0.05 * t);
    expect_consistent(d);
  }
}

TEST(SurfaceDistance, OneSidedBump) {
  const TriangleMesh flat = grid(20, 1.0);
  TriangleMesh bump = flat;
  const double h = 0.1;
  bump.positions[10 * 21 + 10][2] = h;  // the centre vertex
  const SurfaceDistance d = surface_distance(bump, flat);
  // The apex is h above the flat square; the flat side sees only the slopes.
  EXPECT_NEAR(d.hausdorff_a_to_b, h, 1e-12);
  EXPECT_LT(d.hausdorff_b_to_a, 0.9 * h);
  EXPECT_GT(d.hausdorff_b_to_a, 0.0);
  EXPECT_EQ(d.hausdorff, d.hausdorff_a_to_b);
  EXPECT_NE(d.rms_a_to_b, d.rms_b_to_a);
  expect_consistent(d);

  // Swapping the arguments swaps the sides; the reference's box changes.
  const SurfaceDistance swapped = surface_distance(flat, bump);
  EXPECT_NEAR(swapped.hausdorff_b_to_a, h, 1e-12);
  EXPECT_EQ(swapped.hausdorff, swapped.hausdorff_b_to_a);
  EXPECT_NEAR(swapped.bbox_diagonal, std::sqrt(2 + h * h), 1e-12);
  EXPECT_NEAR(d.bbox_diagonal, std::sqrt(2.0), 1e-12);
}

TEST(SurfaceDistance, Deterministic) {
  const TriangleMesh a = icosphere(3);
  const TriangleMesh b = translated(icosphere(2), Vec3(0.01, 0.02, -0.03));
  const SurfaceDistance first = surface_distance(a, b);
  const SurfaceDistance second = surface_distance(a, b);
  EXPECT_EQ(first.hausdorff_a_to_b, second.hausdorff_a_to_b);
  EXPECT_EQ(first.hausdorff_b_to_a, second.hausdorff_b_to_a);
  EXPECT_EQ(first.rms_a_to_b, second.rms_a_to_b);
  EXPECT_EQ(first.rms_b_to_a, second.rms_b_to_a);
  EXPECT_EQ(first.mean, second.mean);
  EXPECT_EQ(first.samples_a, second.samples_a);
  // The prebuilt-tree variant is the same computation.
  const AabbTree tree_b(b);
  const SurfaceDistance with_tree = surface_distance(a, b, tree_b);
  EXPECT_EQ(with_tree.hausdorff, first.hausdorff);
  EXPECT_EQ(with_tree.rms, first.rms);
  EXPECT_EQ(with_tree.mean, first.mean);
  // Another seed moves the in-face samples only a little.
  const SurfaceDistance other = surface_distance(a, b, {.seed = 99});
  EXPECT_NEAR(other.rms, first.rms, 0.02 * first.rms);
  EXPECT_NEAR(other.hausdorff, first.hausdorff, 0.02 * first.hausdorff);
}

TEST(SurfaceDistance, SampleCount) {
  const TriangleMesh g = grid(10, 1.0);  // 121 vertices, 320 edges, 200 faces
  const SurfaceDistance automatic = surface_distance(g, g);
  EXPECT_NEAR(static_cast<double>(automatic.samples_a), 100000.0, 2.0);
  // The stated density: the unit square's area over its samples.
  EXPECT_NEAR(automatic.sample_spacing_a, std::sqrt(1.0 / static_cast<double>(automatic.samples_a)),
              1e-12);
  EXPECT_NEAR(automatic.sample_spacing_b, automatic.sample_spacing_a, 1e-12);
  const SurfaceDistance few = surface_distance(g, g, {.samples_per_side = 5000});
  EXPECT_NEAR(static_cast<double>(few.samples_a), 5000.0, 2.0);
  // Vertices and edge midpoints are always taken.
  const SurfaceDistance minimal = surface_distance(g, g, {.samples_per_side = 1});
  EXPECT_EQ(minimal.samples_a, 121u + 320u);
}

// A narrow bump on one surface over a flat one whose vertices sit between the bump's: the flat
// side's largest distance lies inside its faces, under the apex.
std::pair<TriangleMesh, TriangleMesh> flat_under_a_bump() {
  const int n = 60;
  const double cell = 1.0 / n, h = 0.05, sigma = 1.5 * cell;
  const TriangleMesh bump = grid(
      n,
      [&](int i, int j) {
        const double x = i * cell - 0.5, y = j * cell - 0.5;
        return Vec3(x, y, h * std::exp(-(x * x + y * y) / (2 * sigma * sigma)));
      },
      [](int, int) { return true; });
  const TriangleMesh flat = translated(grid(n, 1.0), Vec3(0.5 * cell - 0.5, 0.37 * cell - 0.5, 0));
  return {flat, bump};
}

TEST(SurfaceDistance, CappedDensityStillFindsTheMaximumInsideFaces) {
  const auto [flat, bump] = flat_under_a_bump();
  const SurfaceDistance full = surface_distance(flat, bump);
  // 7200 faces a side: six per face would be 43k samples; capped at 4000 there is about one
  // sample per two faces, and the maximum comes from the faces sampled again around it.
  const SurfaceDistance capped = surface_distance(flat, bump, {.max_automatic_samples = 10000});
  EXPECT_LT(capped.samples_a, full.samples_a / 4);
  EXPECT_GE(capped.hausdorff_a_to_b, 0.99 * full.hausdorff_a_to_b);
  EXPECT_EQ(capped.hausdorff_b_to_a, full.hausdorff_b_to_a);  // the apex, a vertex
  // About one area sample per face, of which a few dozen fall on the bump: the RMS is a
  // sampling estimate there (a few percent), unbiased; see the wave below for a spread distance.
  EXPECT_NEAR(capped.rms_a_to_b, full.rms_a_to_b, 0.05 * full.rms_a_to_b);
  EXPECT_NEAR(capped.rms_b_to_a, full.rms_b_to_a, 0.05 * full.rms_b_to_a);
  expect_consistent(capped);
}

TEST(SurfaceDistance, CappedDensityKeepsTheRmsOfASpreadDistance) {
  const int n = 60;
  const TriangleMesh wave = grid(
      n,
      [&](int i, int j) {
        const double x = double(i) / n, y = double(j) / n;
        return Vec3(x, y, 0.01 * std::sin(6 * M_PI * x) * std::sin(4 * M_PI * y));
      },
      [](int, int) { return true; });
  const TriangleMesh flat = translated(grid(n, 1.0), Vec3(0.5 / n, 0.37 / n, 0));
  const SurfaceDistance full = surface_distance(flat, wave);
  const SurfaceDistance capped = surface_distance(flat, wave, {.max_automatic_samples = 10000});
  EXPECT_LT(capped.samples_a, full.samples_a / 4);
  EXPECT_NEAR(capped.rms_a_to_b, full.rms_a_to_b, 0.01 * full.rms_a_to_b);
  EXPECT_NEAR(capped.rms_b_to_a, full.rms_b_to_a, 0.01 * full.rms_b_to_a);
  EXPECT_NEAR(capped.mean, full.mean, 0.01 * full.mean);
  EXPECT_GE(capped.hausdorff, 0.99 * full.hausdorff);
  expect_consistent(capped);
  // The same numbers on any thread count, as uncapped.
  const SurfaceDistance two =
      surface_distance(flat, wave, {.max_automatic_samples = 10000, .parallelism = {.threads = 2}});
  EXPECT_EQ(two.hausdorff_a_to_b, capped.hausdorff_a_to_b);
  EXPECT_EQ(two.rms_b_to_a, capped.rms_b_to_a);
  EXPECT_EQ(two.mean, capped.mean);
  EXPECT_EQ(two.samples_a, capped.samples_a);
}

TEST(SurfaceDistance, CappedDensityMeasuresAShiftExactly) {
  // A constant distance: every sample sees it, and the refinement stops at 2 % of the faces.
  const TriangleMesh a = grid(60, 1.0);
  const SurfaceDistance d =
      surface_distance(a, translated(a, Vec3(0, 0, 0.02)), {.max_automatic_samples = 4000});
  EXPECT_NEAR(d.hausdorff, 0.02, 1e-12);
  EXPECT_NEAR(d.rms, 0.02, 1e-12);
  EXPECT_NEAR(d.mean, 0.02, 1e-12);
  EXPECT_LT(d.samples_a, 25000u);  // 100000 uncapped
}

TEST(SurfaceDistance, UnreferencedVerticesAreIgnored) {
  TriangleMesh a = grid(8, 1.0);
  TriangleMesh b = translated(a, Vec3(0, 0, 0.1));
  const SurfaceDistance plain = surface_distance(a, b);
  a.positions.emplace_back(100, 100, 100);
  b.positions.emplace_back(-100, 50, 0);
  const SurfaceDistance with_strays = surface_distance(a, b);
  EXPECT_EQ(with_strays.hausdorff, plain.hausdorff);
  EXPECT_EQ(with_strays.rms, plain.rms);
  EXPECT_EQ(with_strays.bbox_diagonal, plain.bbox_diagonal);
  EXPECT_EQ(with_strays.samples_a, plain.samples_a);
}

TEST(SurfaceDistance, DegenerateFacesStayFinite) {
  TriangleMesh a = grid(6, 1.0);
  const uint32_t extra = static_cast<uint32_t>(a.positions.size());
  a.positions.emplace_back(0.5, 0.5, 0.2);
  a.triangles.push_back({extra, extra, extra});  // a point above the plane
  a.triangles.push_back({0, 1, 1});              // repeated index
  const TriangleMesh b = grid(6, 1.0);
  const SurfaceDistance d = surface_distance(a, b);
  EXPECT_NEAR(d.hausdorff_a_to_b, 0.2, 1e-12);
  EXPECT_TRUE(std::isfinite(d.rms) && std::isfinite(d.mean));
  expect_consistent(d);
  // All faces degenerate: no area to weigh by, still finite.
  TriangleMesh points;
  points.positions = {{0.5, 0.5, 0.3}};
  points.triangles = {{0, 0, 0}};
  const SurfaceDistance p = surface_distance(points, b);
  EXPECT_NEAR(p.hausdorff_a_to_b, 0.3, 1e-12);
  EXPECT_NEAR(p.rms_a_to_b, 0.3, 1e-12);
  EXPECT_TRUE(std::isfinite(p.mean));
}

TEST(SurfaceDistance, HighValenceFan) {
  // One vertex shared by every face: edge bookkeeping must stay linear, and the
  // needle-thin faces (1/2000 of a turn) must still measure exactly. (Not more:
  // the boxes of such needles overlap, so each query tests most of them.)
  TriangleMesh fan;
  const uint32_t n = 2000;
  fan.positions.emplace_back(0, 0, 0);
  for (uint32_t i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * i / n;
    fan.positions.emplace_back(std::cos(phi), std::sin(phi), 0);
  }
  for (uint32_t i = 0; i < n; ++i) fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % n});
  const DistanceOptions options{.samples_per_side = 20000};
  const SurfaceDistance self = surface_distance(fan, fan, options);
  EXPECT_LT(self.hausdorff, 1e-12);
  const SurfaceDistance shifted = surface_distance(fan, translated(fan, Vec3(0, 0, 0.01)), options);
  EXPECT_NEAR(shifted.hausdorff, 0.01, 1e-11);
  EXPECT_NEAR(shifted.rms, 0.01, 1e-11);
  EXPECT_NEAR(static_cast<double>(shifted.samples_a), 20000.0, 2.0);
}

TEST(SurfaceDistance, PrintsOneLine) {
  std::ostringstream s;
  s << surface_distance(grid(2, 1.0), translated(grid(2, 1.0), Vec3(0, 0, 0.5)));
  EXPECT_NE(s.str().find("hausdorff=0.5"), std::string::npos) << s.str();
  EXPECT_EQ(s.str().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace nonobtuse
