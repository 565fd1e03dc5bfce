// The guaranteed method's last stages and the whole method: deform-to-fit,
// constrained smoothing and nonobtuse decimation never leave [θmin, 90°] (as
// stored in float32) while they move the midpoint surface onto the input, and
// remesh_guaranteed gives closed in-bound meshes of the shared models at the
// requested size.
#include "remesh/guaranteed/guaranteed_remeshing.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "io/mesh_document.h"
#include "mesh/input_error.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/guaranteed/deform_to_fit.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/guaranteed/nonobtuse_decimation.h"
#include "remesh/guaranteed/ring_check.h"
#include "remesh/guaranteed/surface_fit.h"
#include "remesh/isotropic_remeshing.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace nonobtuse {
namespace {

// Every position already a float32, so that the angles measured are the
// angles a glTF file stores.
void expect_float_exact(const TriangleMesh& m) {
  size_t off = 0;
  for (const Vec3& p : m.positions) off += round_to_float(p) != p;
  EXPECT_EQ(off, 0u) << "positions that are not float32";
}

void expect_closed_in_bound(const TriangleMesh& m, double min_angle_deg, const char* what) {
  const MeshQuality q = measure_quality(m, {.min_angle_deg = min_angle_deg});
  EXPECT_GT(q.faces, 0u) << what;
  EXPECT_EQ(q.boundary_edges, 0u) << what;
  EXPECT_EQ(q.non_manifold_edges, 0u) << what;
  EXPECT_EQ(q.non_manifold_vertices, 0u) << what;
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u) << what;
  EXPECT_EQ(q.degenerate_faces, 0u) << what;
  EXPECT_EQ(q.triangles_outside_bound, 0u) << what << ": " << q;
  EXPECT_LE(q.max_angle_deg, 90 + kAngleToleranceDeg) << what;
  EXPECT_GE(q.min_angle_deg, min_angle_deg - kAngleToleranceDeg) << what;
  expect_float_exact(m);
}

double mean_radius_error(const TriangleMesh& m) {
  double e = 0;
  for (const Vec3& p : m.positions) e += std::abs(p.norm() - 1);
  return e / double(m.positions.size());
}

double max_radius_error(const TriangleMesh& m) {
  double e = 0;
  for (const Vec3& p : m.positions) e = std::max(e, std::abs(p.norm() - 1));
  return e;
}

// The unit sphere as input, its float-exact midpoint surface at cell h, and
// what the stages fit it to.
struct SphereCase {
  TriangleMesh input = test::icosphere(5);
  TriangleMesh initial;
  AabbTree tree{input};
  SurfaceFit fit{input, tree};
  explicit SphereCase(double h) {
    const VoxelGrid grid = classify_inside_outside(
        input, {.cell_size = h, .absolute_cell_size = true, .float_exact = true});
    initial = extract_midpoint_surface(grid);
  }
};

TEST(GuaranteedFloatExactGrid, MidpointSurfaceIsStoredExactly) {
  const SphereCase s(0.137);
  expect_closed_in_bound(s.initial, 30, "midpoint surface");
  // Rounding to float32 changes nothing, so the table's right angles stay right.
  const MeshQuality q = measure_quality(s.initial);
  EXPECT_LE(q.max_angle_deg, 90.0);
}

TEST(GuaranteedDeformToFit, MovesOntoTheSurfaceInsideTheBound) {
  const SphereCase s(0.15);
  TriMesh mesh = to_openmesh(s.initial);
  DeformReport r;
  deform_to_fit(mesh, s.fit, {}, &r);
  const TriangleMesh out = from_openmesh(mesh);
  expect_closed_in_bound(out, 30, "after deform-to-fit");
  EXPECT_GT(r.moves, out.positions.size()) << r;
  const double before = mean_radius_error(s.initial), after = mean_radius_error(out);
  std::printf("  sphere, h 0.15: mean |r - 1| %.4f -> %.4f, max %.4f -> %.4f, %s\n", before, after,
              max_radius_error(s.initial), max_radius_error(out),
              (std::ostringstream() << r).str().c_str());
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(max_radius_error(out), max_radius_error(s.initial));
}

TEST(GuaranteedDeformToFit, SmoothingAndFitAlternateInsideTheBound) {
  const SphereCase s(0.2);
  TriMesh mesh = to_openmesh(s.initial);
  DeformReport r;
  for (int round = 0; round < 3; ++round) {
    deform_to_fit(mesh, s.fit, {}, &r);
    constrained_smoothing(mesh, {}, &r);
    expect_closed_in_bound(from_openmesh(mesh), 30, "smoothing round");
  }
  EXPECT_GT(r.moves, 0u);
}

TEST(GuaranteedDeformToFit, StopsWhenAskedAndStaysValid) {
  const SphereCase s(0.15);
  TriMesh mesh = to_openmesh(s.initial);
  DeformReport r;
  // A budget so small that it is spent before the first vertex.
  const StopToken spent({}, 1e-9);
  deform_to_fit(mesh, s.fit, {.stop = &spent}, &r);
  EXPECT_TRUE(r.stopped);
  expect_closed_in_bound(from_openmesh(mesh), 30, "stopped fit");
}

TEST(GuaranteedRingCheck, RefusesAMoveThatMakesAnObtuseAngle) {
  // A regular hexagon around the origin: moving the centre most of the way
  // to a corner makes the angles at the centre obtuse.
  std::vector<Vec3> ring;
  for (int i = 0; i < 6; ++i) ring.emplace_back(std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), 0);
  const Vec3 centre(0, 0, 0);
  EXPECT_TRUE(fan_in_bound(centre, ring, true));
  EXPECT_TRUE(fan_move_ok(centre, Vec3(0.01, 0, 0), ring, true));
  EXPECT_FALSE(fan_move_ok(centre, Vec3(0.6, 0, 0), ring, true));
  EXPECT_FALSE(fan_move_ok(centre, Vec3(0, 0, 2), ring, true));  // normals turn by > 60°
}

TEST(GuaranteedDecimation, NonobtuseCollapsesNeverLeaveTheBound) {
  // Seed 002's setting: the 90° bound alone (θmin = 0) leaves room to collapse.
  const SphereCase s(0.1);
  TriMesh mesh = to_openmesh(s.initial);
  DeformOptions deform;
  deform.bound.min_angle_deg = 0;
  deform_to_fit(mesh, s.fit, deform, nullptr);
  const size_t before = mesh.n_faces();
  DecimationReport r;
  decimate_nonobtuse(mesh, s.fit, {.target_faces = before / 2, .bound = deform.bound}, &r);
  const TriangleMesh out = from_openmesh(mesh);
  std::printf("  sphere, h 0.1, θmin 0: %s\n", (std::ostringstream() << r).str().c_str());
  EXPECT_GT(r.collapses, before / 20) << r;
  EXPECT_EQ(out.triangles.size(), r.faces_after);
  expect_closed_in_bound(out, 0, "after nonobtuse decimation");
  EXPECT_EQ(measure_quality(out).euler_characteristic, 2);
  EXPECT_LT(surface_distance(out, s.input).hausdorff, 0.1);
}

TEST(GuaranteedDecimation, StopsOnASpentBudgetAndStaysValid) {
  const SphereCase s(0.1);
  TriMesh mesh = to_openmesh(s.initial);
  const size_t before = mesh.n_faces();
  const StopToken spent({}, 1e-9);
  DecimationReport r;
  decimate_nonobtuse(mesh, s.fit, {.target_faces = before / 2, .stop = &spent}, &r);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.collapses, 0u);
  EXPECT_EQ(mesh.n_faces(), before);
  expect_closed_in_bound(from_openmesh(mesh), 30, "stopped decimation");
}

TEST(GuaranteedDecimation, ThirtyDegreeBoundHoldsWhateverCollapses) {
  const SphereCase s(0.1);
  TriMesh mesh = to_openmesh(s.initial);
  deform_to_fit(mesh, s.fit, {}, nullptr);
  DecimationReport r;
  decimate_nonobtuse(mesh, s.fit, {.target_faces = mesh.n_faces() / 2}, &r);
  expect_closed_in_bound(from_openmesh(mesh), 30, "after decimation at [30°, 90°]");
  EXPECT_EQ(r.faces_after + 2 * r.collapses, r.faces_before);
}

TEST(GuaranteedMethod, SharpEdgesAreSnappedTo) {
  const TriangleMesh welded = test::cube(8);
  ASSERT_EQ(measure_quality(welded).boundary_edges, 0u);
  GuaranteedReport with, without;
  const TriangleMesh a = remesh_guaranteed(welded, {.target_edge_length = 0.1}, {}, &with);
  const TriangleMesh b = remesh_guaranteed(
      welded, {.target_edge_length = 0.1, .feature_angle_deg = 180}, {}, &without);
  expect_closed_in_bound(a, 30, "cube with features");
  expect_closed_in_bound(b, 30, "cube without features");
  EXPECT_EQ(with.feature_edges, 12u * 8);
  EXPECT_EQ(with.feature_corners, 8u);
  EXPECT_GT(with.feature_vertices, 12u * 8);
  EXPECT_EQ(without.feature_vertices, 0u);
  // The matched vertices end on the cube's edges (the feasible regions hold
  // a few corner ones back), and the result is no worse for it.
  EXPECT_LT(with.feature_mean_distance, 0.1 * with.grid.h);
  const SurfaceDistance da = surface_distance(a, welded), db = surface_distance(b, welded);
  std::printf(
      "  cube, L 0.1: Hausdorff %.4f with features, %.4f without; RMS %.5f, %.5f; %zu flips\n",
      da.hausdorff, db.hausdorff, da.rms, db.rms, with.flips);
  EXPECT_LT(da.hausdorff, 1.1 * db.hausdorff);
}

// On a smooth curved surface the fit lands nearly every vertex within a
// hair of the input, but a vertex of valence 4 cannot lie flat in bound (its
// angles would have to be 90° each): it stays a cone, off the input.
// collapse_cones removes most of them, in bound.
TEST(GuaranteedMethod, ConesOnACurvedSurfaceAreCollapsed) {
  const TriangleMesh input = test::torus(160, 48, 1, 0.3);
  const double h = 0.055;
  const AabbTree tree(input);
  const SurfaceFit fit(input, tree, 0.35 * h);
  const VoxelGrid grid = classify_inside_outside(
      input, {.cell_size = h, .absolute_cell_size = true, .float_exact = true});
  TriMesh mesh = to_openmesh(extract_midpoint_surface(grid));
  deform_to_fit(mesh, fit, {.max_passes = 3}, nullptr);
  // Interior vertices of valence <= 4 farther than 0.05 cells from the input.
  auto far_cones = [&] {
    size_t n = 0;
    for (auto v : mesh.vertices())
      n += !mesh.is_boundary(v) && mesh.valence(v) <= 4 &&
           !tree.any_within(mesh.point(v), 0.05 * h * 0.05 * h);
    return n;
  };
  const size_t before = far_cones();
  const size_t faces = mesh.n_faces();
  DecimationReport r;
  const std::vector<uint32_t> kept = collapse_cones(mesh, fit, {}, 0.05 * h, &r);
  deform_to_fit(mesh, fit, {.max_passes = 3}, nullptr, &kept);
  const size_t after = far_cones();
  std::printf("  torus, h %.3f: %zu cones off the input, %zu collapsed, %zu left\n", h, before,
              r.collapses, after);
  ASSERT_GT(before, 10u) << "the case has cones to remove";
  EXPECT_EQ(kept.size(), r.collapses);
  EXPECT_LE(after, before / 3);
  const TriangleMesh out = from_openmesh(mesh);
  EXPECT_EQ(out.triangles.size(), faces - 2 * r.collapses);
  expect_closed_in_bound(out, 30, "torus after collapsing cones");
  EXPECT_EQ(measure_quality(out).euler_characteristic, 0);
}

// Decimation's garbage collection renumbers the vertices: the features are
// matched again afterwards, or later fits pull the wrong vertices onto the
// cube's edges (RMS 0.0061 against 0.0024 before this was mended).
TEST(GuaranteedMethod, FeaturesSurviveDecimation) {
  const TriangleMesh welded = test::cube(8);
  GuaranteedReport plain, decimated;
  const TriangleMesh a = remesh_guaranteed(welded, {.target_edge_length = 0.1}, {}, &plain);
  const TriangleMesh b =
      remesh_guaranteed(welded, {.target_edge_length = 0.1, .oversampling = 2}, {}, &decimated);
  expect_closed_in_bound(b, 30, "cube, decimated");
  EXPECT_EQ(plain.decimation.collapses, 0u);
  EXPECT_GT(decimated.decimation.collapses, 0u);
  const SurfaceDistance da = surface_distance(a, welded), db = surface_distance(b, welded);
  std::printf("  cube, L 0.1: RMS %.5f, with %zu collapses %.5f\n", da.rms,
              decimated.decimation.collapses, db.rms);
  EXPECT_LT(db.rms, 1.2 * da.rms);
}

TEST(GuaranteedMethod, ATargetCoarserThanTheShapeStillMeshesIt) {
  const TriangleMesh tetra{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                           {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
  GuaranteedReport r;
  const TriangleMesh out = remesh_guaranteed(tetra, {.target_edge_length = 3}, {}, &r);
  expect_closed_in_bound(out, 30, "tetrahedron at a coarse target");
  // The grid is refined until it holds a volume (at least the octahedron
  // around one sample); decimation may then take it towards the target of
  // ~1 face, but a closed surface keeps at least 4.
  EXPECT_GE(r.cubes.faces, 8u);
  EXPECT_GE(out.triangles.size(), 4u);
  EXPECT_EQ(measure_quality(out).components, 1u);
  bool warned = false;
  for (const auto& w : r.warnings)
    warned = warned || w.find("coarser than the input") != std::string::npos;
  EXPECT_TRUE(warned);
}

// Hostile uploads (found by mutating spot.glb): one coordinate turned into
// 1e18 makes a needle whose volume would need millions of faces at any
// cell size that resolves it; coordinates at +-1e308 overflow the extent.
TEST(GuaranteedMethod, RefusesANeedleAndAnOverflowingExtentQuickly) {
  TriangleMesh spike = test::icosphere(3);
  spike.positions[7][0] = 1.4e18;
  // The PEERS length at its own face count, as the CLI would pick.
  const double L = test::peer_length(measure_quality(spike));
  try {
    remesh_guaranteed(spike, {.target_edge_length = L, .target_faces = 1280});
    FAIL() << "a needle 1e18 long was meshed";
  } catch (const InputError& e) {
    EXPECT_TRUE(e.code() == InputErrorCode::kTooLarge || e.code() == InputErrorCode::kUnsupported)
        << e.what();
  }
  TriangleMesh wide = test::icosphere(1);
  wide.positions[0] = Vec3(1e308, 0, 0);
  wide.positions[1] = Vec3(-1e308, 0, 0);
  try {
    remesh_guaranteed(wide, {.target_edge_length = 0.1});
    FAIL() << "an extent of 2e308 was meshed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kOutOfRange) << e.what();
  }
}

TEST(GuaranteedMethod, RefusesAnAbsurdTargetBeforeAllocating) {
  const TriangleMesh in = test::icosphere(2);
  EXPECT_THROW(remesh_guaranteed(in, {.target_edge_length = 1e-30}), std::invalid_argument);
  EXPECT_THROW(remesh_guaranteed(in, {.target_edge_length = 0.1, .target_faces = uint64_t(1e12)}),
               std::invalid_argument);
}

TEST(GuaranteedMethod, SameInputSameOutput) {
  const TriangleMesh in = test::icosphere(4);
  const TriangleMesh a = remesh_guaranteed(in, {.target_edge_length = 0.15});
  const TriangleMesh b = remesh_guaranteed(in, {.target_edge_length = 0.15});
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_TRUE(a.positions == b.positions);
  EXPECT_TRUE(a.triangles == b.triangles);
}

// --- the shared meshes at the PEERS protocol length -------------------------

struct SharedCase {
  const char* model;
  double scale;          // of the PEERS length L
  double max_hausdorff;  // % of the bbox diagonal
};

// Hausdorff, % of the bbox diagonal. Where the method meets issue 4's target
// (1.25 x CGAL 5.5's isotropic_remeshing, 5 iterations, at the same L;
// bench_remesh) the bound is that target, on all 15 closed cases and on the
// open bunny, whose 5 holes stay open (issue 17; 0.340% at L).
std::vector<SharedCase> shared_cases() {
  return {
      // At L.
      {"spot", 1, 1.25 * 1.156},
      {"fandisk", 1, 1.25 * 1.061},
      {"rocker-arm", 1, 1.25 * 0.482},
      {"cheburashka", 1, 1.25 * 0.778},
      {"homer", 1, 1.25 * 0.654},
      // At L/2.
      {"fandisk", 0.5, 1.25 * 0.459},
      {"rocker-arm", 0.5, 1.25 * 0.296},
      {"cheburashka", 0.5, 1.25 * 0.372},
      {"homer", 0.5, 1.25 * 0.228},
      {"spot", 0.5, 1.25 * 0.460},
      // At 2L.
      {"fandisk", 2, 1.25 * 1.904},
      {"homer", 2, 1.25 * 2.265},
      {"rocker-arm", 2, 1.25 * 0.841},
      {"cheburashka", 2, 1.25 * 2.962},
      {"spot", 2, 1.25 * 1.972},
      // Open: its holes stay holes.
      {"stanford-bunny", 1, 1.25 * 0.280},
  };
}

class GuaranteedSharedMesh : public ::testing::TestWithParam<SharedCase> {};

TEST_P(GuaranteedSharedMesh, EveryTriangleInBoundAtTheRequestedSize) {
  const SharedCase c = GetParam();
  const std::string path = test::shared_mesh(std::string(c.model) + ".obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  const MeshQuality qi = measure_quality(in);
  const double L = test::peer_length(qi, c.scale);
  GuaranteedReport r;
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh out = remesh_guaranteed(in, {.target_edge_length = L}, {}, &r);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const MeshQuality qo = measure_quality(out);
  const SurfaceDistance d = surface_distance(out, in);
  const double target = kIsotropicFaceExcess * qi.area / (std::sqrt(3.0) / 4 * L * L);
  std::printf(
      "  %s at %.2g L: %zu faces (target %.0f), angles [%.3f°, %.3f°], Hausdorff %.3f%%, "
      "%.2f s (grid %.2f, fit %.2f), %zu moves, %zu components, χ %ld (input %zu, %ld)\n",
      c.model, c.scale, qo.faces, target, qo.min_angle_deg, qo.max_angle_deg,
      d.hausdorff_percent_bbox, s, r.seconds_grid, r.seconds_fit, r.fit.moves, qo.components,
      qo.euler_characteristic, qi.components, qi.euler_characteristic);
  for (const auto& w : r.warnings) std::printf("    warning: %s\n", w.c_str());
  if (qi.boundary_edges == 0) {
    expect_closed_in_bound(out, 30, c.model);
  } else {
    // Open input stays open (test_guaranteed_open.cpp): its holes stay holes.
    EXPECT_EQ(qo.boundary_loops, qi.boundary_loops) << c.model;
    EXPECT_EQ(qo.non_manifold_edges + qo.non_manifold_vertices, 0u) << c.model;
    EXPECT_EQ(qo.triangles_outside_bound, 0u) << c.model << ": " << qo;
    expect_float_exact(out);
  }
  EXPECT_NEAR(double(qo.faces), target, 0.1 * target);
  EXPECT_LE(d.hausdorff_percent_bbox, c.max_hausdorff);
  if (qi.boundary_edges == 0 &&
      (qo.components != qi.components || qo.euler_characteristic != qi.euler_characteristic)) {
    bool warned = false;
    for (const auto& w : r.warnings)
      warned = warned || w.find("topology changed") != std::string::npos;
    EXPECT_TRUE(warned) << "a topology change must be reported";
  }
}

INSTANTIATE_TEST_SUITE_P(GuaranteedPeers, GuaranteedSharedMesh, ::testing::ValuesIn(shared_cases()),
                         [](const ::testing::TestParamInfo<SharedCase>& info) {
                           return test::peer_case_name(info.param.model, info.param.scale);
                         });

}  // namespace
}  // namespace nonobtuse
