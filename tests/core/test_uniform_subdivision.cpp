// subdivide_uniformly must be exact: every new face similar to its parent
// and on it, the surface closed where it was, and every input edge's pieces
// known.
#include "mesh/uniform_subdivision.h"

#include "fixtures.h"
#include "mesh/openmesh_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace nonobtuse {
namespace {

using namespace nonobtuse::test;

size_t boundary_loops(const TriMesh& m) {
  std::vector<char> seen(m.n_halfedges(), 0);
  size_t loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_boundary(h) || seen[static_cast<size_t>(h.idx())]) continue;
    ++loops;
    for (auto g = h; !seen[static_cast<size_t>(g.idx())]; g = m.next_halfedge_handle(g)) {
      seen[static_cast<size_t>(g.idx())] = 1;
    }
  }
  return loops;
}

void check(const TriangleMesh& input, int n) {
  const TriMesh mesh = to_openmesh(input);
  const Subdivision s = subdivide_uniformly(mesh, n);
  const TriMesh& sub = s.mesh;
  const size_t nn = static_cast<size_t>(n);
  ASSERT_EQ(sub.n_faces(), mesh.n_faces() * nn * nn);
  EXPECT_EQ(sub.n_vertices(), mesh.n_vertices() + mesh.n_edges() * (nn - 1) +
                                  mesh.n_faces() * (nn - 1) * (nn - 2) / 2);
  // Euler characteristic and boundary loops kept: no crack along an edge.
  const auto euler = [](const TriMesh& m) {
    return static_cast<long>(m.n_vertices()) - static_cast<long>(m.n_edges()) +
           static_cast<long>(m.n_faces());
  };
  EXPECT_EQ(euler(sub), euler(mesh));
  EXPECT_EQ(boundary_loops(sub), boundary_loops(mesh));

  // Face j*n*n .. (j+1)*n*n - 1 come from input face j: each has 1/n^2 of its
  // area, its normal, and its corners in its plane.
  for (auto f : mesh.faces()) {
    const Vec3 normal = mesh.calc_face_normal(f);
    const double area = mesh.calc_face_area(f);
    const Vec3 c = mesh.calc_face_centroid(f);
    for (size_t k = 0; k < nn * nn; ++k) {
      const OpenMesh::FaceHandle g(static_cast<int>(static_cast<size_t>(f.idx()) * nn * nn + k));
      ASSERT_NEAR(sub.calc_face_area(g), area / (n * n), 1e-12 * area);
      ASSERT_GT(sub.calc_face_normal(g) | normal, 1 - 1e-9);
      for (auto v : sub.fv_range(g)) ASSERT_NEAR((sub.point(v) - c) | normal, 0, 1e-12);
    }
  }

  // Each input edge is covered by exactly n pieces of 1/n of its length;
  // the other edges lie inside faces, so only they are not on an input edge.
  ASSERT_EQ(s.parent_edge.size(), sub.n_edges());
  std::map<int, std::pair<int, double>> pieces;  // input edge -> (count, length)
  for (auto e : sub.edges()) {
    const int p = s.parent_edge[static_cast<size_t>(e.idx())];
    if (p < 0) {
      EXPECT_FALSE(sub.is_boundary(e));
      continue;
    }
    EXPECT_EQ(sub.is_boundary(e), mesh.is_boundary(OpenMesh::EdgeHandle(p)));
    pieces[p].first += 1;
    pieces[p].second += sub.calc_edge_length(e);
  }
  ASSERT_EQ(pieces.size(), mesh.n_edges());
  for (auto e : mesh.edges()) {
    EXPECT_EQ(pieces[e.idx()].first, n);
    EXPECT_NEAR(pieces[e.idx()].second, mesh.calc_edge_length(e), 1e-12);
  }
}

TEST(UniformSubdivision, ClosedSurfaceStaysClosedAndExact) {
  for (int n : {1, 2, 3, 7}) check(icosphere(1), n);
}

TEST(UniformSubdivision, BoundaryStaysOneLoop) {
  for (int n : {2, 5}) check(alternating_grid(4, 1.0), n);
}

}  // namespace
}  // namespace nonobtuse
