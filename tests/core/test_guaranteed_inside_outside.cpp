// Inside/outside by the generalized winding number: the fast evaluation
// against brute force, the grid against brute force on the shared meshes, and
// robustness to holes, duplicated and flipped faces.
#include "remesh/guaranteed/inside_outside.h"

#include "io/mesh_document.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

namespace nonobtuse {
namespace {

TriangleMesh shared(const char* name) {
  return read_mesh_file(test::shared_mesh(name)).combined();
}

TriangleMesh unit_cube() {
  TriangleMesh m;
  for (int c = 0; c < 8; ++c) m.positions.push_back(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TEST(GuaranteedInsideOutside, CubeWindingNumbers) {
  const TriangleMesh cube = unit_cube();
  EXPECT_NEAR(winding_number_brute_force(cube, Vec3(0.5, 0.5, 0.5)), 1, 1e-12);
  EXPECT_NEAR(winding_number_brute_force(cube, Vec3(0.1, 0.8, 0.3)), 1, 1e-12);
  EXPECT_NEAR(winding_number_brute_force(cube, Vec3(1.5, 0.5, 0.5)), 0, 1e-12);
  EXPECT_NEAR(winding_number_brute_force(cube, Vec3(-3, 7, 2)), 0, 1e-12);
  const WindingNumber w(cube);
  EXPECT_NEAR(w(Vec3(0.5, 0.5, 0.5)), 1, 1e-9);
  EXPECT_NEAR(w(Vec3(30, 0.5, 0.5)), 0, 1e-3);
}

TEST(GuaranteedInsideOutside, JumpsAcrossFaces) {
  const WindingNumber w(unit_cube());
  int jump = 0;
  // Entering through the x = 0 face from outside (its front), leaving at x = 1.
  ASSERT_TRUE(w.jump(Vec3(-0.5, 0.3, 0.6), 0, 1, 1e-9, &jump));
  EXPECT_EQ(jump, 1);
  ASSERT_TRUE(w.jump(Vec3(0.5, 0.3, 0.6), 0, 1, 1e-9, &jump));
  EXPECT_EQ(jump, -1);
  ASSERT_TRUE(w.jump(Vec3(-0.5, 0.3, 0.6), 0, 2, 1e-9, &jump));
  EXPECT_EQ(jump, 0);
  ASSERT_TRUE(w.jump(Vec3(0.2, 0.3, 0.6), 0, 0.5, 1e-9, &jump));
  EXPECT_EQ(jump, 0);
  // Through the diagonal shared by the two triangles of a face, or ending on
  // a face: undecidable, so the caller evaluates instead.
  EXPECT_FALSE(w.jump(Vec3(-0.5, 0.5, 0.5), 0, 1, 1e-9, &jump));
  EXPECT_FALSE(w.jump(Vec3(-0.5, 0.3, 0.6), 0, 0.5, 1e-9, &jump));
  EXPECT_EQ(w.smooth_change_bound(Vec3(0, 0, 0), 0, 1), 0);  // closed
  TriangleMesh open = unit_cube();
  open.triangles.pop_back();
  const WindingNumber w_open(open);
  EXPECT_EQ(w_open.open_edges(), 3u);
  const double bound = w_open.smooth_change_bound(Vec3(3, 3, 3), 0, 0.1);
  const double actual = std::abs(winding_number_brute_force(open, Vec3(3.1, 3, 3)) -
                                 winding_number_brute_force(open, Vec3(3, 3, 3)));
  EXPECT_GT(bound, 0);
  EXPECT_LE(actual, bound);
}

TEST(GuaranteedInsideOutside, FastMatchesBruteForceOnSpot) {
  const TriangleMesh spot = shared("spot.obj");
  const WindingNumber w(spot);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<size_t> face(0, spot.triangles.size() - 1);
  std::normal_distribution<double> jitter(0, 0.02);
  double max_err = 0;
  for (int s = 0; s < 600; ++s) {
    Vec3 p;
    if (s % 2) {  // near the surface, where the exact near field matters
      const Triangle& t = spot.triangles[face(rng)];
      p = (spot.positions[t[0]] + spot.positions[t[1]] + spot.positions[t[2]]) / 3.0 +
          Vec3(jitter(rng), jitter(rng), jitter(rng));
    } else {
      p = Vec3(u(rng), u(rng), u(rng));
    }
    max_err = std::max(max_err, std::abs(w(p) - winding_number_brute_force(spot, p)));
  }
  std::cout << "fast winding number, max error over 600 points: " << max_err << "\n";
  EXPECT_LT(max_err, 0.1);
}

// Random grid samples classified as brute force says (except where brute
// force itself is within 0.05 of the threshold).
size_t mismatches_against_brute_force(const TriangleMesh& mesh, const VoxelGrid& g, int samples,
                                      unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> di(0, g.dims[0] - 1), dj(0, g.dims[1] - 1),
      dk(0, g.dims[2] - 1);
  size_t bad = 0;
  for (int s = 0; s < samples; ++s) {
    const int i = di(rng), j = dj(rng), k = dk(rng);
    const double w = winding_number_brute_force(mesh, g.point(i, j, k));
    if (std::abs(w - 0.5) < 0.05) continue;
    bad += (w >= 0.5) != g.is_inside(i, j, k);
  }
  return bad;
}

TEST(GuaranteedInsideOutside, GridMatchesBruteForceOnSharedMeshes) {
  for (const char* name : {"spot.obj", "rocker-arm.obj", "fandisk.obj"}) {
    const TriangleMesh mesh = shared(name);
    InsideOutsideReport report;
    const VoxelGrid g = classify_inside_outside(mesh, {.cell_size = 0.015}, &report);
    std::cout << name << ": " << report << "\n";
    EXPECT_GT(report.inside_samples, 0u);
    EXPECT_EQ(report.open_edges, 0u);
    EXPECT_EQ(report.reoriented_faces, 0u);
    EXPECT_GT(report.filled_samples, report.samples / 2);  // most of the grid needs no evaluation
    EXPECT_EQ(mismatches_against_brute_force(mesh, g, 1500, 3), 0u) << name;
    // The outer layers are outside, so the surface is closed and in bound.
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j) {
        EXPECT_FALSE(g.is_inside(0, j, k));
        EXPECT_FALSE(g.is_inside(g.dims[0] - 1, j, k));
      }
  }
}

TEST(GuaranteedInsideOutside, RockerArmKeepsItsHole) {
  InsideOutsideReport report;
  const VoxelGrid g =
      classify_inside_outside(shared("rocker-arm.obj"), {.cell_size = 0.01}, &report);
  const MeshQuality q = measure_quality(extract_midpoint_surface(g));
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.components, 1u) << q;
  EXPECT_EQ(q.euler_characteristic, 0) << q;  // genus 1
  EXPECT_TRUE(q.bound_met());
}

// The open bunny (5 holes in its base) still gives one closed solid.
TEST(GuaranteedInsideOutside, BunnyHolesAreClosed) {
  const TriangleMesh bunny = shared("stanford-bunny.obj");
  InsideOutsideReport report;
  const VoxelGrid g = classify_inside_outside(bunny, {.cell_size = 0.01}, &report);
  std::cout << "bunny: " << report << "\n";
  EXPECT_EQ(report.open_edges, 223u);
  EXPECT_EQ(mismatches_against_brute_force(bunny, g, 800, 5), 0u);
  const MeshQuality q = measure_quality(extract_midpoint_surface(g));
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.components, 1u) << q;
  EXPECT_EQ(q.euler_characteristic, 2) << q;
  EXPECT_TRUE(q.bound_met());
}

size_t differing(const VoxelGrid& a, const VoxelGrid& b) {
  EXPECT_EQ(a.dims, b.dims);
  size_t n = 0;
  for (size_t i = 0; i < a.inside.size() && i < b.inside.size(); ++i)
    n += a.inside[i] != b.inside[i];
  return n;
}

TEST(GuaranteedInsideOutside, DefectsDoNotPokeHoles) {
  const TriangleMesh spot = shared("spot.obj");
  const InsideOutsideOptions options{.cell_size = 0.015};
  const VoxelGrid reference = classify_inside_outside(spot, options);

  // Duplicated faces: w = 2 next to them inside, still >= 0.5.
  TriangleMesh duplicated = spot;
  for (size_t f = 0; f < spot.triangles.size(); f += 50)
    duplicated.triangles.push_back(spot.triangles[f]);
  EXPECT_EQ(differing(reference, classify_inside_outside(duplicated, options)), 0u);

  // Flipped faces are put back by the orientation repair.
  TriangleMesh flipped = spot;
  for (size_t f = 0; f < spot.triangles.size(); f += 37)
    std::swap(flipped.triangles[f][1], flipped.triangles[f][2]);
  InsideOutsideReport report;
  EXPECT_EQ(differing(reference, classify_inside_outside(flipped, options, &report)), 0u);
  EXPECT_EQ(report.reoriented_faces, (spot.triangles.size() + 36) / 37);

  // The whole mesh inside out is turned back as well.
  TriangleMesh inverted = spot;
  for (Triangle& t : inverted.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(differing(reference, classify_inside_outside(inverted, options)), 0u);

  // Small holes: a few scattered faces removed (each hole smaller than h).
  TriangleMesh holed = spot;
  holed.triangles.clear();
  for (size_t f = 0; f < spot.triangles.size(); ++f)
    if (f % 400 != 7) holed.triangles.push_back(spot.triangles[f]);
  InsideOutsideReport holed_report;
  const VoxelGrid with_holes = classify_inside_outside(holed, options, &holed_report);
  EXPECT_GT(holed_report.open_edges, 0u);
  EXPECT_EQ(differing(reference, with_holes), 0u);
  const MeshQuality q = measure_quality(extract_midpoint_surface(with_holes));
  EXPECT_EQ(q.components, 1u);
  EXPECT_EQ(q.euler_characteristic, 2);
}

TEST(GuaranteedInsideOutside, OpenSheetGivesAnEmptyGrid) {
  TriangleMesh sheet;
  sheet.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  sheet.triangles = {{0, 1, 2}, {1, 3, 2}};
  InsideOutsideReport report;
  const VoxelGrid g = classify_inside_outside(sheet, {.cell_size = 0.05}, &report);
  EXPECT_EQ(report.open_edges, 4u);
  EXPECT_EQ(g.count_inside(), 0u);
  EXPECT_FALSE(report.warnings.empty());
}

TEST(GuaranteedInsideOutside, EmptyInputAndSampleLimit) {
  InsideOutsideReport report;
  const VoxelGrid g = classify_inside_outside(TriangleMesh{}, {}, &report);
  EXPECT_EQ(g.inside.size(), 0u);
  const VoxelGrid capped =
      classify_inside_outside(unit_cube(), {.cell_size = 0.001, .max_samples = 100'000}, &report);
  EXPECT_LE(capped.inside.size(), 100'000u);
  EXPECT_FALSE(report.warnings.empty());
  EXPECT_GT(capped.count_inside(), 0u);
}

}  // namespace
}  // namespace nonobtuse
