// Small parts built from their own faces (remesh/local/altitude_split.h): a face over θmax split
// at the foot of its largest corner's altitude, the foot pushed just off the edge so that its
// two angles are inside the bound as stored; and the local method keeping such a part where it
// leaves less than the part remeshed (issue 15: slivers a repair cut off the dirty beetle).
#include "remesh/local/altitude_split.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "io/obj_format.h"
#include "pipeline/remesh_job.h"
#include "quality/mesh_quality.h"
#include "remesh/local_remeshing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
// The working θmax of the default bound: 90° - the 0.01° margin.
constexpr double kMaxDeg = 89.99;

double angle_deg(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 a = q - p, b = r - p;
  return std::atan2((a % b).norm(), a | b) * kDeg;
}

std::array<double, 3> corners(const TriangleMesh& m, const Triangle& t) {
  const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
  return {angle_deg(a, b, c), angle_deg(b, c, a), angle_deg(c, a, b)};
}

double largest_deg(const TriangleMesh& m) {
  double worst = 0;
  for (const Triangle& t : m.triangles) {
    const std::array<double, 3> x = corners(m, t);
    worst = std::max({worst, x[0], x[1], x[2]});
  }
  return worst;
}

// Faces with a corner below `min_deg` that the input does not force: a corner is forced where
// its vertex is on the boundary and all its faces' corners there add up to less than min_deg.
// Returns {faces below min_deg, of which not forced}.
std::array<size_t, 2> below_and_unmet(const TriangleMesh& m, double min_deg = 30) {
  const std::set<uint32_t> boundary = test::boundary_vertices(m);
  std::map<uint32_t, double> total;
  for (const Triangle& t : m.triangles) {
    const std::array<double, 3> x = corners(m, t);
    for (int i = 0; i < 3; ++i) total[t[i]] += x[i];
  }
  std::array<size_t, 2> n = {0, 0};
  for (const Triangle& t : m.triangles) {
    const std::array<double, 3> x = corners(m, t);
    bool below = false, unmet = false;
    for (int i = 0; i < 3; ++i) {
      if (x[i] >= min_deg) continue;
      below = true;
      unmet = unmet || !boundary.count(t[i]) || total[t[i]] >= min_deg;
    }
    n[0] += below;
    n[1] += unmet;
  }
  return n;
}

// A sliver of 300 x 2.5 (x 1e-3) with corners 1.68°, 0.65° and 177.67°, like the single
// triangles repairing the dirty beetle cut off at its non-manifold edges.
TriangleMesh sliver(const Vec3& at) {
  const double length = 0.3, alpha = 1.68 / kDeg, beta = 0.65 / kDeg;
  const double h = length / (1 / std::tan(alpha) + 1 / std::tan(beta));
  return {{at, at + Vec3(length, 0, 0), at + Vec3(h / std::tan(alpha), h, 0)}, {{0, 1, 2}}};
}

TEST(LocalAltitudeSplit, AnObtuseFaceBecomesTwoAcuteOnesOnTheInput) {
  const TriangleMesh in = sliver(Vec3(0, 0, 0));
  ASSERT_GT(largest_deg(in), 177);
  local::AltitudeSplitReport r;
  const TriangleMesh out = local::altitude_split(in, kMaxDeg, PositionStorage::float32(), 8, &r);
  EXPECT_EQ(r.splits, 1u);
  EXPECT_EQ(r.unsplittable, 0u);
  ASSERT_EQ(out.triangles.size(), 2u);
  EXPECT_LE(largest_deg(out), kMaxDeg);
  // The two corners below θmin are the input's own boundary corners, sharper than θmin.
  EXPECT_EQ(below_and_unmet(out), (std::array<size_t, 2>{2, 0}));
  // The input's vertices stay; the foot is off the long edge by less than 2e-4 of it.
  EXPECT_TRUE(std::equal(in.positions.begin(), in.positions.end(), out.positions.begin()));
  EXPECT_LT(test::farthest_vertex(out, in), 2e-4 * 0.3);
  EXPECT_GT(test::farthest_vertex(out, in), 0.0);  // 90° itself is over the working bound
}

// An obtuse triangle, small and away from the origin (float32 turns its angles by hundredths of
// a degree there), becomes two faces inside θmax as stored, below θmin only at its own corners
// unless one of those is over 90° - θmin; but where one corner is near 90° and the other tiny
// (75° and 0.05°: a short side of 1e-5 at coordinates of 3, whose angles float32 turns by a
// degree), it is left as it is.
TEST(LocalAltitudeSplit, EveryObtuseTriangleBecomesTwoInsideTheBoundAsStored) {
  const PositionStorage storage = PositionStorage::float32();
  size_t cases = 0, left = 0;
  for (double alpha : {0.05, 0.5, 1.0, 5.0, 15.0, 29.0, 35.0, 44.0, 61.0, 75.0}) {
    for (double beta : {0.05, 0.3, 2.0, 10.0, 25.0, 40.0}) {
      if (alpha + beta >= 89.9) continue;
      SCOPED_TRACE(std::to_string(alpha) + "°, " + std::to_string(beta) + "°");
      const double length = 0.05, ta = std::tan(alpha / kDeg), tb = std::tan(beta / kDeg);
      const double h = length / (1 / ta + 1 / tb);
      const Vec3 at(1, 2, 3), u = Vec3(1, 0.3, -0.2).normalized(), v = Vec3(0, 0.2, 0.3);
      const Vec3 w = (v - (v | u) * u).normalized();
      const TriangleMesh in{{at, at + length * u, at + (h / ta) * u + h * w}, {{0, 1, 2}}};
      local::AltitudeSplitReport r;
      const TriangleMesh out = local::altitude_split(in, kMaxDeg, storage, 8, &r);
      // Where one corner is near 90° and the other tiny, the push the unslid foot needs (~2e-4
      // of the long side) turns the short side's corner over 90° (by atan(push / short side));
      // slid, the push is ~4e-4 of the short side, which float32 turns by more: left.
      const double push = std::tan(0.012 / kDeg) * h / std::min(ta, tb);
      if (std::atan(push * std::max(ta, tb) / h) * kDeg > 89.99 - std::max(alpha, beta)) {
        EXPECT_EQ(r.unsplittable, 1u);
        EXPECT_EQ(out.triangles, in.triangles);
        ++left;
        continue;
      }
      ASSERT_EQ(out.triangles.size(), 2u);
      TriangleMesh stored = out;
      for (Vec3& p : stored.positions) p = storage.round(p);
      EXPECT_LE(largest_deg(out), kMaxDeg);
      EXPECT_LE(largest_deg(stored), kMaxDeg);
      const size_t unmet = alpha > 60 || beta > 60 ? 1 : 0;
      EXPECT_EQ(below_and_unmet(stored)[1], unmet);
      // Further than the 2e-4 of the edge the margin needs where storing turns the angles at
      // the foot (up to 6e-4 here, for corners of 0.05°).
      EXPECT_LT(test::farthest_vertex(out, in), 1e-3 * length);
      ++cases;
    }
  }
  EXPECT_GT(cases, 40u);
  EXPECT_GT(left, 0u);
}

// Two obtuse faces across one edge whose altitudes meet it at the same point, folded 90°: the
// foot, pushed off both planes, is inside the bound in all four faces.
TEST(LocalAltitudeSplit, TwoObtuseFacesFoldedAcrossTheirLongEdgeAreSplitAtOnePoint) {
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {0.4, 0.15, 0}, {0.4, 0, -0.12}},
                        {{0, 1, 2}, {1, 0, 3}}};
  local::AltitudeSplitReport r;
  const TriangleMesh out = local::altitude_split(in, kMaxDeg, PositionStorage::float32(), 16, &r);
  EXPECT_EQ(r.splits, 1u);
  EXPECT_EQ(out.triangles.size(), 4u);
  EXPECT_LE(largest_deg(out), kMaxDeg);
  EXPECT_LT(test::farthest_vertex(out, in), 1e-3);
}

// Flat, the same two faces cannot be helped by a split on their shared edge (a vertex inside
// a flat sheet has 360° for its four faces): left as they are, and said.
TEST(LocalAltitudeSplit, TwoObtuseFacesOnFlatGroundAreLeftAsTheyAre) {
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {0.4, 0.15, 0}, {0.4, -0.12, 0}},
                        {{0, 1, 2}, {1, 0, 3}}};
  local::AltitudeSplitReport r;
  const TriangleMesh out = local::altitude_split(in, kMaxDeg, PositionStorage::float32(), 16, &r);
  EXPECT_EQ(r.splits, 0u);
  EXPECT_EQ(r.unsplittable, 2u);
  EXPECT_EQ(out.triangles, in.triangles);
  EXPECT_EQ(out.positions, in.positions);
}

// An obtuse face whose long edge is shared with an acute face folded 90° off it: the neighbour,
// split from the foot, has an obtuse corner there, which is split in turn on its boundary edge.
TEST(LocalAltitudeSplit, AFoldedNeighbourIsSplitInTurnUpToTheBoundary) {
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {0.4, 0.15, 0}, {0.7, 0, -0.5}},
                        {{0, 1, 2}, {1, 0, 3}}};
  ASSERT_LE(std::max({corners(in, in.triangles[1])[0], corners(in, in.triangles[1])[1],
                      corners(in, in.triangles[1])[2]}),
            kMaxDeg);
  local::AltitudeSplitReport r;
  const TriangleMesh out = local::altitude_split(in, kMaxDeg, PositionStorage::float32(), 16, &r);
  EXPECT_EQ(r.splits, 2u);
  EXPECT_EQ(out.triangles.size(), 5u);
  EXPECT_LE(largest_deg(out), kMaxDeg);
  EXPECT_LT(test::farthest_vertex(out, in), 1e-3);
  const MeshQuality q = measure_quality(out);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(q.boundary_loops, 1u);
}

// A closed body and, apart, a sliver (as a repair leaves one cut off at a non-manifold edge).
// Remeshed at its own length the sliver came back as ~200 faces, half of them below θmin where
// nothing forced it; built from its own face it is two, below θmin only at its own sharp corners.
// Checked on the file as written and read back.
TEST(LocalRemeshing, ASliverCutOffIsSplitAtItsAltitudeInTheFile) {
  TriangleMesh in = test::icosphere(2);
  const TriangleMesh cut = sliver(Vec3(3, 0, 0));
  append(in, cut);
  JobOptions options;  // local, [30°, 90°]
  options.write = test::write_options(MeshFormat::kGlb);
  options.measure_distance = false;
  const JobResult job =
      run_remesh_job([&] { return read_mesh_bytes(write_obj(in), "sheet.obj"); }, options);
  EXPECT_EQ(job.report.output.obtuse_triangles, 0u);
  const TriangleMesh back = read_mesh_bytes(job.bytes, "out.glb", MeshFormat::kGlb).combined();
  const MeshQuality q = measure_quality(back);
  EXPECT_EQ(q.obtuse_triangles, 0u);
  EXPECT_EQ(q.degenerate_faces, 0u);
  EXPECT_LE(q.max_angle_deg, 90.0 + 1e-6);
  const std::array<size_t, 2> left = below_and_unmet(back);
  EXPECT_EQ(left[1], 0u) << left[0] << " faces below 30°";
  EXPECT_GE(left[0], 2u);  // the sliver's two sharp corners stay (forced)
  // The sliver's part is on the input (up to the push of its foot and float32).
  TriangleMesh part;
  for (const Triangle& t : back.triangles) {
    if (back.positions[t[0]][0] > 2) part.triangles.push_back(t);
  }
  part.positions = back.positions;
  EXPECT_EQ(part.triangles.size(), 2u);
  double worst = 0;
  const AabbTree tree(cut);
  for (const Triangle& t : part.triangles) {
    for (uint32_t v : t)
      worst = std::max(worst, tree.closest_point(back.positions[v]).sqr_distance);
  }
  EXPECT_LT(std::sqrt(worst), 2e-4 * 0.3);
  EXPECT_TRUE(
      std::any_of(job.report.warnings.begin(), job.report.warnings.end(), [](const std::string& w) {
        return w.find("built instead from their own faces") != std::string::npos;
      }));
}

// A small part the splits cannot help (a flat square of two right triangles: 90° is over the
// working bound, and a vertex on its flat diagonal has 360° for four faces) is remeshed as
// before, and the remesh, which leaves less, is what is kept.
TEST(LocalRemeshing, ASmallPartTheSplitsCannotHelpIsStillRemeshed) {
  TriangleMesh in = test::icosphere(2);
  const double s = 0.05;
  append(in, TriangleMesh{{{3, 0, 0}, {3 + s, 0, 0}, {3 + s, s, 0}, {3, s, 0}},
                          {{0, 1, 2}, {0, 2, 3}}});
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.3}, {}, &r);
  size_t square_faces = 0;
  for (const Triangle& t : out.triangles) square_faces += out.positions[t[0]][0] > 2;
  EXPECT_GT(square_faces, 2u);
  std::printf("square: %zu faces; %s\n", square_faces, r.warnings.back().c_str());
  EXPECT_EQ(r.obtuse_left, 0u) << r;
  EXPECT_LE(largest_deg(out), kMaxDeg);
  EXPECT_FALSE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("built instead") != std::string::npos;
  })) << r;
}

}  // namespace
}  // namespace nonobtuse
