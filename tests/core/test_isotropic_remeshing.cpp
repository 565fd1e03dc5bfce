// Isotropic remeshing (and the OpenMesh conversion it starts with) on
// hand-built surfaces with known answers — a sphere, a flat square with a
// boundary, a cube with sharp edges, a degenerate face, bad topology — and on
// the shared meshes at the PEERS protocol length L = sqrt(4A / (sqrt(3) F)).
#include "remesh/isotropic_remeshing.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/feature_detection.h"
#include "remesh/remesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

using namespace test;

constexpr double kPi = std::numbers::pi;

// The boundary edges of a mesh as segments, for "stays on the input's boundary".
TriangleMesh boundary_segments(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> count;
  for (const Triangle& t : m.triangles) {
    for (int i = 0; i < 3; ++i) ++count[std::minmax(t[i], t[(i + 1) % 3])];
  }
  TriangleMesh s;
  for (const auto& [e, n] : count) {
    if (n != 1) continue;
    const auto i = static_cast<uint32_t>(s.positions.size());
    s.positions.push_back(m.positions[e.first]);
    s.positions.push_back(m.positions[e.second]);
    s.triangles.push_back({i, i + 1, i + 1});
  }
  return s;
}

bool has_position(const TriangleMesh& m, const Vec3& p) {
  return std::find(m.positions.begin(), m.positions.end(), p) != m.positions.end();
}

// Invariants every output must have.
void expect_valid_output(const TriangleMesh& input, const TriangleMesh& out,
                         const MeshQuality& q_out) {
  const MeshQuality q_in = measure_quality(input);
  EXPECT_EQ(q_out.non_manifold_edges, 0u);
  EXPECT_EQ(q_out.non_manifold_vertices, 0u);
  EXPECT_EQ(q_out.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(q_out.degenerate_faces, 0u);
  EXPECT_EQ(q_out.unreferenced_vertices, 0u);
  EXPECT_EQ(q_out.components, q_in.components);
  EXPECT_EQ(q_out.boundary_loops, q_in.boundary_loops);
  EXPECT_EQ(q_out.euler_characteristic, q_in.euler_characteristic);
  if (q_in.boundary_edges == 0) {
    EXPECT_EQ(q_out.boundary_edges, 0u);
  }
  EXPECT_FALSE(out.triangles.empty());
}

// --- edge_length_for_faces -------------------------------------------------

TEST(IsotropicEdgeLength, InvertsTheEquilateralArea) {
  // 1000 equilateral triangles of side 0.5 cover 1000 * sqrt(3)/4 * 0.25.
  const double area = 1000 * std::sqrt(3.0) / 4 * 0.25;
  EXPECT_NEAR(edge_length_for_faces(area, 1000), 0.5, 1e-12);
  EXPECT_EQ(edge_length_for_faces(area, 0), 0);
  EXPECT_EQ(edge_length_for_faces(0, 10), 0);
}

// --- conversion ------------------------------------------------------------

TEST(IsotropicOpenMeshConvert, RoundTripDropsUnreferencedAndRepeatedIndexFaces) {
  TriangleMesh m = alternating_grid(2, 1.0);
  m.positions.emplace_back(5, 5, 5);  // unreferenced
  m.triangles.push_back({0, 0, 1});   // repeated index: no area, no valid edges
  ConversionReport r;
  const TriMesh om = to_openmesh(m, &r);
  EXPECT_EQ(r.unreferenced_vertices, 1u);
  EXPECT_EQ(r.repeated_index_faces, 1u);
  const TriangleMesh back = from_openmesh(om);
  EXPECT_EQ(back.positions.size(), 9u);
  ASSERT_EQ(back.triangles.size(), 8u);
  // Same faces up to rotation of each triple.
  for (size_t f = 0; f < 8; ++f) {
    std::array<uint32_t, 3> a = m.triangles[f], b = back.triangles[f];
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    std::rotate(b.begin(), std::min_element(b.begin(), b.end()), b.end());
    EXPECT_EQ(a, b);
  }
}

TEST(IsotropicOpenMeshConvert, RefusesNonManifoldInputNamingTheProblem) {
  auto message = [](const TriangleMesh& m) {
    try {
      (void)to_openmesh(m);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Three faces on edge (0, 1).
  const TriangleMesh fin{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                         {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
  EXPECT_NE(message(fin).find("has 3 faces"), std::string::npos) << message(fin);
  // Two triangles sharing only vertex 0.
  const TriangleMesh bowtie{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}},
                            {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_NE(message(bowtie).find("bow-tie"), std::string::npos) << message(bowtie);
  // Second face flipped.
  const TriangleMesh flipped{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
  TriangleMesh bad = flipped;
  bad.triangles[1] = {0, 3, 2};
  EXPECT_EQ(message(flipped), "no error");
  EXPECT_NE(message(bad).find("orientation"), std::string::npos) << message(bad);
  EXPECT_THROW(remesh_isotropic(fin, {.target_edge_length = 0.3}), InputError);
}

// --- the remesher on hand-built surfaces -----------------------------------

TEST(IsotropicRemeshing, EmptyInputGivesEmptyOutput) {
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic({}, {.target_edge_length = 1}, {}, &r);
  EXPECT_TRUE(out.triangles.empty());
  EXPECT_TRUE(out.positions.empty());
  EXPECT_EQ(r.iterations, 0);
}

TEST(IsotropicRemeshing, RejectsOptionsOutOfRange) {
  const TriangleMesh m = alternating_grid(2, 1.0);
  EXPECT_THROW(remesh_isotropic(m, {}), std::invalid_argument);  // no length
  EXPECT_THROW(remesh_isotropic(m, {.target_edge_length = -1}), std::invalid_argument);
  EXPECT_THROW(remesh_isotropic(m, {.target_edge_length = std::nan("")}), std::invalid_argument);
  EXPECT_THROW(remesh_isotropic(m, {.target_edge_length = 0.1, .iterations = -1}),
               std::invalid_argument);
  EXPECT_THROW(remesh_isotropic(m, {.target_edge_length = 0.1, .feature_angle_deg = 181}),
               std::invalid_argument);
  // A length in the wrong unit (1e-5 of the square's side: ~1e10 faces).
  EXPECT_THROW(remesh_isotropic(m, {.target_edge_length = 1e-5}), std::invalid_argument);
}

TEST(IsotropicRemeshing, SphereKeepsItsAreaAndGetsTheTargetLength) {
  const TriangleMesh in = icosphere(4);  // 5120 faces, edges ~0.06
  const double L = 0.15;
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(out);
  SCOPED_TRACE(testing::Message() << q << "\n" << r);
  expect_valid_output(in, out, q);
  EXPECT_EQ(r.iterations, 5);
  EXPECT_GT(r.collapses, 0u);
  EXPECT_EQ(r.feature_edges, 0u);
  EXPECT_NEAR(q.edge_length.mean / L, 1.0, 0.2);
  EXPECT_NEAR(q.area / (4 * kPi), 1.0, 0.01);
  EXPECT_GT(q.min_angle_deg, 30.0);
  EXPECT_LT(q.max_angle_deg, 100.0);
  for (const Vec3& p : out.positions) EXPECT_NEAR(p.norm(), 1.0, 0.01);
}

TEST(IsotropicRemeshing, WithoutProjectionVerticesLeaveTheSurface) {
  const TriangleMesh in = icosphere(4);
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = 0.15, .project = false});
  expect_valid_output(in, out, measure_quality(out));
  // Tangential moves cut chords under the sphere; nothing puts them back.
  double lowest = 1;
  for (const Vec3& p : out.positions) lowest = std::min(lowest, p.norm());
  EXPECT_LT(lowest, 0.999);
  EXPECT_GT(lowest, 0.9);
}

TEST(IsotropicRemeshing, RefinesACoarseSphere) {
  const TriangleMesh in = icosphere(1);  // 80 faces, edges ~0.6
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = 0.2}, {}, &r);
  const MeshQuality q = measure_quality(out);
  SCOPED_TRACE(testing::Message() << q << "\n" << r);
  expect_valid_output(in, out, q);
  EXPECT_GT(r.splits, 0u);
  EXPECT_GT(out.triangles.size(), 4 * in.triangles.size());
  EXPECT_NEAR(q.edge_length.mean / 0.2, 1.0, 0.2);
  // Every vertex lies on the input polyhedron.
  const AabbTree tree(in);
  for (const Vec3& p : out.positions) EXPECT_LT(tree.closest_point(p).sqr_distance, 1e-20);
}

TEST(IsotropicRemeshing, SquareKeepsItsBoundaryAndCorners) {
  const TriangleMesh in = alternating_grid(10, 1.0);
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = 0.17}, {}, &r);
  const MeshQuality q = measure_quality(out);
  SCOPED_TRACE(testing::Message() << q << "\n" << r);
  expect_valid_output(in, out, q);
  EXPECT_EQ(q.boundary_loops, 1u);
  EXPECT_NEAR(q.area, 1.0, 1e-12);  // boundary vertices only slide along the sides
  for (const Vec3& corner : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}) {
    EXPECT_TRUE(has_position(out, corner)) << corner;
  }
  const AabbTree sides(boundary_segments(in));
  for (uint32_t v : boundary_vertices(out)) {
    EXPECT_LT(sides.closest_point(out.positions[v]).sqr_distance, 1e-24) << out.positions[v];
  }
  for (const Vec3& p : out.positions) EXPECT_EQ(p[2], 0.0);
  EXPECT_GT(q.min_angle_deg, 25.0);
}

TEST(IsotropicRemeshing, CubeKeepsItsCreasesOnlyWithFeatures) {
  const TriangleMesh in = cube(6);
  const double L = 0.1;
  IsotropicReport r;
  const TriangleMesh sharp = remesh_isotropic(in, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(sharp);
  SCOPED_TRACE(testing::Message() << q << "\n" << r);
  expect_valid_output(in, sharp, q);
  EXPECT_EQ(r.feature_edges, 12u * 6u);
  EXPECT_EQ(r.corners, 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(has_position(sharp, Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1))) << i;
  }
  // On the surface, with the creases kept: the same solid.
  const SurfaceDistance d = surface_distance(sharp, in);
  EXPECT_LT(d.hausdorff, 1e-9) << d;
  EXPECT_NEAR(q.area, 6.0, 1e-9);
  EXPECT_NEAR(q.edge_length.mean / L, 1.0, 0.2);

  // With features off the creases are cut: a real, visible error.
  const TriangleMesh round =
      remesh_isotropic(in, {.target_edge_length = L, .feature_angle_deg = 180});
  expect_valid_output(in, round, measure_quality(round));
  EXPECT_GT(surface_distance(round, in).hausdorff, 0.1 * L);
}

// A target far finer than the input (12 faces to ~140k): the first splits
// once bisected the cube past 1M faces and refused it as a needle; the
// uniform subdivision before them keeps them near the final count, on the
// surface and along the creases.
TEST(IsotropicRemeshing, CubeOfTwelveFacesAtAHundredthOfItsSide) {
  const TriangleMesh in = cube(1);
  const double L = 0.01;
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(out);
  SCOPED_TRACE(testing::Message() << q << "\n" << r);
  expect_valid_output(in, out, q);
  EXPECT_EQ(r.feature_edges, 12u);  // counted on the input, not on its subdivision
  EXPECT_EQ(r.corners, 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(has_position(out, Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1))) << i;
  }
  EXPECT_LT(surface_distance(out, in).hausdorff, 1e-9);
  EXPECT_NEAR(q.area, 6.0, 1e-9);
  EXPECT_NEAR(q.edge_length.mean / L, 1.0, 0.2);
  const double predicted = 6.0 / (std::sqrt(3.0) / 4 * L * L);
  EXPECT_LT(static_cast<double>(q.faces), 1.3 * predicted);
  EXPECT_LT(static_cast<double>(r.splits), 1.5 * predicted);  // no bisection far past the target
  EXPECT_GT(q.min_angle_deg, 15.0);
  EXPECT_LT(q.max_angle_deg, 140.0);
}

TEST(IsotropicRemeshing, DegenerateInputFacesAreRemoved) {
  // A strip of squares whose middle diagonal holds an extra vertex, closed by a
  // zero-area face (a, m, c): a manifold with one collinear face.
  TriangleMesh in = alternating_grid(4, 1.0);
  const uint32_t a = 1 * 5 + 1, c = 2 * 5 + 2;  // cell (1, 1) is split along a-c
  const auto m = static_cast<uint32_t>(in.positions.size());
  in.positions.push_back(0.5 * (in.positions[a] + in.positions[c]));
  // Replace face (a, b, c) of cell (1, 1) by (a, b, m), (m, b, c), and add (a, m, c).
  const uint32_t b = 1 * 5 + 2;
  auto it = std::find(in.triangles.begin(), in.triangles.end(), Triangle{a, b, c});
  ASSERT_NE(it, in.triangles.end());
  *it = {a, b, m};
  in.triangles.push_back({m, b, c});
  in.triangles.push_back({a, m, c});
  ASSERT_EQ(measure_quality(in).degenerate_faces, 1u);
  ASSERT_EQ(measure_quality(in).non_manifold_edges, 0u);

  // 0.02: far finer than the input, so the collinear face is first
  // subdivided into n^2 collinear faces, which must all go too.
  for (const double L : {0.3, 0.02}) {
    const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L});
    const MeshQuality q = measure_quality(out);
    SCOPED_TRACE(testing::Message() << "L = " << L << ": " << q);
    expect_valid_output(in, out, q);
    EXPECT_NEAR(q.area, 1.0, 1e-12);
  }
}

TEST(IsotropicRemeshing, ComponentsStaySeparate) {
  TriangleMesh in = icosphere(3);
  TriangleMesh other = icosphere(3);
  for (Vec3& p : other.positions) p += Vec3(3, 0, 0);
  append(in, other);
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = 0.2});
  const MeshQuality q = measure_quality(out);
  expect_valid_output(in, out, q);
  EXPECT_EQ(q.components, 2u);
}

TEST(IsotropicRemeshing, ZeroIterationsOnlyConverts) {
  TriangleMesh in = alternating_grid(3, 1.0);
  in.positions.emplace_back(9, 9, 9);
  IsotropicReport r;
  const TriangleMesh out =
      remesh_isotropic(in, {.target_edge_length = 0.1, .iterations = 0}, {}, &r);
  EXPECT_EQ(out.triangles.size(), in.triangles.size());
  EXPECT_EQ(out.positions.size(), in.positions.size() - 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("1 unreferenced"), std::string::npos);
}

TEST(IsotropicRemeshing, ProgressIsReportedAndCanCancel) {
  const TriangleMesh in = icosphere(3);
  std::vector<double> seen;
  (void)remesh_isotropic(in, {.target_edge_length = 0.2, .iterations = 4},
                         StopToken([&](double f, std::string_view stage) {
                           EXPECT_EQ(stage, "isotropic");
                           seen.push_back(f);
                           return true;
                         }));
  EXPECT_EQ(seen, (std::vector<double>{0, 0.25, 0.5, 0.75}));
  int calls = 0;
  EXPECT_THROW(remesh_isotropic(in, {.target_edge_length = 0.2},
                                StopToken([&](double, std::string_view) { return ++calls < 2; })),
               Cancelled);
  EXPECT_EQ(calls, 2);
}

TEST(IsotropicRemeshing, TimeBudgetStopsBetweenPasses) {
  const TriangleMesh in = icosphere(4);
  IsotropicReport r;
  (void)remesh_isotropic(in, {.target_edge_length = 0.1, .iterations = 50}, StopToken({}, 1e-9),
                         &r);
  EXPECT_EQ(r.iterations, 1);  // the first pass always runs
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("time budget"), std::string::npos);
}

TEST(IsotropicRemeshing, DispatchedAsMethodIsotropic) {
  ASSERT_EQ(parse_method("isotropic"), RemeshMethod::kIsotropic);
  EXPECT_STREQ(to_string(RemeshMethod::kIsotropic), "isotropic");
  const TriangleMesh in = icosphere(3);  // 1280 faces
  RemeshOptions o;
  o.method = RemeshMethod::kIsotropic;
  o.target_faces = 500;
  MethodReport report;
  const TriangleMesh out = remesh(in, o, {}, &report);
  EXPECT_NEAR(static_cast<double>(out.triangles.size()) / 500, 1.0, 0.25);
  EXPECT_GT(report.target_edge_length, 0);
  const auto* r = std::get_if<IsotropicReport>(&report.details);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->iterations, 5);
}

// --- the shared meshes at the PEERS protocol length -------------------------

struct SharedCase {
  const char* name;
  double max_hausdorff_percent;
};

class IsotropicSharedMesh : public testing::TestWithParam<SharedCase> {};

TEST_P(IsotropicSharedMesh, MeetsTheInvariantsAtThePeersLength) {
  const std::optional<TriangleMesh> shared = shared_obj_if_present(GetParam().name);
  if (!shared) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh& in = *shared;
  const MeshQuality q_in = measure_quality(in);
  const uint64_t F = q_in.faces > 100000 ? 50000 : q_in.faces;  // peer_length's face count
  const double L = peer_length(q_in);

  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(out);
  const SurfaceDistance d = surface_distance(out, in);
  SCOPED_TRACE(testing::Message() << "L = " << L << "\n" << q << "\n" << d << "\n" << r);
  expect_valid_output(in, out, q);
  EXPECT_NEAR(q.edge_length.mean / L, 1.0, 0.2);
  EXPECT_NEAR(static_cast<double>(q.faces) / static_cast<double>(F), 1.0, 0.25);
  EXPECT_LT(d.hausdorff_percent_bbox, GetParam().max_hausdorff_percent);

  // Same input and options, same output, bit for bit.
  const TriangleMesh again = remesh_isotropic(in, {.target_edge_length = L});
  EXPECT_EQ(again.positions, out.positions);
  EXPECT_EQ(again.triangles, out.triangles);
}

// spot is smooth (CGAL reaches 1.16% there); fandisk keeps its creases, which
// CGAL without features rounds off at about 1%.
INSTANTIATE_TEST_SUITE_P(IsotropicPeers, IsotropicSharedMesh,
                         testing::Values(SharedCase{"spot", 1.0}, SharedCase{"fandisk", 0.5},
                                         SharedCase{"stanford-bunny", 0.5}),
                         [](const testing::TestParamInfo<SharedCase>& info) {
                           std::string n = info.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(IsotropicSharedMeshes, FandiskCornersStayPut) {
  const std::optional<TriangleMesh> shared = shared_obj_if_present("fandisk");
  if (!shared) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh& in = *shared;
  const MeshQuality q_in = measure_quality(in);
  const double L = edge_length_for_faces(q_in.area, q_in.faces);
  const TriMesh om = to_openmesh(in);
  const FeatureSet f = detect_features(om, {.min_curve_length = L});
  ASSERT_GT(f.corners, 10u);
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L});
  size_t found = 0;
  for (auto v : om.vertices()) {
    int constrained = 0;
    for (auto e : om.ve_range(v)) constrained += f.edge_curve[e.idx()] != kNoCurve;
    if (constrained == 0 || constrained == 2) continue;  // not a junction or an end
    EXPECT_TRUE(has_position(out, om.point(v))) << om.point(v);
    ++found;
  }
  EXPECT_GT(found, 10u);
}

TEST(IsotropicSharedMeshes, BunnyBoundaryStaysOnTheInputBoundary) {
  const std::optional<TriangleMesh> shared = shared_obj_if_present("stanford-bunny");
  if (!shared) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh& in = *shared;
  const MeshQuality q_in = measure_quality(in);
  ASSERT_EQ(q_in.boundary_loops, 5u);
  const double L = edge_length_for_faces(q_in.area, q_in.faces);
  IsotropicReport r;
  const TriangleMesh out = remesh_isotropic(in, {.target_edge_length = L}, {}, &r);
  const MeshQuality q = measure_quality(out);
  EXPECT_EQ(q.boundary_loops, 5u);
  EXPECT_EQ(q.unreferenced_vertices, 0u);
  EXPECT_EQ(r.boundary_edges, 223u);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("1113 unreferenced"), std::string::npos) << r.warnings[0];
  const AabbTree boundary(boundary_segments(in));
  const double tol = 1e-9 * q_in.bbox_diagonal;
  const std::set<uint32_t> on_boundary = boundary_vertices(out);
  EXPECT_GT(on_boundary.size(), 100u);
  for (uint32_t v : on_boundary) {
    EXPECT_LT(std::sqrt(boundary.closest_point(out.positions[v]).sqr_distance), tol);
  }
}

}  // namespace
}  // namespace nonobtuse

namespace nonobtuse {
namespace {

// A hostile upload (a mutated spot.glb with one coordinate at -1.1e7): the
// needle's split strip outgrew 24 GiB before splitting was bounded.
TEST(IsotropicHostileInput, ANeedleIsRefusedBeforeItTakesTheMemory) {
  TriangleMesh spike = test::icosphere(3);
  spike.positions[5][0] = -1.1e7;
  // The PEERS length at its own face count, as the CLI would pick.
  const double L = test::peer_length(measure_quality(spike));
  try {
    remesh_isotropic(spike, {.target_edge_length = L});
    FAIL() << "the needle was remeshed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kTooLarge) << e.what();
    EXPECT_NE(std::string(e.what()).find("needle"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nonobtuse
