// collect_garbage must leave the mesh exactly as OpenMesh's
// garbage_collection() does: the remeshers work in handle order, so any
// difference would change their outputs.
#include "mesh/garbage_collection.h"

#include "fixtures.h"
#include "mesh/openmesh_convert.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace nonobtuse {
namespace {

using namespace nonobtuse::test;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// Collapses about every `stride`-th edge that OpenMesh allows, and splits a
// few, so that live elements sit past the end and deleted ones before it.
TriMesh damaged(const TriangleMesh& input, int stride, OpenMesh::EPropHandleT<int>& tag) {
  TriMesh mesh = to_openmesh(input);
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_halfedge_status();
  mesh.request_face_status();
  mesh.add_property(tag, "e:tag");
  for (auto e : mesh.edges()) mesh.property(tag, e) = e.idx();
  const size_t n = mesh.n_edges();
  for (size_t i = 0; i < n; i += 5) {
    const EdgeHandle e(static_cast<int>(i));
    mesh.split(e, mesh.add_vertex(mesh.calc_edge_midpoint(e)));
  }
  uint32_t state = 12345;
  for (size_t i = 0; i < mesh.n_edges(); ++i) {
    state = state * 1664525u + 1013904223u;
    const EdgeHandle e(static_cast<int>(i));
    if (mesh.status(e).deleted() || (state >> 16) % stride != 0) continue;
    const HalfedgeHandle h = mesh.halfedge_handle(e, (state >> 8) & 1);
    if (mesh.is_collapse_ok(h)) mesh.collapse(h);
  }
  return mesh;
}

void expect_same(const TriMesh& a, const TriMesh& b, OpenMesh::EPropHandleT<int> tag) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_edges(), b.n_edges());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  for (size_t i = 0; i < a.n_vertices(); ++i) {
    const VertexHandle v(static_cast<int>(i));
    EXPECT_EQ(a.point(v), b.point(v)) << "vertex " << i;
    EXPECT_EQ(a.halfedge_handle(v), b.halfedge_handle(v)) << "vertex " << i;
    EXPECT_FALSE(b.status(v).deleted());
  }
  for (size_t i = 0; i < a.n_halfedges(); ++i) {
    const HalfedgeHandle h(static_cast<int>(i));
    EXPECT_EQ(a.to_vertex_handle(h), b.to_vertex_handle(h)) << "halfedge " << i;
    EXPECT_EQ(a.next_halfedge_handle(h), b.next_halfedge_handle(h)) << "halfedge " << i;
    EXPECT_EQ(a.prev_halfedge_handle(h), b.prev_halfedge_handle(h)) << "halfedge " << i;
    EXPECT_EQ(a.face_handle(h), b.face_handle(h)) << "halfedge " << i;
  }
  for (size_t i = 0; i < a.n_edges(); ++i) {
    const EdgeHandle e(static_cast<int>(i));
    EXPECT_EQ(a.property(tag, e), b.property(tag, e)) << "edge " << i;
    EXPECT_FALSE(b.status(e).deleted());
  }
  for (size_t i = 0; i < a.n_faces(); ++i) {
    const FaceHandle f(static_cast<int>(i));
    EXPECT_EQ(a.halfedge_handle(f), b.halfedge_handle(f)) << "face " << i;
    EXPECT_FALSE(b.status(f).deleted());
  }
}

void check(const TriangleMesh& input, int stride) {
  OpenMesh::EPropHandleT<int> tag;
  TriMesh expected = damaged(input, stride, tag);
  TriMesh actual = expected;
  const size_t before = expected.n_vertices();
  expected.garbage_collection();
  collect_garbage(actual);
  EXPECT_LT(expected.n_vertices(), before);  // the test removed something
  expect_same(expected, actual, tag);
}

TEST(GarbageCollection, SameAsOpenMeshOnAClosedSurface) {
  for (int stride : {2, 3, 7}) check(icosphere(3), stride);
}

TEST(GarbageCollection, SameAsOpenMeshWithABoundary) {
  for (int stride : {2, 5}) check(alternating_grid(8, 1.0), stride);
}

TEST(GarbageCollection, NothingDeletedChangesNothing) {
  OpenMesh::EPropHandleT<int> tag;
  TriMesh expected = damaged(cube(3), 1 << 30, tag);
  TriMesh actual = expected;
  expected.garbage_collection();
  collect_garbage(actual);
  expect_same(expected, actual, tag);
}

}  // namespace
}  // namespace nonobtuse
