#include "mesh/uniform_subdivision.h"

#include <cassert>

namespace nonobtuse {

Subdivision subdivide_uniformly(const TriMesh& mesh, int n) {
  assert(n >= 1);
  const size_t nv = mesh.n_vertices(), ne = mesh.n_edges(), nf = mesh.n_faces();
  const size_t per_edge = static_cast<size_t>(n - 1);
  const size_t per_face = static_cast<size_t>(n - 1) * static_cast<size_t>(n - 2) / 2;
  const size_t faces_per_face = static_cast<size_t>(n) * static_cast<size_t>(n);

  Subdivision out;
  TriMesh& sub = out.mesh;
  const size_t inner_edges = 3 * static_cast<size_t>(n) * per_edge / 2;  // per face
  sub.reserve(nv + ne * per_edge + nf * per_face, ne * static_cast<size_t>(n) + nf * inner_edges,
              nf * faces_per_face);

  std::vector<OpenMesh::VertexHandle> corner(nv);
  // First of the n - 1 vertices inside each edge, numbered from the edge's
  // halfedge 0's from-vertex.
  std::vector<int> edge_first(ne, -1);
  auto corner_of = [&](OpenMesh::VertexHandle v) {
    OpenMesh::VertexHandle& c = corner[static_cast<size_t>(v.idx())];
    if (!c.is_valid()) c = sub.add_vertex(mesh.point(v));
    return c;
  };
  // The k-th vertex (1 <= k < n) from h's from-vertex along h's edge.
  auto on_edge = [&](OpenMesh::HalfedgeHandle h, int k) {
    const OpenMesh::EdgeHandle e = mesh.edge_handle(h);
    const OpenMesh::HalfedgeHandle h0 = mesh.halfedge_handle(e, 0);
    int& first = edge_first[static_cast<size_t>(e.idx())];
    if (first < 0) {
      const Vec3& a = mesh.point(mesh.from_vertex_handle(h0));
      const Vec3& b = mesh.point(mesh.to_vertex_handle(h0));
      first = static_cast<int>(sub.n_vertices());
      for (int i = 1; i < n; ++i) {
        const double t = static_cast<double>(i) / n;
        sub.add_vertex((1 - t) * a + t * b);
      }
    }
    const int i = h == h0 ? k : n - k;
    return OpenMesh::VertexHandle(first + i - 1);
  };

  std::vector<OpenMesh::VertexHandle> grid;  // (i, j), i + j <= n, row by row in j
  auto at = [&](int i, int j) -> OpenMesh::VertexHandle& {
    // Row j holds n + 1 - j entries.
    const int row = j * (n + 1) - j * (j - 1) / 2;
    return grid[static_cast<size_t>(row + i)];
  };
  const size_t grid_size = static_cast<size_t>(n + 1) * static_cast<size_t>(n + 2) / 2;
  for (const auto f : mesh.faces()) {
    const OpenMesh::HalfedgeHandle hab = mesh.halfedge_handle(f);
    const OpenMesh::HalfedgeHandle hbc = mesh.next_halfedge_handle(hab);
    const OpenMesh::HalfedgeHandle hca = mesh.next_halfedge_handle(hbc);
    const OpenMesh::VertexHandle a = mesh.from_vertex_handle(hab);
    const OpenMesh::VertexHandle b = mesh.to_vertex_handle(hab);
    const OpenMesh::VertexHandle c = mesh.to_vertex_handle(hbc);
    grid.assign(grid_size, OpenMesh::VertexHandle());
    // P(i, j) = a + i/n (b - a) + j/n (c - a).
    at(0, 0) = corner_of(a);
    for (int k = 1; k < n; ++k) at(k, 0) = on_edge(hab, k);
    at(n, 0) = corner_of(b);
    for (int k = 1; k < n; ++k) at(n - k, k) = on_edge(hbc, k);
    at(0, n) = corner_of(c);
    for (int k = 1; k < n; ++k) at(0, n - k) = on_edge(hca, k);
    const Vec3 pa = mesh.point(a), pb = mesh.point(b), pc = mesh.point(c);
    for (int j = 1; j < n; ++j) {
      for (int i = 1; i + j < n; ++i) {
        const double s = static_cast<double>(i) / n, t = static_cast<double>(j) / n;
        at(i, j) = sub.add_vertex((1 - s - t) * pa + s * pb + t * pc);
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i + j < n; ++i) {
        sub.add_face(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i + j + 1 < n) sub.add_face(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
    }
  }

  out.parent_edge.assign(sub.n_edges(), -1);
  for (const auto e : mesh.edges()) {
    const OpenMesh::HalfedgeHandle h0 = mesh.halfedge_handle(e, 0);
    OpenMesh::VertexHandle prev = corner[static_cast<size_t>(mesh.from_vertex_handle(h0).idx())];
    for (int k = 1; k <= n; ++k) {
      const OpenMesh::VertexHandle next =
          k < n ? on_edge(h0, k) : corner[static_cast<size_t>(mesh.to_vertex_handle(h0).idx())];
      const OpenMesh::HalfedgeHandle g = sub.find_halfedge(prev, next);
      assert(g.is_valid());
      out.parent_edge[static_cast<size_t>(sub.edge_handle(g).idx())] = e.idx();
      prev = next;
    }
  }
  return out;
}

}  // namespace nonobtuse
