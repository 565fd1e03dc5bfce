// The repair stage (core/mesh/repair.h) on small constructed meshes with one defect each, and on
// the shared dirty meshes: whatever it is given, the result is an oriented 2-manifold that
// to_openmesh accepts, with the defects counted and the rest of the surface unchanged.
#include "fixtures.h"
#include "io/mesh_document.h"
#include "mesh/openmesh_convert.h"
#include "mesh/repair.h"
#include "mesh/weld.h"
#include "quality/mesh_quality.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

// The properties every repaired mesh has.
void expect_manifold(const TriangleMesh& m, const std::string& what) {
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.non_manifold_edges, 0u) << what;
  EXPECT_EQ(q.non_manifold_vertices, 0u) << what;
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u) << what;
  EXPECT_EQ(q.unreferenced_vertices, 0u) << what;
  EXPECT_NO_THROW((void)to_openmesh(m)) << what;
  // As a reader that welds by position sees it, in float32 as glTF stores it.
  TriangleMesh stored = m;
  for (Vec3& p : stored.positions) p = Vec3(float(p[0]), float(p[1]), float(p[2]));
  const MeshQuality w = measure_quality(weld_by_position(stored));
  EXPECT_EQ(w.non_manifold_edges, 0u) << what << " (welded)";
  EXPECT_EQ(w.non_manifold_vertices, 0u) << what << " (welded)";
  EXPECT_EQ(weld_by_position(stored).positions.size(), m.positions.size()) << what;
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles)
    v += (m.positions[t[0]] | (m.positions[t[1]] % m.positions[t[2]])) / 6;
  return v;
}

double total_area(const TriangleMesh& m) {
  return measure_quality(m).area;
}

TEST(Repair, ACleanMeshComesBackAsItIs) {
  const TriangleMesh in = test::icosphere(2);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_FALSE(r.changed()) << r;
  EXPECT_EQ(out.triangles, in.triangles);
  EXPECT_EQ(out.positions, in.positions);
  std::vector<std::string> warnings;
  append_warnings(r, warnings);
  EXPECT_TRUE(warnings.empty());
}

TEST(Repair, ABowTieVertexBecomesOneVertexPerFan) {
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}},
                        {{0, 1, 2}, {0, 3, 4}}};
  ASSERT_EQ(measure_quality(in).non_manifold_vertices, 1u);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.non_manifold_vertices, 1u) << r;
  EXPECT_EQ(r.vertices_added, 1u) << r;
  EXPECT_EQ(out.positions.size(), 6u);
  EXPECT_EQ(out.triangles.size(), 2u);
  EXPECT_EQ(measure_quality(out).components, 2u);
  expect_manifold(out, "bow-tie");
  std::vector<std::string> warnings;
  append_warnings(r, warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("1 non-manifold vertices split"), std::string::npos) << warnings[0];
}

TEST(Repair, AFinOnAnEdgeIsCutOffIntoItsOwnSheet) {
  // A flat pair across edge (0, 1) and a fin standing up from the same edge.
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                        {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
  ASSERT_EQ(measure_quality(in).non_manifold_edges, 1u);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.non_manifold_edges, 1u) << r;
  EXPECT_EQ(r.vertices_added, 2u) << r;  // the fin's own copies of the edge's ends
  expect_manifold(out, "fin");
  const MeshQuality q = measure_quality(out);
  EXPECT_EQ(q.components, 2u);
  // The flat pair stayed joined: its edge (0, 1) is interior, the fin's is a boundary.
  EXPECT_EQ(q.boundary_edges, 4u + 3u);
  // The fin's own ends moved 1e-4 of the way into the fin (so that welding
  // by position does not join them again).
  EXPECT_NEAR(total_area(out), total_area(in), 1e-3 * total_area(in));
}

TEST(Repair, AFlippedFaceTurnsToAgreeWithItsComponent) {
  TriangleMesh in = test::icosphere(1);
  std::swap(in.triangles[7][1], in.triangles[7][2]);
  ASSERT_GT(measure_quality(in).inconsistently_oriented_edges, 0u);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.flipped_faces, 1u) << r;
  expect_manifold(out, "flipped face");
  EXPECT_EQ(out.triangles.size(), in.triangles.size());
  // Outward, as the other faces are: the signed volume is that of the sphere.
  EXPECT_NEAR(signed_volume(out), signed_volume(test::icosphere(1)), 1e-12);
  EXPECT_GT(signed_volume(out), 0);
  const TriangleMesh again = repair_mesh(out);
  EXPECT_EQ(again.triangles, out.triangles);  // repairing a repaired mesh changes nothing
}

TEST(Repair, AComponentTakesTheOrientationOfMostOfItsArea) {
  // One large face one way, two small faces the other, joined along edges.
  const TriangleMesh in{{{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {1, -1, 0}, {-1, 1, 0}},
                        {{0, 1, 2}, {0, 1, 3}, {2, 0, 4}}};
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.flipped_faces, 2u) << r;
  expect_manifold(out, "majority");
  // The large face is as it was.
  bool found = false;
  for (const Triangle& t : out.triangles) {
    const Vec3 n =
        (out.positions[t[1]] - out.positions[t[0]]) % (out.positions[t[2]] - out.positions[t[0]]);
    if (n.norm() > 50) found = n[2] > 0;
  }
  EXPECT_TRUE(found);
}

TEST(Repair, VerticesAtOnePositionAreWelded) {
  // Two triangles of a square, each with its own copy of the diagonal (an
  // unwelded seam, as OBJ and STL files often have).
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, -0.0}, {1, 1, 0}, {0, 1, 0}},
                        {{0, 1, 2}, {3, 4, 5}}};
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.welded_vertices, 2u) << r;
  EXPECT_EQ(out.positions.size(), 4u);
  EXPECT_EQ(measure_quality(out).boundary_edges, 4u);  // the diagonal is interior now
  expect_manifold(out, "seam");
}

TEST(Repair, DuplicatesAndRepeatedIndicesAreDropped) {
  const TriangleMesh sphere = test::icosphere(2);
  TriangleMesh in = sphere;
  in.triangles.push_back(sphere.triangles[0]);
  const Triangle& t1 = sphere.triangles[1];
  in.triangles.push_back({t1[0], t1[2], t1[1]});  // the same face, the other way round
  in.triangles.push_back({t1[0], t1[0], t1[1]});
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.duplicate_faces, 2u) << r;
  EXPECT_EQ(r.degenerate_faces, 1u) << r;
  EXPECT_EQ(out.triangles, sphere.triangles);
  EXPECT_EQ(out.positions, sphere.positions);
  expect_manifold(out, "duplicates");
}

TEST(Repair, AZeroAreaFaceAtATJunctionIsSplicedShut) {
  // Face 0 runs along the whole edge (0, 1); faces 2 and 3 end at its
  // midpoint 4, and face 1 is the zero-area sliver (1, 0, 4) between them.
  const TriangleMesh in{{{0, 0, 0}, {2, 0, 0}, {1, 2, 0}, {1, -1, 0}, {1, 0, 0}},
                        {{0, 1, 2}, {1, 0, 4}, {4, 0, 3}, {1, 4, 3}}};
  ASSERT_EQ(measure_quality(in).degenerate_faces, 1u);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.zero_area_faces, 1u) << r;
  EXPECT_EQ(out.triangles.size(), 4u);  // the sliver gone, face 0 split at 4
  const MeshQuality q = measure_quality(out);
  EXPECT_EQ(q.degenerate_faces, 0u);
  EXPECT_EQ(q.boundary_loops, 1u);  // one disc: no slit left where the sliver was
  EXPECT_EQ(q.boundary_edges, 4u);
  EXPECT_NEAR(q.area, total_area(in), 1e-12);
  expect_manifold(out, "T-junction");
}

TEST(Repair, AZeroAreaFaceOnTheBoundaryIsDropped) {
  // A sliver on the x axis beyond vertex 1: no face across its longest edge.
  const TriangleMesh in{{{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {3, 0, 0}, {4, 0, 0}},
                        {{0, 1, 2}, {1, 3, 4}}};
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.zero_area_faces, 1u) << r;
  EXPECT_EQ(out.triangles.size(), 1u);
  EXPECT_EQ(r.unreferenced_vertices, 2u) << r;  // its own vertices had no other face
  expect_manifold(out, "boundary sliver");
}

TEST(Repair, AMoebiusBandIsCutWhereNoOrientationAgrees) {
  constexpr int n = 12;
  TriangleMesh in;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    for (double v : {-0.3, 0.3}) {
      in.positions.push_back({(1 + v * std::cos(u / 2)) * std::cos(u),
                              (1 + v * std::cos(u / 2)) * std::sin(u), v * std::sin(u / 2)});
    }
  }
  auto top = [](int i) { return uint32_t(2 * (i % n)); };
  auto bottom = [](int i) { return uint32_t(2 * (i % n) + 1); };
  for (int i = 0; i + 1 < n; ++i) {
    in.triangles.push_back({top(i), bottom(i), bottom(i + 1)});
    in.triangles.push_back({top(i), bottom(i + 1), top(i + 1)});
  }
  // The twist: the last segment joins top to bottom.
  in.triangles.push_back({top(n - 1), bottom(n - 1), top(0)});
  in.triangles.push_back({top(n - 1), top(0), bottom(0)});
  EXPECT_THROW((void)to_openmesh(in), std::exception);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_GE(r.cut_edges, 1u) << r;
  EXPECT_EQ(out.triangles.size(), in.triangles.size());
  expect_manifold(out, "Moebius band");
}

TEST(Repair, TwoClosedPartsSharingAnEdgeComeApartManifold) {
  // Two tetrahedra on one edge: four faces on it.
  const TriangleMesh in{
      {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0.3}, {0.5, 0.3, 1}, {0.5, -1, 0.3}, {0.5, -0.3, -1}},
      {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}, {0, 4, 1}, {0, 1, 5}, {0, 5, 4}, {1, 4, 5}}};
  ASSERT_EQ(measure_quality(in).non_manifold_edges, 1u);
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_EQ(r.non_manifold_edges, 1u) << r;
  EXPECT_EQ(out.triangles.size(), 8u);
  expect_manifold(out, "two tetrahedra");
}

TEST(Repair, NothingLeftWhenEveryFaceIsDegenerate) {
  const TriangleMesh in{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}, {0, 0, 1}}};
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_TRUE(out.triangles.empty());
  EXPECT_TRUE(out.positions.empty());
  EXPECT_EQ(r.degenerate_faces + r.zero_area_faces, 2u) << r;
}

class DirtyMesh : public testing::TestWithParam<const char*> {};

TEST_P(DirtyMesh, ComesOutManifoldWithItsAreaKept) {
  const std::string path = test::shared_mesh(std::string("dirty/") + GetParam());
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  const TriangleMesh in = read_mesh_file(path).combined();
  RepairReport r;
  const TriangleMesh out = repair_mesh(in, &r);
  EXPECT_TRUE(r.changed());
  std::printf("  %s: %s\n", GetParam(), testing::PrintToString(r).c_str());
  expect_manifold(out, GetParam());
  // Only duplicates and slivers go: the visible surface keeps its area.
  const double dropped_share = 1 - total_area(out) / total_area(in);
  EXPECT_GE(dropped_share, -1e-9);
  EXPECT_LE(dropped_share, 0.01) << r;
}

INSTANTIATE_TEST_SUITE_P(Shared, DirtyMesh,
                         testing::Values("teapot.obj", "suzanne.obj", "beetle.obj"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace nonobtuse
