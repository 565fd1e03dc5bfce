// The guaranteed method on open input (issue 17): the output keeps the
// input's boundary loops (holes stay holes, sheets stay sheets), every
// triangle, boundary ones included, inside [30°, 90°] as stored in float32,
// and close to the input in both directions.
#include "remesh/guaranteed/guaranteed_remeshing.h"

#include "fixtures.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/guaranteed/open_surface.h"
#include "remesh/guaranteed/ring_check.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <set>
#include <string>

namespace nonobtuse {
namespace {

// `in` without the faces whose centroid `drop` selects (vertices kept:
// unreferenced ones are ignored by every measure).
TriangleMesh without(const TriangleMesh& in, const std::function<bool(const Vec3&)>& drop) {
  TriangleMesh out;
  out.positions = in.positions;
  for (const Triangle& t : in.triangles) {
    const Vec3 c = (in.positions[t[0]] + in.positions[t[1]] + in.positions[t[2]]) / 3.0;
    if (!drop(c)) out.triangles.push_back(t);
  }
  return out;
}

// `m` with its interior vertices moved in the xy plane by up to `amount`
// (deterministically): obtuse and thin triangles, so that the method has
// to remesh it rather than return it as it is.
TriangleMesh jittered(TriangleMesh m, double amount) {
  const std::set<uint32_t> boundary = test::boundary_vertices(m);
  for (uint32_t v = 0; v < m.positions.size(); ++v) {
    if (boundary.count(v)) continue;
    m.positions[v][0] += amount * std::sin(7.3 * v);
    m.positions[v][1] += amount * std::cos(11.1 * v);
  }
  return m;
}

TriangleMesh hemisphere() {
  return without(test::icosphere(4), [](const Vec3& c) { return c[2] < 0; });
}

TriangleMesh sphere_with_three_holes() {
  return without(test::icosphere(4), [](const Vec3& c) {
    return c[2] > 0.85 || c[0] > 0.85 || (c[1] < -0.8 && c[2] < 0);
  });
}

TriangleMesh relief() {
  return test::grid(
      40,
      [](int i, int j) {
        const double x = i / 40.0, y = j / 40.0;
        return Vec3(x, y, 0.08 * std::sin(6 * x) * std::cos(5 * y));
      },
      [](int i, int j) { return (i + j) % 2 == 0; });
}

struct Outcome {
  TriangleMesh out;
  GuaranteedReport report;
  MeshQuality in_q, out_q;
  SurfaceDistance distance;
  double seconds = 0;
};

Outcome remesh_open(const TriangleMesh& in, double L, const char* what) {
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  o.out = remesh_guaranteed(in, {.target_edge_length = L}, {}, &o.report);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  o.in_q = measure_quality(in);
  o.out_q = measure_quality(o.out);
  o.distance = surface_distance(o.out, in);
  std::printf(
      "  %s: %zu faces, loops %zu -> %zu, components %zu -> %zu, angles [%.3f°, %.3f°], "
      "Hausdorff %.3f%%, threshold %.3f, boundary max %.4f (h %.4f), %.2f s\n",
      what, o.out_q.faces, o.in_q.boundary_loops, o.out_q.boundary_loops, o.in_q.components,
      o.out_q.components, o.out_q.min_angle_deg, o.out_q.max_angle_deg,
      o.distance.hausdorff_percent_bbox, o.report.open.threshold,
      o.report.open.boundary_max_distance, o.report.grid.h, o.seconds);
  for (const auto& w : o.report.warnings) std::printf("    warning: %s\n", w.c_str());
  return o;
}

void expect_open_in_bound(const Outcome& o, double max_hausdorff_percent, const char* what) {
  const MeshQuality& q = o.out_q;
  ASSERT_GT(q.faces, 0u) << what;
  EXPECT_EQ(q.non_manifold_edges, 0u) << what;
  EXPECT_EQ(q.non_manifold_vertices, 0u) << what;
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u) << what;
  EXPECT_EQ(q.degenerate_faces, 0u) << what;
  EXPECT_EQ(q.triangles_outside_bound, 0u) << what << ": " << q;
  EXPECT_LE(q.max_angle_deg, 90 + kAngleToleranceDeg) << what;
  EXPECT_GE(q.min_angle_deg, 30 - kAngleToleranceDeg) << what;
  EXPECT_EQ(q.boundary_loops, o.in_q.boundary_loops) << what << ": holes must stay holes";
  EXPECT_EQ(q.components, o.in_q.components) << what;
  EXPECT_EQ(o.report.open.output_loops, q.boundary_loops) << what;
  EXPECT_LE(o.distance.hausdorff_percent_bbox, max_hausdorff_percent) << what;
  size_t off = 0;
  for (const Vec3& p : o.out.positions) off += round_to_float(p) != p;
  EXPECT_EQ(off, 0u) << what << ": positions that are not float32";
}

TEST(GuaranteedOpen, JumpCentreOfASheetIsZeroAndOfAClosedPartOneHalf) {
  double spread = 1;
  EXPECT_NEAR(winding_jump_centre(test::grid(8, 1.0), &spread), 0, 0.02);
  EXPECT_LT(spread, 0.05);
  EXPECT_NEAR(winding_jump_centre(test::icosphere(3), &spread), 0.5, 0.02);
  const double bowl = winding_jump_centre(hemisphere(), &spread);
  EXPECT_GT(bowl, 0.15);
  EXPECT_LT(bowl, 0.4);
}

TEST(GuaranteedOpen, AFlatSheetStaysOneSheetWithOneBoundaryLoop) {
  const TriangleMesh sheet = jittered(test::alternating_grid(20, 1.0), 0.015);
  ASSERT_FALSE(measure_quality(sheet).bound_met());
  const Outcome o = remesh_open(sheet, 0.05, "flat sheet");
  // 1.29 % before the jammed cones of any valence were collapsed, 0.92 % after.
  expect_open_in_bound(o, 1.1, "flat sheet");
  EXPECT_TRUE(o.report.open.open);
  // Its boundary lies on the square's: every output vertex within the
  // square, up to what the fit leaves (1e-4, 0.2% of an edge). Off the plane
  // by less than half a cell: next to the boundary the bound can hold a row
  // of vertices that far below it (the known gap to CGAL's 0% here).
  for (const Vec3& p : o.out.positions) {
    EXPECT_GE(p[0], -1e-4);
    EXPECT_LE(p[0], 1 + 1e-4);
    EXPECT_GE(p[1], -1e-4);
    EXPECT_LE(p[1], 1 + 1e-4);
    EXPECT_NEAR(p[2], 0, 0.5 * o.report.grid.h);
  }
}

TEST(GuaranteedOpen, AHemisphereStaysABowl) {
  const Outcome o = remesh_open(hemisphere(), 0.1, "hemisphere");
  // 1.34 % before the boundary grew towards the rim (extend_boundary), 1.04 % with it.
  expect_open_in_bound(o, 1.2, "hemisphere");
}

TEST(GuaranteedOpen, HolesInASphereStayHoles) {
  const Outcome o = remesh_open(sphere_with_three_holes(), 0.1, "sphere with 3 holes");
  EXPECT_EQ(o.in_q.boundary_loops, 3u);
  expect_open_in_bound(o, 3.0, "sphere with 3 holes");
}

TEST(GuaranteedOpen, AReliefStaysAHeightField) {
  const Outcome o = remesh_open(relief(), 0.035, "relief");
  // 1.62 % with the closest-point boundary fit alone, 0.96 % with the
  // corners, merges and growth of boundary_fit.h.
  expect_open_in_bound(o, 1.2, "relief");
}

// A sheet's corners are points of its boundary a viewer sees: each of the
// relief's four gets an output vertex near it (the closest-point fit alone
// cuts two of them off by more than half a cell), and the boundary stays in
// bound with them.
TEST(GuaranteedOpen, AReliefKeepsItsCorners) {
  const TriangleMesh in = relief();
  const Outcome o = remesh_open(in, 0.035, "relief");
  expect_open_in_bound(o, 2.0, "relief");
  EXPECT_EQ(o.report.open.boundary_corners, 4u);
  for (const Vec3& corner : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)}) {
    // The input vertex over the corner of the unit square (its height is the relief's).
    Vec3 c = in.positions[0];
    for (const Vec3& p : in.positions) {
      const auto flat = [&](const Vec3& q) { return Vec3(q[0], q[1], 0); };
      if ((flat(p) - corner).sqrnorm() < (flat(c) - corner).sqrnorm()) c = p;
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& p : o.out.positions) nearest = std::min(nearest, (p - c).norm());
    // 0.56 cells off at two corners without the corner targets; 0.27 at most with them.
    EXPECT_LT(nearest, 0.3 * o.report.grid.h) << "corner " << c;
  }
}

// Flat border rows are where the closest-point fit alone leaves a zigzag of
// ears on the border and notches over half a cell inside it; the notches
// close (extend_boundary), so the output's border follows the input's.
TEST(GuaranteedOpen, AFlatBorderedSheetKeepsItsBorder) {
  const TriangleMesh in =
      jittered(test::grid(
                   60,
                   [](int i, int j) {
                     const double x = i / 60.0 - 0.5, y = j / 60.0 - 0.5;
                     return Vec3(i / 60.0, j / 60.0, 0.15 * std::exp(-(x * x + y * y) / 0.02));
                   },
                   [](int i, int j) { return (i + j) % 2 == 0; }),
               0.005);
  const Outcome o = remesh_open(in, 0.0182, "bump");
  expect_open_in_bound(o, 2.0, "bump");
  const BoundaryCurves curves(in);
  const std::set<uint32_t> boundary = test::boundary_vertices(o.out);
  size_t inside = 0;
  for (uint32_t v : boundary)
    inside += curves.distance(o.out.positions[v]) > 0.25 * o.report.grid.h;
  printf("  bump: %zu of %zu boundary vertices over a quarter cell off the border\n", inside,
         boundary.size());
  // 23 of 243 (9.5 %) without the notches closed, 1 of 221 with them.
  EXPECT_LE(50 * inside, boundary.size());
}

TEST(GuaranteedOpen, TheOutputFacesTheInputsWay) {
  const TriangleMesh up = jittered(test::alternating_grid(10, 1.0), 0.03);
  TriangleMesh down = up;
  for (Triangle& t : down.triangles) std::swap(t[1], t[2]);
  for (const TriangleMesh& in : {up, down}) {
    const TriangleMesh out = remesh_guaranteed(in, {.target_edge_length = 0.1});
    ASSERT_FALSE(out.empty());
    const Triangle& ti = in.triangles[0];
    const Vec3 ni =
        (in.positions[ti[1]] - in.positions[ti[0]]) % (in.positions[ti[2]] - in.positions[ti[0]]);
    double agree = 0;
    for (const Triangle& t : out.triangles)
      agree += ((out.positions[t[1]] - out.positions[t[0]]) %
                (out.positions[t[2]] - out.positions[t[0]])) |
               ni;
    EXPECT_GT(agree, 0);
  }
}

// Planes, single triangles and low-poly parts already inside the bound are
// their own best remesh at their own size (the grid cannot even resolve a
// single triangle at a one-face target).
TEST(GuaranteedOpen, AnInputAlreadyInBoundIsReturnedAsIs) {
  const TriangleMesh triangle{{{0, 0, 0}, {1, 0, 0}, {0.5, 0.8, 0}}, {{0, 1, 2}}};
  const TriangleMesh plane = test::alternating_grid(6, 1.0);
  for (const TriangleMesh& in : {triangle, plane}) {
    GuaranteedReport r;
    const MeshQuality qi = measure_quality(in);
    const TriangleMesh out = remesh_guaranteed(
        in, {.target_edge_length = test::peer_length(qi), .target_faces = qi.faces}, {}, &r);
    EXPECT_EQ(out.triangles, in.triangles);
    EXPECT_EQ(out.positions.size(), in.positions.size());
    EXPECT_TRUE(measure_quality(out).bound_met());
    EXPECT_LT(surface_distance(out, in).hausdorff, 1e-6);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings[0].find("returned as is"), std::string::npos);
  }
}

}  // namespace
}  // namespace nonobtuse
