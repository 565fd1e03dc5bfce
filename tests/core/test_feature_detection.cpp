// Feature detection (feature_detection.h) on hand-built surfaces with known
// answers: a cube's creases and corners, a square's boundary bending at its
// corners, a crease that fades out inside a sheet, pruned when short, and an
// attribute seam across a flat sheet, kept whatever its angle or length.
#include "remesh/feature_detection.h"

#include "fixtures.h"
#include "mesh/openmesh_convert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <utility>

namespace nonobtuse {
namespace {

using namespace test;

TEST(FeatureDetection, CubeHasTwelveCreasesAndEightCorners) {
  const TriMesh om = to_openmesh(cube(4));
  const FeatureSet f = detect_features(om, {.feature_angle_deg = 60});
  EXPECT_EQ(f.feature_edges, 12u * 4u);
  EXPECT_EQ(f.boundary_edges, 0u);
  EXPECT_EQ(f.corners, 8u);
  EXPECT_EQ(f.curves, 12u);
  const FeatureSet none = detect_features(om, {.feature_angle_deg = 180});
  EXPECT_EQ(none.feature_edges, 0u);
  EXPECT_EQ(none.curves, 0u);
  EXPECT_THROW(detect_features(om, {.feature_angle_deg = 200}), std::invalid_argument);
}

TEST(FeatureDetection, BoundaryOfASquareBendsAtItsFourCorners) {
  const TriMesh om = to_openmesh(alternating_grid(4, 1.0));
  const FeatureSet f = detect_features(om);
  EXPECT_EQ(f.boundary_edges, 16u);
  EXPECT_EQ(f.feature_edges, 0u);
  EXPECT_EQ(f.corners, 4u);  // the 90° turns of the boundary
  EXPECT_EQ(f.curves, 4u);
  const CurveProjector curves(om, f);
  ASSERT_EQ(curves.curves(), 4u);
  // Every curve is one side of the square: the closest point of the centre
  // on each lies at the middle of a side.
  std::set<std::pair<double, double>> feet;
  for (int32_t c = 0; c < 4; ++c) {
    const Vec3 p = curves.closest_point(c, {0.5, 0.5, 0.3});
    feet.insert({p[0], p[1]});
  }
  EXPECT_EQ(feet, (std::set<std::pair<double, double>>{{0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}}));
}

TEST(FeatureDetection, ShortCurvesWithAFreeEndArePruned) {
  // z = 3 |y| x^2 over [0, 1] x [-0.5, 0.5]: a crease along y = 0 that fades
  // out towards x = 0, so the feature curve ends freely inside the sheet.
  TriangleMesh m = alternating_grid(6, 1.0);
  for (Vec3& p : m.positions) {
    p[1] -= 0.5;
    p[2] = 3 * std::abs(p[1]) * p[0] * p[0];
  }
  const TriMesh om = to_openmesh(m);
  const FeatureSet all = detect_features(om, {.feature_angle_deg = 30});
  ASSERT_EQ(all.feature_edges, 5u);  // (1/6, 0) to (1, 0)
  ASSERT_EQ(all.pruned_edges, 0u);
  EXPECT_EQ(all.corners, 6u);  // the square's four, the crease's free end and its boundary end
  const FeatureSet kept = detect_features(om, {.feature_angle_deg = 30, .min_curve_length = 0.1});
  EXPECT_EQ(kept.feature_edges, all.feature_edges);
  const FeatureSet pruned =
      detect_features(om, {.feature_angle_deg = 30, .min_curve_length = 10.0});
  EXPECT_EQ(pruned.feature_edges, 0u);
  EXPECT_EQ(pruned.pruned_edges, all.feature_edges);
  EXPECT_EQ(pruned.boundary_edges, all.boundary_edges);  // boundaries are never pruned
  EXPECT_EQ(pruned.corners, 5u);  // the free end is gone; the boundary still bends at (1, 0)
}

TEST(FeatureDetection, SeamsAreKeptAsCurvesOnAFlatSheet) {
  const TriangleMesh m = alternating_grid(6, 1.0);
  // The grid's column x = 0.5, bottom to top, as a UV seam would name it.
  std::vector<Vec3> column;
  for (const Vec3& p : m.positions)
    if (p[0] == m.positions[3][0]) column.push_back(p);
  ASSERT_EQ(m.positions[3][0], 0.5);
  std::sort(column.begin(), column.end(), [](const Vec3& a, const Vec3& b) { return a[1] < b[1]; });
  ASSERT_EQ(column.size(), 7u);
  std::vector<Segment> seams;
  for (size_t i = 0; i + 1 < column.size(); ++i) seams.push_back({column[i], column[i + 1]});
  // Two segments that are no edge of the mesh: ignored.
  seams.push_back({column[0], column[2]});
  seams.push_back({Vec3(0.25, 0.25, 0), Vec3(0.3, 0.3, 0)});

  const TriMesh om = to_openmesh(m);
  const FeatureSet none = detect_features(om, {.feature_angle_deg = 30});
  ASSERT_EQ(none.feature_edges, 0u);
  const FeatureSet f =
      detect_features(om, {.feature_angle_deg = 30, .min_curve_length = 10.0, .seams = seams});
  EXPECT_EQ(f.seam_edges, 6u);
  EXPECT_EQ(f.feature_edges, 0u);
  EXPECT_EQ(f.pruned_edges, 0u);  // far shorter than min_curve_length, and still kept
  EXPECT_EQ(f.boundary_edges, none.boundary_edges);
  EXPECT_EQ(f.corners, 6u);  // the square's four and the seam's two ends on the boundary
  EXPECT_EQ(f.curves,
            4u + 2u + 1u);  // each side of the square is cut in two where the seam meets it
  size_t on_seam = 0;
  for (auto e : om.edges()) {
    const Vec3 a = om.point(e.v0()), b = om.point(e.v1());
    const bool seam_edge = a[0] == 0.5 && b[0] == 0.5;
    EXPECT_EQ(seam_edge, f.edge_curve[e.idx()] != kNoCurve && !om.is_boundary(e)) << a << " " << b;
    on_seam += seam_edge;
  }
  EXPECT_EQ(on_seam, 6u);
}

}  // namespace
}  // namespace nonobtuse
