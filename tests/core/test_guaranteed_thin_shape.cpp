// The guaranteed method when the target's cell is coarser than parts of the
// input (issue 17, item 2): it spends up to 2x the target's faces to keep
// every part, says so, and when even that is not enough it warns with the
// face count the shape needs; the bound holds either way.
#include "remesh/guaranteed/guaranteed_remeshing.h"

#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace nonobtuse {
namespace {

// The closed box [lo, hi] as 12 outward triangles, appended to `m`.
void add_box(TriangleMesh& m, const Vec3& lo, const Vec3& hi) {
  const uint32_t o = uint32_t(m.positions.size());
  for (int c = 0; c < 8; ++c)
    m.positions.push_back(
        Vec3(c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]));
  const Triangle faces[12] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                              {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const Triangle& t : faces) m.triangles.push_back({t[0] + o, t[1] + o, t[2] + o});
}

// Three parts a cell apart at coarse targets: a unit cube, a small cube and
// a pole 0.06 thick.
TriangleMesh lantern() {
  TriangleMesh m;
  add_box(m, {0, 0, 0}, {1, 1, 1});
  add_box(m, {1.3, 0.4, 0.4}, {1.45, 0.55, 0.55});
  add_box(m, {-0.36, 0.47, -0.1}, {-0.3, 0.53, 1.1});
  return m;
}

bool warned(const GuaranteedReport& r, const std::string& what) {
  for (const auto& w : r.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

TEST(GuaranteedThinShape, UsesUpToTwiceTheFacesToKeepEveryPart) {
  const TriangleMesh in = lantern();
  GuaranteedReport r;
  // The CLI's length for 2000 faces.
  const double L = std::sqrt(4 * measure_quality(in).area / (std::sqrt(3.0) * 2000));
  const TriangleMesh out =
      remesh_guaranteed(in, {.target_edge_length = L, .target_faces = 2000}, {}, &r);
  const MeshQuality q = measure_quality(out);
  const SurfaceDistance d = surface_distance(out, in);
  std::printf("  lantern at 2000 faces: %zu faces, %zu components, Hausdorff %.3f%%\n", q.faces,
              q.components, d.hausdorff_percent_bbox);
  for (const auto& w : r.warnings) std::printf("    warning: %s\n", w.c_str());
  EXPECT_EQ(q.triangles_outside_bound, 0u) << q;
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.components, 3u);
  EXPECT_LE(q.faces, 4000u);
  EXPECT_GT(q.faces, 2200u) << "the pole needs more than the target";
  EXPECT_LT(d.hausdorff_percent_bbox, 3.0);
  EXPECT_TRUE(warned(r, "cannot hold parts thinner than its cell"));
  EXPECT_FALSE(warned(r, "topology changed"));
}

TEST(GuaranteedThinShape, SaysHowManyFacesTheShapeNeedsWhenTwiceIsNotEnough) {
  const TriangleMesh in = lantern();
  GuaranteedReport r;
  const TriangleMesh out =
      remesh_guaranteed(in, {.target_edge_length = 0.2, .target_faces = 500}, {}, &r);
  const MeshQuality q = measure_quality(out);
  for (const auto& w : r.warnings) std::printf("    warning: %s\n", w.c_str());
  EXPECT_EQ(q.triangles_outside_bound, 0u) << q;
  EXPECT_LE(q.faces, 1000u);
  if (q.components != 3) {
    EXPECT_TRUE(warned(r, "the shape needs about")) << "the count it needed";
    EXPECT_TRUE(warned(r, "topology changed")) << "the change and its cause";
  }
}

}  // namespace
}  // namespace nonobtuse
