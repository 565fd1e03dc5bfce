// The constrained-edge kernel shared by the isotropic and local methods
// (constrained_mesh.h) on hand-built meshes with known answers: the link
// condition on one-ring fans (and OpenMesh's own is_collapse_ok on every
// halfedge of several closed and open meshes), two curves merging around a
// sliver cap and nowhere else, and the classification of a cube's vertices
// with its 12 feature edges as curves.
#include "remesh/constrained_mesh.h"

#include "fixtures.h"
#include "mesh/openmesh_convert.h"
#include "remesh/feature_detection.h"
#include "remesh/isotropic_remeshing.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

using namespace test;
using OpenMesh::EdgeHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// `m` as a halfedge mesh (same vertex indices) with an e:curve property,
// every edge free, and the status flags collapse needs.
struct CurvedMesh {
  TriMesh mesh;
  OpenMesh::EPropHandleT<int32_t> curve;

  explicit CurvedMesh(const TriangleMesh& m) : mesh(to_openmesh(m)) {
    if (mesh.n_vertices() != m.positions.size()) throw std::runtime_error("vertices renumbered");
    mesh.add_property(curve, "e:curve");
    for (auto e : mesh.edges()) mesh.property(curve, e) = kNoCurve;
    mesh.request_vertex_status();
    mesh.request_edge_status();
    mesh.request_halfedge_status();
    mesh.request_face_status();
  }
  HalfedgeHandle h(int from, int to) const {
    return mesh.find_halfedge(VertexHandle(from), VertexHandle(to));
  }
  EdgeHandle e(int a, int b) const { return mesh.edge_handle(h(a, b)); }
};

// --- the link condition ------------------------------------------------------

TEST(ConstrainedMeshLinkCondition, EverySpokeAndRimEdgeOfAHexagonFanMayCollapse) {
  CurvedMesh m(fan(6));
  ConstrainedMesh cm(m.mesh, m.curve);
  for (int i = 1; i <= 6; ++i) {
    EXPECT_TRUE(cm.link_condition_ok(m.h(0, i))) << "spoke " << i;
    EXPECT_TRUE(cm.link_condition_ok(m.h(i, 0))) << "spoke " << i;
    const int j = i % 6 + 1;
    ASSERT_TRUE(m.mesh.is_boundary(m.e(i, j)));
    EXPECT_TRUE(cm.link_condition_ok(m.h(i, j))) << "rim " << i;
    EXPECT_TRUE(cm.link_condition_ok(m.h(j, i))) << "rim " << i;
  }
}

TEST(ConstrainedMeshLinkCondition, RimOfATriangleFanMayNotCollapse) {
  // Vertices 1 and 2 share vertex 3 besides the centre: collapsing the rim
  // edge (1, 2) would leave faces (0, 2, 3) and (0, 3, 2) on one edge.
  CurvedMesh m(fan(3));
  ConstrainedMesh cm(m.mesh, m.curve);
  for (int i = 1; i <= 3; ++i) {
    const int j = i % 3 + 1;
    EXPECT_FALSE(cm.link_condition_ok(m.h(i, j))) << "rim " << i;
    EXPECT_FALSE(cm.link_condition_ok(m.h(j, i))) << "rim " << i;
    EXPECT_TRUE(cm.link_condition_ok(m.h(0, i))) << "spoke " << i;  // leaves one triangle
  }
}

TEST(ConstrainedMeshLinkCondition, InteriorEdgeBetweenTwoBoundaryVerticesMayNotCollapse) {
  // grid(2): vertex j * 3 + i at (i, j); cell (0, 1) is split along the
  // diagonal from vertex 3 (on the left side) to vertex 7 (on the top side).
  CurvedMesh m(grid(2, 2.0));
  ConstrainedMesh cm(m.mesh, m.curve);
  ASSERT_TRUE(m.h(3, 7).is_valid());
  ASSERT_FALSE(m.mesh.is_boundary(m.e(3, 7)));
  ASSERT_TRUE(m.mesh.is_boundary(VertexHandle(3)) && m.mesh.is_boundary(VertexHandle(7)));
  EXPECT_FALSE(cm.link_condition_ok(m.h(3, 7)));
  EXPECT_FALSE(cm.link_condition_ok(m.h(7, 3)));
  // The centre vertex 4 may go into any neighbour.
  for (auto g : m.mesh.voh_range(VertexHandle(4))) EXPECT_TRUE(cm.link_condition_ok(g));
}

TEST(ConstrainedMeshLinkCondition, AgreesWithOpenMeshOnEveryHalfedge) {
  const std::vector<std::pair<std::string, TriangleMesh>> meshes = {
      {"fan(3)", fan(3)},
      {"fan(6)", fan(6, 0.5)},
      {"grid(1)", grid(1, 1.0)},
      {"grid(3)", grid(3, 1.0)},
      {"tetrahedron",
       {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}}},
      {"alternating_grid(4)", alternating_grid(4, 1.0)},
      {"cube(2)", cube(2)},
      {"icosphere(1)", icosphere(1)},
      {"torus(8, 5)", torus(8, 5, 1.0, 0.3)}};
  size_t allowed = 0, refused = 0;
  for (const auto& [name, tm] : meshes) {
    CurvedMesh m(tm);
    ConstrainedMesh cm(m.mesh, m.curve);
    for (auto h : m.mesh.halfedges()) {
      const bool ok = cm.link_condition_ok(h);
      EXPECT_EQ(ok, m.mesh.is_collapse_ok(h)) << name << " halfedge " << h.idx();
      EXPECT_EQ(ok, cm.link_condition_ok(m.mesh.opposite_halfedge_handle(h))) << name;
      ++(ok ? allowed : refused);
    }
  }
  EXPECT_GT(allowed, 100u);
  EXPECT_GT(refused, 10u);
}

// --- curves merging around a cap ----------------------------------------------

// A sliver (v0, v1, vl) = (2, 1, 0) with its corner at v0 over 150°, inside a
// disk: v0 sits just below the segment from vl to v1, B = 3 below and (with
// the top face) T = 4 above.
TriangleMesh sliver(double v0_y, bool with_top) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {1, v0_y, 0}, {1, -1, 0}};
  m.triangles = {{2, 1, 0}, {2, 0, 3}, {1, 2, 3}};
  if (with_top) {
    m.positions.emplace_back(1, 1, 0);
    m.triangles.push_back({0, 1, 4});
  }
  return m;
}

TEST(ConstrainedMeshMerge, TwoCurvesAroundASliverCapMayMerge) {
  CurvedMesh m(sliver(-0.1, true));  // the corner at v0: 168.6°
  ConstrainedMesh cm(m.mesh, m.curve);
  const HalfedgeHandle h = m.h(2, 1);  // collapses v0 = 2 into v1 = 1, in the sliver
  const HalfedgeHandle lost = m.mesh.prev_halfedge_handle(h), kept = m.mesh.next_halfedge_handle(h);
  ASSERT_EQ(m.mesh.edge_handle(lost), m.e(0, 2));
  ASSERT_EQ(m.mesh.edge_handle(kept), m.e(1, 0));
  ASSERT_TRUE(is_cap_corner(m.mesh.point(VertexHandle(2)), m.mesh.point(VertexHandle(1)),
                            m.mesh.point(VertexHandle(0))));
  cm.set_curve(m.e(0, 2), 0);
  cm.set_curve(m.e(1, 0), 1);
  EXPECT_TRUE(cm.merge_ok(lost, kept));
  EXPECT_TRUE(cm.merges_ok(h));
  ASSERT_TRUE(cm.link_condition_ok(h));
  cm.collapse(h);
  EXPECT_TRUE(m.mesh.status(VertexHandle(2)).deleted());
  // The kept edge keeps its own curve: curve 0 simply joins curve 1 there.
  ASSERT_TRUE(m.h(1, 0).is_valid());
  EXPECT_EQ(cm.curve(m.e(1, 0)), 1);
}

TEST(ConstrainedMeshMerge, TwoCurvesMayNotMergeWithoutACap) {
  CurvedMesh m(sliver(-0.5, true));  // the corner at v0: 126.9°
  ConstrainedMesh cm(m.mesh, m.curve);
  const HalfedgeHandle h = m.h(2, 1);
  ASSERT_FALSE(is_cap_corner(m.mesh.point(VertexHandle(2)), m.mesh.point(VertexHandle(1)),
                             m.mesh.point(VertexHandle(0))));
  cm.set_curve(m.e(0, 2), 0);
  cm.set_curve(m.e(1, 0), 1);
  EXPECT_FALSE(cm.merges_ok(h));
  // One constrained edge alone always may: it is carried over.
  cm.set_curve(m.e(1, 0), kNoCurve);
  EXPECT_TRUE(cm.merges_ok(h));
}

TEST(ConstrainedMeshMerge, BoundaryEdgesNeverMerge) {
  CurvedMesh m(sliver(-0.1, false));  // no top face: (vl, v1) is a boundary edge
  ConstrainedMesh cm(m.mesh, m.curve);
  ASSERT_TRUE(m.mesh.is_boundary(m.e(1, 0)));
  cm.set_curve(m.e(0, 2), 0);
  cm.set_curve(m.e(1, 0), 1);
  EXPECT_FALSE(cm.merges_ok(m.h(2, 1)));
}

TEST(ConstrainedMeshMerge, ACurveThroughTheRemovedVertexMovesOntoTheKeptEdge) {
  CurvedMesh m(sliver(-0.5, true));
  ConstrainedMesh cm(m.mesh, m.curve);
  cm.set_curve(m.e(0, 2), 7);
  const HalfedgeHandle h = m.h(2, 1);
  ASSERT_TRUE(cm.merges_ok(h) && cm.link_condition_ok(h));
  cm.collapse(h);
  ASSERT_TRUE(m.h(1, 0).is_valid());
  EXPECT_EQ(cm.curve(m.e(1, 0)), 7);
  size_t on_curve = 0;
  for (auto e : m.mesh.edges()) on_curve += !m.mesh.status(e).deleted() && cm.curve(e) == 7;
  EXPECT_EQ(on_curve, 1u);
}

// --- classification on a cube ---------------------------------------------------

TEST(ConstrainedMeshClassify, CubeCornersEdgeMidpointsAndFaceInteriors) {
  TriMesh om = to_openmesh(cube(1));  // 8 vertices, 12 faces, 18 edges
  const FeatureSet features = detect_features(om);
  ASSERT_EQ(features.feature_edges, 12u);
  ASSERT_EQ(features.curves, 12u);
  const auto curve = start_remeshing(om, features, 1.0, false);
  ConstrainedMesh cm(om, curve);
  for (auto v : om.vertices()) EXPECT_EQ(cm.classify(v).kind, VertexKind::kCorner) << v.idx();

  std::vector<EdgeHandle> creases, diagonals;
  for (auto e : om.edges()) (cm.curve(e) != kNoCurve ? creases : diagonals).push_back(e);
  ASSERT_EQ(creases.size(), 12u);
  ASSERT_EQ(diagonals.size(), 6u);
  for (EdgeHandle e : creases) {
    const int32_t id = cm.curve(e);
    const VertexHandle a = om.from_vertex_handle(om.halfedge_handle(e, 0));
    const VertexHandle b = om.to_vertex_handle(om.halfedge_handle(e, 0));
    const VertexHandle v = cm.split(e, 0.5 * (om.point(a) + om.point(b)));
    const VertexClass k = cm.classify(v);
    EXPECT_EQ(k.kind, VertexKind::kCurve);
    EXPECT_EQ(k.curve, id);
    EXPECT_EQ(cm.curve(om.edge_handle(om.find_halfedge(v, a))), id);
    EXPECT_EQ(cm.curve(om.edge_handle(om.find_halfedge(v, b))), id);
    int free_edges = 0;
    for (HalfedgeHandle g : cm.outgoing(v)) {
      if (cm.curve_of(g) == kNoCurve) {
        ++free_edges;
        EXPECT_FALSE(cm.may_remove(k, om.edge_handle(g)));  // it would leave its curve
      } else {
        EXPECT_TRUE(cm.may_remove(k, om.edge_handle(g)));  // it slides along it
      }
    }
    EXPECT_EQ(free_edges, 2);
  }
  for (EdgeHandle e : diagonals) {
    const HalfedgeHandle h = om.halfedge_handle(e, 0);
    const VertexHandle v =
        cm.split(e, 0.5 * (om.point(om.from_vertex_handle(h)) + om.point(om.to_vertex_handle(h))));
    const VertexClass k = cm.classify(v);
    EXPECT_EQ(k.kind, VertexKind::kFree);
    EXPECT_EQ(k.curve, kNoCurve);
    for (HalfedgeHandle g : cm.outgoing(v)) {
      EXPECT_EQ(cm.curve_of(g), kNoCurve);
      EXPECT_TRUE(cm.may_remove(k, om.edge_handle(g)));
    }
  }
  ASSERT_EQ(om.n_vertices(), 8u + 12u + 6u);
  for (int i = 0; i < 8; ++i) {
    const VertexHandle corner(i);
    const VertexClass k = cm.classify(corner);
    EXPECT_EQ(k.kind, VertexKind::kCorner) << i;
    for (HalfedgeHandle g : cm.outgoing(corner)) EXPECT_FALSE(cm.may_remove(k, om.edge_handle(g)));
  }
}

TEST(ConstrainedMeshClassify, TwoEdgesOfDifferentCurvesMakeACorner) {
  CurvedMesh m(fan(6));
  ConstrainedMesh cm(m.mesh, m.curve);
  EXPECT_EQ(cm.classify(VertexHandle(0)).kind, VertexKind::kFree);
  cm.set_curve(m.e(0, 1), 3);
  EXPECT_EQ(cm.classify(VertexHandle(0)).kind, VertexKind::kCorner);  // a curve's end
  cm.set_curve(m.e(0, 4), 3);
  EXPECT_EQ(cm.classify(VertexHandle(0)).kind, VertexKind::kCurve);
  EXPECT_EQ(cm.classify(VertexHandle(0)).curve, 3);
  cm.set_curve(m.e(0, 4), 5);
  EXPECT_EQ(cm.classify(VertexHandle(0)).kind, VertexKind::kCorner);
  cm.set_curve(m.e(0, 4), 3);
  cm.set_curve(m.e(0, 2), 3);
  EXPECT_EQ(cm.classify(VertexHandle(0)).kind, VertexKind::kCorner);  // a junction of three
}

}  // namespace
}  // namespace nonobtuse
