// reorder_spatially must be a pure renumbering (same faces, same properties
// on the same elements, consistent connectivity) that brings neighbours
// close in memory.
#include "mesh/spatial_order.h"

#include "fixtures.h"
#include "mesh/openmesh_convert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <numeric>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

using namespace nonobtuse::test;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

using Corner = std::array<double, 3>;
using FaceKey = std::array<Corner, 3>;

Corner corner(const TriMesh& m, VertexHandle v) {
  return {m.point(v)[0], m.point(v)[1], m.point(v)[2]};
}

// The face as its corners from the smallest one on: equal for the same
// oriented triangle whatever its numbering.
FaceKey key(const TriMesh& m, FaceHandle f) {
  HalfedgeHandle h = m.halfedge_handle(f);
  FaceKey k;
  for (Corner& c : k) {
    c = corner(m, m.from_vertex_handle(h));
    h = m.next_halfedge_handle(h);
  }
  std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
  return k;
}

// Tags that must travel with their elements: a vertex's tag, an edge's
// (of another type than the remeshers use, so that the generic path is
// exercised too), a halfedge's and a face's.
struct Tags {
  OpenMesh::VPropHandleT<int> vertex;
  OpenMesh::EPropHandleT<std::string> edge;
  OpenMesh::HPropHandleT<int32_t> halfedge;
  OpenMesh::FPropHandleT<double> face;
};

// The input in a shuffled order (as a file written by some exporters), with
// every element tagged by what it is geometrically.
TriMesh shuffled(const TriangleMesh& input, Tags& tags) {
  TriangleMesh m = input;
  std::vector<uint32_t> perm(m.positions.size());
  std::iota(perm.begin(), perm.end(), 0u);
  uint32_t state = 99;
  for (size_t i = perm.size(); i > 1; --i) {
    state = state * 1664525u + 1013904223u;
    std::swap(perm[i - 1], perm[(state >> 8) % i]);
  }
  std::vector<Vec3> positions(m.positions.size());
  for (size_t i = 0; i < perm.size(); ++i) positions[perm[i]] = m.positions[i];
  m.positions = positions;
  for (Triangle& t : m.triangles) {
    for (uint32_t& v : t) v = perm[v];
  }
  for (size_t i = m.triangles.size(); i > 1; --i) {
    state = state * 1664525u + 1013904223u;
    std::swap(m.triangles[i - 1], m.triangles[(state >> 8) % i]);
  }
  TriMesh mesh = to_openmesh(m);
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_halfedge_status();
  mesh.request_face_status();
  mesh.add_property(tags.vertex);
  mesh.add_property(tags.edge);
  mesh.add_property(tags.halfedge);
  mesh.add_property(tags.face);
  for (auto v : mesh.vertices())
    mesh.property(tags.vertex, v) = static_cast<int>(1e6 * mesh.point(v)[0]);
  for (auto e : mesh.edges()) {
    const Vec3 mid = mesh.calc_edge_midpoint(e);
    mesh.property(tags.edge, e) = std::to_string(mid[0]) + "," + std::to_string(mid[1]);
  }
  for (auto h : mesh.halfedges()) {
    mesh.property(tags.halfedge, h) =
        static_cast<int32_t>(1e6 * mesh.point(mesh.to_vertex_handle(h))[1]);
  }
  for (auto f : mesh.faces()) mesh.property(tags.face, f) = mesh.calc_face_centroid(f)[2];
  return mesh;
}

void expect_consistent(const TriMesh& m) {
  for (auto h : m.halfedges()) {
    ASSERT_EQ(m.next_halfedge_handle(m.prev_halfedge_handle(h)), h);
    ASSERT_EQ(m.from_vertex_handle(m.opposite_halfedge_handle(h)), m.to_vertex_handle(h));
    if (!m.is_boundary(h)) {
      ASSERT_EQ(m.face_handle(m.next_halfedge_handle(h)), m.face_handle(h));
    }
  }
  for (auto v : m.vertices()) ASSERT_EQ(m.from_vertex_handle(m.halfedge_handle(v)), v);
  for (auto f : m.faces()) ASSERT_EQ(m.face_handle(m.halfedge_handle(f)), f);
}

// Every element's tag, keyed by the element's geometry.
struct Snapshot {
  std::map<Corner, int> vertex;
  std::multimap<std::array<Corner, 2>, std::string> edge;
  std::map<std::array<Corner, 2>, int32_t> halfedge;
  std::map<FaceKey, double> face;
  size_t boundary_halfedges = 0;
  bool operator==(const Snapshot&) const = default;
};

Snapshot snapshot(const TriMesh& m, const Tags& tags) {
  Snapshot s;
  for (auto v : m.vertices()) s.vertex[corner(m, v)] = m.property(tags.vertex, v);
  for (auto e : m.edges()) {
    std::array<Corner, 2> ends{corner(m, e.v0()), corner(m, e.v1())};
    std::sort(ends.begin(), ends.end());
    s.edge.insert({ends, m.property(tags.edge, e)});
  }
  for (auto h : m.halfedges()) {
    s.halfedge[{corner(m, m.from_vertex_handle(h)), corner(m, m.to_vertex_handle(h))}] =
        m.property(tags.halfedge, h);
    if (m.is_boundary(h)) ++s.boundary_halfedges;
  }
  for (auto f : m.faces()) s.face[key(m, f)] = m.property(tags.face, f);
  return s;
}

// Mean distance in memory between the two ends of an edge, in vertices.
double mean_edge_span(const TriMesh& m) {
  double sum = 0;
  for (auto e : m.edges()) sum += std::abs(e.v0().idx() - e.v1().idx());
  return sum / static_cast<double>(m.n_edges());
}

void check(const TriangleMesh& input) {
  Tags tags;
  TriMesh mesh = shuffled(input, tags);
  const Snapshot before = snapshot(mesh, tags);
  const double span_before = mean_edge_span(mesh);
  reorder_spatially(mesh);
  expect_consistent(mesh);
  EXPECT_TRUE(snapshot(mesh, tags) == before);
  // Shuffled, an edge spans a third of the vertices on average; along a
  // Z-curve, a small fraction.
  EXPECT_LT(mean_edge_span(mesh), span_before / 8) << "before: " << span_before;
}

TEST(SpatialOrder, RenumbersAClosedSurfaceWithoutChangingIt) {
  check(icosphere(5));
}

TEST(SpatialOrder, RenumbersASurfaceWithABoundaryWithoutChangingIt) {
  check(alternating_grid(60, 1.0));
}

TEST(SpatialOrder, IsDeterministicAndIdempotent) {
  Tags tags;
  TriMesh a = shuffled(icosphere(4), tags);
  TriMesh b = a;
  reorder_spatially(a);
  reorder_spatially(b);
  reorder_spatially(b);  // already in order: nothing moves
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  for (auto v : a.vertices()) ASSERT_EQ(a.point(v), b.point(v));
  for (auto h : a.halfedges()) {
    ASSERT_EQ(a.to_vertex_handle(h), b.to_vertex_handle(h));
    ASSERT_EQ(a.next_halfedge_handle(h), b.next_halfedge_handle(h));
    ASSERT_EQ(a.face_handle(h), b.face_handle(h));
  }
}

TEST(SpatialOrder, EmptyMeshIsLeftAlone) {
  TriMesh mesh;
  reorder_spatially(mesh);
  EXPECT_EQ(mesh.n_vertices(), 0u);
}

}  // namespace
}  // namespace nonobtuse
