// The local method (seed 000: isotropic remeshing + obtuse-triangle
// elimination): every triangle of every output checked against the bound, on
// hand-made configurations with known obtuse faces and on the shared meshes at
// the PEERS protocol length L = sqrt(4A / (sqrt(3) F)) and at L/2 and 2L.
// Outputs are checked after rounding positions to float32, as the pipeline
// writes them.
#include "remesh/local_remeshing.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "io/mesh_document.h"
#include "mesh/input_error.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/remesh.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

using test::boundary_vertices;
using test::icosphere;

// n x n cells of [0, size]^2 at z = 0, all split along the same diagonal
// (but for the two cells at the square's corners that the diagonal misses,
// unless `single_face_corners`): right isosceles triangles, whose 90° corners
// are outside [30°, 89.99°].
TriangleMesh right_grid(int n, double size, bool single_face_corners = false) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.positions.emplace_back(size * i / n, size * j / n, 0.0);
  }
  auto id = [n](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      const bool corner = (i == n - 1 && j == 0) || (i == 0 && j == n - 1);
      if (corner && !single_face_corners) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  }
  return m;
}

TriangleMesh rounded_to_float(TriangleMesh m) {
  for (Vec3& p : m.positions) {
    for (int i = 0; i < 3; ++i) p[i] = static_cast<double>(static_cast<float>(p[i]));
  }
  return m;
}

bool touches_boundary(const Triangle& t, const std::set<uint32_t>& boundary) {
  return boundary.count(t[0]) || boundary.count(t[1]) || boundary.count(t[2]);
}

// Every triangle: no angle over 90° (is_obtuse's 1e-6° tolerance), none
// below 30°, or below 20° where a face touches the boundary. Returns the
// number of faces that break it, after printing the first few.
size_t count_outside(const TriangleMesh& m, double min_deg = 30, double boundary_min_deg = 20) {
  const std::set<uint32_t> boundary = boundary_vertices(m);
  size_t bad = 0;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const Triangle& t = m.triangles[i];
    const TriangleAngles a =
        triangle_angles(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
    const double lo = touches_boundary(t, boundary) ? boundary_min_deg : min_deg;
    if (is_obtuse(a.max_deg, 90) || is_below_min(a.min_deg, lo)) {
      if (bad++ < 5) {
        std::printf("  face %zu outside: [%.4f°, %.4f°]%s\n", i, a.min_deg, a.max_deg,
                    touches_boundary(t, boundary) ? " (boundary)" : "");
      }
    }
  }
  return bad;
}

// Largest distance from a boundary vertex of `out` to the boundary polyline
// of `in` (brute force: the shared meshes have a few hundred boundary edges).
double boundary_drift(const TriangleMesh& in, const TriangleMesh& out) {
  std::map<std::pair<uint32_t, uint32_t>, int> count;
  for (const Triangle& t : in.triangles) {
    for (int i = 0; i < 3; ++i) ++count[std::minmax(t[i], t[(i + 1) % 3])];
  }
  std::vector<std::pair<Vec3, Vec3>> segments;
  for (const auto& [e, n] : count) {
    if (n == 1) segments.emplace_back(in.positions[e.first], in.positions[e.second]);
  }
  double worst = 0;
  for (uint32_t v : boundary_vertices(out)) {
    const Vec3& p = out.positions[v];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : segments) {
      const Vec3 ab = b - a;
      const double t = std::clamp(((p - a) | ab) / std::max(ab.sqrnorm(), 1e-300), 0.0, 1.0);
      best = std::min(best, (a + t * ab - p).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

void expect_valid_topology(const MeshQuality& in, const MeshQuality& out) {
  EXPECT_EQ(out.non_manifold_edges, 0u);
  EXPECT_EQ(out.non_manifold_vertices, 0u);
  EXPECT_EQ(out.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(out.degenerate_faces, 0u);
  EXPECT_EQ(out.unreferenced_vertices, 0u);
  EXPECT_EQ(out.components, in.components);
  EXPECT_EQ(out.boundary_loops, in.boundary_loops);
  EXPECT_EQ(out.euler_characteristic, in.euler_characteristic);
}

// --- options, dispatch, bad input --------------------------------------------

TEST(LocalRemeshing, IsTheDefaultMethod) {
  EXPECT_EQ(RemeshOptions{}.method, RemeshMethod::kLocal);
  EXPECT_EQ(parse_method("local"), RemeshMethod::kLocal);
  EXPECT_STREQ(to_string(RemeshMethod::kLocal), "local");
  const std::vector<std::string> names = method_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "local"), names.end());
}

TEST(LocalRemeshing, EmptyInputGivesEmptyOutput) {
  LocalReport r;
  EXPECT_TRUE(remesh_local({}, {.target_edge_length = 0.1}, {}, &r).empty());
  EXPECT_TRUE(remesh({}, {.method = RemeshMethod::kLocal}).empty());
}

TEST(LocalRemeshing, RejectsOptionsOutOfRange) {
  const TriangleMesh m = icosphere(1);
  EXPECT_THROW(remesh_local(m, {}), std::invalid_argument);  // no length, no keep_size
  EXPECT_THROW(remesh_local(m, {.target_edge_length = 0.1, .angles = {.min_angle_deg = 70}}),
               std::invalid_argument);
  EXPECT_THROW(remesh_local(m, {.target_edge_length = 0.1, .max_rounds = -1}),
               std::invalid_argument);
  EXPECT_THROW(remesh_local(m, {.target_edge_length = 1e-6}), std::invalid_argument);  // 50M+
}

TEST(LocalRemeshing, NonManifoldInputIsBadInputNamingTheProblem) {
  // Three faces on one edge.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  try {
    remesh(m, {.method = RemeshMethod::kLocal, .target_edge_length = 0.3});
    FAIL() << "non-manifold input accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("non-manifold"), std::string::npos) << e.what();
  }
  EXPECT_THROW(remesh(m, {.method = RemeshMethod::kIsotropic, .target_edge_length = 0.3}),
               InputError);
}

// --- hand-made configurations -------------------------------------------------

TEST(LocalRemeshing, RightTrianglesOfAFlatGridAreFixedInPlace) {
  // Every face has a 90° corner: outside the working bound [30.01°, 89.99°].
  const TriangleMesh in = right_grid(8, 1.0);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.keep_size = true}, {}, &r);
  EXPECT_EQ(r.bad_initial, in.triangles.size());
  // Every face within [30°, 90°]; a few along the straight boundary keep an
  // exact 90° (outside the working margin).
  EXPECT_EQ(count_outside(out), 0u) << r;
  const MeshQuality qi = measure_quality(in), qo = measure_quality(out);
  expect_valid_topology(qi, qo);
  EXPECT_NEAR(qo.area, 1.0, 1e-9);  // flat, and the square's corners stay
  EXPECT_NEAR(qo.bbox_min[0], 0, 1e-12);
  EXPECT_NEAR(qo.bbox_max[1], 1, 1e-12);
}

// A 90° corner of the boundary held by a single face (its angle there is the
// corner's, exactly 90°, outside [30.01°, 89.99°]): splitting the diagonal
// opposite it gives the corner two faces, and the new vertex and its ring move
// until every face is inside the bound. (The bunny's base, where a boundary
// vertex next to a 23.6° corner has two faces on a straight stretch, needs a
// split of an edge of its other face instead: see the bunny cases below.)
TEST(LocalRemeshing, SingleFaceRightCornerOfTheBoundaryIsFixed) {
  const TriangleMesh in = right_grid(8, 1.0, true);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.keep_size = true}, {}, &r);
  EXPECT_EQ(count_outside(out), 0u) << r;
}

TEST(LocalRemeshing, ObtuseFacesAroundADisplacedSphereVertexAreFixed) {
  // Sliding one vertex of a fine icosphere towards a neighbour makes obtuse
  // and thin faces around it; keep_size repairs just those.
  TriangleMesh in = icosphere(3);
  const Vec3 p = in.positions[0], q = in.positions[in.triangles[0][1]];
  in.positions[0] = (0.4 * p + 0.6 * q).normalized();
  const MeshQuality qi = measure_quality(in);
  ASSERT_GT(qi.obtuse_triangles, 0u);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.keep_size = true}, {}, &r);
  EXPECT_EQ(count_outside(out), 0u) << r;
  const MeshQuality qo = measure_quality(out);
  expect_valid_topology(qi, qo);
  EXPECT_NEAR(static_cast<double>(qo.faces), static_cast<double>(qi.faces), 0.02 * qi.faces);
  const AabbTree tree(in);
  for (const Vec3& v : out.positions) EXPECT_LT(tree.closest_point(v).sqr_distance, 1e-20);
}

TEST(LocalRemeshing, SphereMeetsTheBoundAtATargetLength) {
  const TriangleMesh in = icosphere(4);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.1}, {}, &r);
  EXPECT_EQ(count_outside(rounded_to_float(out)), 0u) << r;
  EXPECT_TRUE(r.bound_met) << r;
  expect_valid_topology(measure_quality(in), measure_quality(out));
  EXPECT_LT(surface_distance(out, in).hausdorff, 0.01);
}

// Far finer than the input (12 faces to ~40k): the start is the input's
// uniform subdivision, a regular grid of right triangles that the isotropic
// passes do not all break up (5400 bad faces after them); the repairs must
// still reach the bound, close to the cube and with its corners kept.
TEST(LocalRemeshing, CubeOfTwelveFacesMeetsTheBoundFarBelowItsSize) {
  const TriangleMesh in = test::cube(1);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.02}, {}, &r);
  EXPECT_EQ(count_outside(rounded_to_float(out)), 0u) << r;
  EXPECT_TRUE(r.bound_met) << r;
  expect_valid_topology(measure_quality(in), measure_quality(out));
  EXPECT_GT(out.triangles.size(), 30000u);
  // Repairs may rewrite a face across a crease within their tolerance (face
  // centroids within L/4 of the input): 0.22 L here.
  EXPECT_LT(surface_distance(out, in).hausdorff, 0.3 * 0.02);
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    EXPECT_TRUE(std::any_of(out.positions.begin(), out.positions.end(), [&](const Vec3& p) {
      return (p - corner).sqrnorm() == 0;
    })) << corner;
  }
}

// The MultiUVTest cube (issue 15): twelve exact right isosceles triangles
// (in float32 four measure 90.00001°) at the length the CLI picks to keep
// their number. No repair helps (every edge is a feature or a 90° diagonal
// between fixed corners), so the rounds stall and the fallback must refine
// the square faces; its time is in the report.
TEST(LocalRemeshing, CubeOfTwelveRightTrianglesAtItsOwnSizeMeetsTheBound) {
  const std::string path = test::shared_mesh("../assets/MultiUVTest/MultiUVTest.gltf");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared assets";
  const TriangleMesh in = read_mesh_file(path).combined();
  ASSERT_EQ(in.triangles.size(), 12u);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 2.2846}, {}, &r);
  const MeshQuality q = measure_quality(rounded_to_float(out));
  EXPECT_EQ(count_outside(rounded_to_float(out)), 0u) << r;
  EXPECT_EQ(q.obtuse_triangles, 0u) << r;
  EXPECT_EQ(q.triangles_below_min_angle, 0u) << r;
  EXPECT_TRUE(r.bound_met) << r;
  EXPECT_GT(r.fallback_passes, 0) << r;
  EXPECT_GT(r.refined_edges, 0u) << r;
  EXPECT_GT(r.fallback_ms, 0.0) << r;
  expect_valid_topology(measure_quality(in), q);
  // Its edges kept: released, they let the repairs cut its corners by up to
  // L/4, which here is 13.6 % of its diagonal (issue 15).
  EXPECT_EQ(r.released_feature_edges, 0u) << r;
  EXPECT_LT(surface_distance(out, in).hausdorff_percent_bbox, 0.01);
}

// A remeshed output is already inside the bound at its own size: remeshed
// again it comes back as it is (its vertices, and so its attributes, exact),
// unless a finer size is asked.
TEST(LocalRemeshing, InputAlreadyInTheBoundAtTheTargetSizeIsReturnedAsIs) {
  const TriangleMesh once =
      rounded_to_float(remesh_local(icosphere(4), {.target_edge_length = 0.1}));
  ASSERT_EQ(count_outside(once), 0u);
  LocalReport r;
  const TriangleMesh twice = remesh_local(once, {.target_edge_length = 0.1}, {}, &r);
  EXPECT_EQ(twice.positions, once.positions);
  EXPECT_EQ(twice.triangles, once.triangles);
  EXPECT_TRUE(r.bound_met) << r;
  EXPECT_EQ(r.rounds, 0) << r;
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("returned as is"), std::string::npos) << r;
  const TriangleMesh finer = remesh_local(once, {.target_edge_length = 0.05}, {}, &r);
  EXPECT_GT(finer.triangles.size(), 3 * once.triangles.size());
}

// The same without the asset: a low-poly cube whose target edge is longer
// than its own edges, each square face split into right triangles the bound
// refuses (90° exactly), so nothing helps but more vertices. Released, its
// edges would let the repairs round the cube off by up to L/4.
class LowPolyCube : public ::testing::TestWithParam<double> {};

// At θmin 40° too: refining with the edges kept meets the bound, and a
// refinement that let them go (fewer faces over θmax, corners cut 16 % of
// the diagonal deep) must not be kept before that was tried.
TEST_P(LowPolyCube, KeepsItsEdgesAndCorners) {
  const TriangleMesh in = test::cube(1);
  LocalReport r;
  const TriangleMesh out = remesh_local(
      in, {.target_edge_length = 1.1, .angles = {.min_angle_deg = GetParam()}}, {}, &r);
  EXPECT_EQ(count_outside(rounded_to_float(out)), 0u) << r;
  EXPECT_TRUE(r.bound_met) << r;
  expect_valid_topology(measure_quality(in), measure_quality(out));
  EXPECT_EQ(r.released_feature_edges, 0u) << r;
  EXPECT_LT(surface_distance(out, in).hausdorff_percent_bbox, 0.01);
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    EXPECT_TRUE(std::any_of(out.positions.begin(), out.positions.end(), [&](const Vec3& p) {
      return (p - corner).sqrnorm() == 0;
    })) << corner;
  }
}

INSTANTIATE_TEST_SUITE_P(LocalRemeshing, LowPolyCube, ::testing::Values(30.0, 40.0),
                         [](const auto& info) {
                           return "at_" + std::to_string(static_cast<int>(info.param));
                         });

// A fin that repairing the dirty beetle cut off (issue 15): three faces round
// a vertex 0.0007 from a corner of their open boundary, remeshed at its own
// at lengths a few percent off its own. From one isotropic start the repairs
// ended with 1 or 2 faces over 90° at each (and up to 6, up to 110.8°, at
// others nearby); another start found a mesh within θmax, which the report
// says.
TEST(LocalRemeshing, AFinLeftOverThetaMaxIsRemeshedFromAnotherStart) {
  const TriangleMesh fin{{{0.10361968, 0.490609731, 0.338633381},
                          {0.0993202179, 0.518826203, 0.324495149},
                          {0.10361968, 0.514587733, 0.317795986},
                          {0.099378, 0.519117, 0.32375}},
                         {{2, 3, 1}, {0, 3, 2}, {1, 3, 0}}};
  size_t started_again = 0;
  for (double k : {1.02, 1.03, 1.05}) {
    SCOPED_TRACE(k);
    LocalReport r;
    const TriangleMesh out = remesh_local(fin, {.target_edge_length = k * 0.0030434}, {}, &r);
    EXPECT_EQ(measure_quality(rounded_to_float(out)).obtuse_triangles, 0u) << r;
    EXPECT_EQ(r.obtuse_left, 0u) << r;
    EXPECT_LE(r.restarts, 4);
    expect_valid_topology(measure_quality(fin), measure_quality(out));
    std::printf("fin at %.2f x: %zu faces, %s\n", k, out.triangles.size(),
                r.warnings.empty() ? "" : r.warnings.back().c_str());
    started_again += std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("faces over θmax: kept the run at") != std::string::npos;
    });
  }
  // The case the test is about happened (it depends on the isotropic start).
  EXPECT_GT(started_again, 0u);
}

// A part thinner than the target edge (issue 15: a chain link, a bead) is
// remeshed at the length of its own dimensions, not lost in the big part's
// edges nor left with faces the repairs cannot move.
TEST(LocalRemeshing, ThinPartIsSizedByItsOwnDimensions) {
  TriangleMesh in = icosphere(3);
  TriangleMesh bead = icosphere(2);
  for (Vec3& p : bead.positions) p = 0.05 * p + Vec3(3, 0, 0);
  append(in, bead);
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.3}, {}, &r);
  const MeshQuality q = measure_quality(rounded_to_float(out));
  EXPECT_EQ(count_outside(rounded_to_float(out)), 0u) << r;
  EXPECT_TRUE(r.bound_met) << r;
  expect_valid_topology(measure_quality(in), q);
  size_t bead_faces = 0;
  for (const Triangle& t : out.triangles) bead_faces += out.positions[t[0]][0] > 2;
  EXPECT_GE(bead_faces, 20u);
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("thinner than the target edge") != std::string::npos;
  })) << r;
}

TEST(LocalRemeshing, ProgressIsReportedAndCanCancel) {
  const TriangleMesh in = icosphere(3);
  std::vector<std::string> stages;
  remesh_local(in, {.target_edge_length = 0.1}, StopToken([&](double f, std::string_view stage) {
                 EXPECT_GE(f, 0.0);
                 EXPECT_LE(f, 1.0);
                 stages.emplace_back(stage);
                 return true;
               }));
  EXPECT_NE(std::find(stages.begin(), stages.end(), "isotropic"), stages.end());
  int calls = 0;
  EXPECT_THROW(
      remesh_local(in, {.target_edge_length = 0.1}, StopToken([&](double, std::string_view stage) {
                     ++calls;
                     return stage != "local";
                   })),
      Cancelled);
  EXPECT_GT(calls, 0);
  EXPECT_THROW(remesh(in, {.method = RemeshMethod::kLocal, .target_edge_length = 0.1},
                      [](double, std::string_view) { return false; }),
               Cancelled);
}

TEST(LocalRemeshing, TimeBudgetStopsTheRepairsWithAValidMesh) {
  const TriangleMesh in = icosphere(4);
  LocalReport r;
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.03}, StopToken({}, 1e-9), &r);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  budget 1 ns: %.3f s, %d isotropic passes, %d rounds\n", s, r.isotropic.iterations,
              r.rounds);
  EXPECT_EQ(r.isotropic.iterations, 1);  // at least one pass runs
  EXPECT_EQ(r.rounds, 0);
  EXPECT_TRUE(r.out_of_budget || r.bound_met);
  expect_valid_topology(measure_quality(in), measure_quality(out));
}

// --- the shared meshes ---------------------------------------------------------

struct SharedCase {
  const char* model;
  double scale;          // of the PEERS length L
  double max_hausdorff;  // % of the bbox diagonal: 1.25 x CGAL's at L (PEERS.md), or less
  bool expect_bound = true;
};

// Hausdorff bounds: 1.25 x CGAL 5.5 (5 iterations) at L from PEERS.md; fandisk
// at most 0.3% with its features kept. At L/2 and 2L there is no CGAL figure:
// the bound is the same as at L scaled by the length (the error of a sampling
// grows linearly with it near tips and creases), i.e. 1.25 x CGAL x scale.
std::vector<SharedCase> shared_cases() {
  return {
      // A 23.6° corner of the base 0.25 L from a reflex one: the boundary
      // vertex between them gets its third face from a forced split.
      {"stanford-bunny", 1, 1.25 * 0.280},
      {"spot", 1, 1.25 * 1.156},
      {"fandisk", 1, 0.3},
      {"rocker-arm", 1, 1.25 * 0.482},
      {"homer", 1, 1.25 * 0.654},
      {"cheburashka", 1, 1.25 * 0.780},
      // A 177.6° sliver of the scan stands across a 0.02 L step at
      // (-0.0691, 0.1526, -0.0476): the isotropic mesh copies it as a chain of
      // slivers, which must be unfolded (see reference_normal), not split into
      // a crumpled cluster of tiny faces.
      {"stanford-bunny", 0.5, 1.25 * 0.280 * 0.5},
      {"spot", 0.5, 1.25 * 1.156 * 0.5},
      {"fandisk", 0.5, 0.3},
      {"rocker-arm", 0.5, 1.25 * 0.482 * 0.5},
      {"homer", 0.5, 1.25 * 0.654 * 0.5},
      {"cheburashka", 0.5, 1.25 * 0.780 * 0.5},
      {"stanford-bunny", 2, 1.25 * 0.280 * 2},
      {"spot", 2, 1.25 * 1.156 * 2},
      {"fandisk", 2, 0.6},
      {"rocker-arm", 2, 1.25 * 0.482 * 2},
      {"homer", 2, 1.25 * 0.654 * 2},
      {"cheburashka", 2, 1.25 * 0.780 * 2},
  };
}

class LocalSharedMesh : public ::testing::TestWithParam<SharedCase> {};

TEST_P(LocalSharedMesh, MeetsTheBoundOnEveryTriangle) {
  const SharedCase c = GetParam();
  const std::string path = test::shared_mesh(std::string(c.model) + ".obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  const MeshQuality qi = measure_quality(in);
  const double L = test::peer_length(qi, c.scale);
  LocalReport r;
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh raw = remesh_local(in, {.target_edge_length = L}, {}, &r);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const TriangleMesh out = rounded_to_float(raw);
  const MeshQuality qo = measure_quality(out);
  const SurfaceDistance d = surface_distance(out, in);
  std::printf(
      "  %s at %.2g L: %zu faces, angles [%.3f°, %.3f°], %zu obtuse, %zu below 30°, "
      "Hausdorff %.3f%%, %.2f s; %d rounds, %zu splits, %zu collapses, %zu flips, %zu "
      "moves, %zu feature edges released\n",
      c.model, c.scale, qo.faces, qo.min_angle_deg, qo.max_angle_deg, qo.obtuse_triangles,
      qo.triangles_below_min_angle, d.hausdorff_percent_bbox, s, r.rounds, r.splits, r.collapses,
      r.flips, r.relocations + r.smoothing_moves, r.released_feature_edges);
  expect_valid_topology(qi, qo);
  EXPECT_LE(d.hausdorff_percent_bbox, c.max_hausdorff);
  // Boundary vertices stay on the input's boundary (up to the float rounding).
  if (qi.boundary_edges > 0) {
    EXPECT_LT(boundary_drift(in, out), 1e-6 * qi.bbox_diagonal);
  }
  if (c.expect_bound) {
    EXPECT_EQ(count_outside(out), 0u) << r;
    EXPECT_EQ(qo.obtuse_triangles, 0u);
    if (qi.boundary_edges == 0) {
      EXPECT_EQ(qo.triangles_below_min_angle, 0u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(LocalPeers, LocalSharedMesh, ::testing::ValuesIn(shared_cases()),
                         [](const ::testing::TestParamInfo<SharedCase>& info) {
                           return test::peer_case_name(info.param.model, info.param.scale);
                         });

// θmax first (issue 21): at a θmin the shared meshes cannot all reach, the
// output still has no angle over θmax, and the report says θmin was out of
// reach wherever faces are left below it. One repair evaluated per face per
// pass (instead of 20) keeps each case to seconds: the fallback must get
// there with that too. The bunny (70k faces, 20-50 s on a loaded machine)
// is left to the CLI measurements.
struct OutOfReachCase {
  const char* model;
  double min_angle_deg;
};

class LocalOutOfReach : public ::testing::TestWithParam<OutOfReachCase> {};

TEST_P(LocalOutOfReach, NoAngleOverThetaMax) {
  const OutOfReachCase c = GetParam();
  const std::string path = test::shared_mesh(std::string(c.model) + ".obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  const double L = test::peer_length(measure_quality(in), 1);
  LocalReport r;
  const TriangleMesh raw = remesh_local(
      in, {.target_edge_length = L, .angles = {c.min_angle_deg, 90}, .max_attempts_per_face = 1},
      {}, &r);
  const TriangleMesh out = rounded_to_float(raw);
  const MeshQuality q = measure_quality(out, {.min_angle_deg = c.min_angle_deg});
  std::printf(
      "  %s at θmin %g: %zu faces, angles [%.3f°, %.3f°], %zu obtuse, %zu below θmin, "
      "%d fallback passes (θmin down to %g°, %.0f ms)\n",
      c.model, c.min_angle_deg, q.faces, q.min_angle_deg, q.max_angle_deg, q.obtuse_triangles,
      q.triangles_below_min_angle, r.fallback_passes, r.fallback_min_angle_deg, r.fallback_ms);
  EXPECT_EQ(q.obtuse_triangles, 0u) << r;
  EXPECT_EQ(r.obtuse_left, 0u) << r;
  EXPECT_EQ(q.degenerate_faces, 0u);
  // More faces below θmin than the boundary and the input's sharp corners
  // (forced) can account for: some are unmet.
  if (r.below_min_left > r.boundary_below_min + r.forced_below_min) {
    EXPECT_TRUE(r.min_angle_out_of_reach) << r;
    EXPECT_FALSE(r.bound_met) << r;
  }
  EXPECT_NEAR(r.min_angle_deg, q.min_angle_deg, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    LocalThetaMaxFirst, LocalOutOfReach,
    ::testing::Values(OutOfReachCase{"fandisk", 45}, OutOfReachCase{"spot", 45},
                      OutOfReachCase{"rocker-arm", 45}, OutOfReachCase{"homer", 45},
                      OutOfReachCase{"cheburashka", 45}, OutOfReachCase{"fandisk", 50},
                      OutOfReachCase{"spot", 50}, OutOfReachCase{"rocker-arm", 50},
                      OutOfReachCase{"homer", 50}, OutOfReachCase{"cheburashka", 50}),
    [](const ::testing::TestParamInfo<OutOfReachCase>& info) {
      std::string name = std::string(info.param.model) + "_at_" +
                         std::to_string(static_cast<int>(info.param.min_angle_deg));
      std::replace(name.begin(), name.end(), '-', '_');
      return name;
    });

TEST(LocalSharedMeshes, SameInputSameOutputBitForBit) {
  const std::string path = test::shared_mesh("spot.obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  const RemeshOptions o{.method = RemeshMethod::kLocal};
  const TriangleMesh a = remesh(in, o), b = remesh(in, o);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.triangles, b.triangles);
  for (size_t i = 0; i < a.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a.positions[i][k], b.positions[i][k]);
  }
}

TEST(LocalSharedMeshes, TargetFacesLandsWithinTenPercent) {
  const std::string path = test::shared_mesh("homer.obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  for (uint64_t n : {3000u, 12000u, 30000u}) {
    MethodReport r;
    const TriangleMesh out =
        remesh(in, {.method = RemeshMethod::kLocal, .target_faces = n}, {}, &r);
    std::printf("  homer, %llu faces asked: %zu made\n", static_cast<unsigned long long>(n),
                out.triangles.size());
    EXPECT_NEAR(static_cast<double>(out.triangles.size()), static_cast<double>(n), 0.1 * n);
    EXPECT_EQ(count_outside(out), 0u);
  }
  // Neither target: about the input's face count.
  const TriangleMesh same = remesh(in, {.method = RemeshMethod::kLocal});
  EXPECT_NEAR(static_cast<double>(same.triangles.size()), static_cast<double>(in.triangles.size()),
              0.1 * in.triangles.size());
}

TEST(LocalSharedMeshes, KeepSizePostProcessesAnIsotropicResult) {
  // Another remesher's output (here our isotropic one, which leaves obtuse
  // faces like CGAL's) gets fixed with few changes.
  const std::string path = test::shared_mesh("rocker-arm.obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  const MeshQuality qi = measure_quality(in);
  const double L = edge_length_for_faces(qi.area, qi.faces);
  const TriangleMesh iso = remesh_isotropic(in, {.target_edge_length = L});
  const MeshQuality q_iso = measure_quality(iso);
  ASSERT_GT(q_iso.triangles_outside_bound, 0u);
  LocalReport r;
  const TriangleMesh out = rounded_to_float(remesh_local(iso, {.keep_size = true}, {}, &r));
  const MeshQuality qo = measure_quality(out);
  std::printf("  rocker-arm isotropic: %zu faces, %zu outside the bound -> %zu faces, %zu; %s\n",
              q_iso.faces, q_iso.triangles_outside_bound, qo.faces, qo.triangles_outside_bound,
              ::testing::PrintToString(r.splits + r.collapses).c_str());
  EXPECT_EQ(count_outside(out), 0u) << r;
  expect_valid_topology(q_iso, qo);
  EXPECT_NEAR(static_cast<double>(qo.faces), static_cast<double>(q_iso.faces), 0.01 * q_iso.faces);
  EXPECT_EQ(r.isotropic.iterations, 0);
  // Changed as little as needed: the result stays on the isotropic mesh.
  EXPECT_LT(surface_distance(out, iso).hausdorff_percent_bbox, 0.2);
}

}  // namespace
}  // namespace nonobtuse
