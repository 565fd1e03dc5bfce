// refine_around and bisect_longest of refinement.h. Why midpoints, and not
// points on the input surface: the subdivided faces keep their plane, so
// nothing folds and, off the curves, no angle moves; the repairs that follow
// move the new vertices onto the input (every move is projected) and only
// where that makes the faces better. Curve vertices go onto their curve at
// once: the boundary must stay the input's.
#include "remesh/local/refinement.h"

#include <algorithm>
#include <array>
#include <utility>

namespace nonobtuse::local {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

namespace {

// h's midpoint, on its curve if it has one: a boundary or feature vertex
// must stay on the input's curve (a chord's midpoint is off it).
Vec3 midpoint(const TriMesh& mesh, const ConstrainedMesh& cm, const CurveProjector& curves,
              HalfedgeHandle h) {
  const Vec3 m =
      0.5 * (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h)));
  const int32_t c = cm.curve_of(h);
  return c == kNoCurve ? m : curves.closest_point(c, m);
}

}  // namespace

size_t refine_around(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                     const CurveProjector& curves, const std::vector<FaceHandle>& faces) {
  ConstrainedMesh cm(mesh, curve);
  std::vector<VertexHandle> vertices;
  for (FaceHandle f : faces) {
    for (VertexHandle v : mesh.fv_range(f)) vertices.push_back(v);
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  // Edges by their ends: each split renews the handles around it.
  std::vector<std::pair<VertexHandle, VertexHandle>> edges;
  for (VertexHandle v : vertices) {
    for (HalfedgeHandle h : Outgoing(mesh, v)) {
      if (mesh.is_boundary(h)) continue;
      for (HalfedgeHandle g : mesh.fh_range(mesh.face_handle(h))) {
        const VertexHandle a = mesh.from_vertex_handle(g), b = mesh.to_vertex_handle(g);
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  const size_t first_new = mesh.n_vertices();
  std::vector<std::array<VertexHandle, 3>> splits;  // new vertex, the edge's ends
  for (const auto& [a, b] : edges) {
    const HalfedgeHandle h = mesh.find_halfedge(a, b);
    if (!h.is_valid()) continue;
    const VertexHandle v = cm.split(mesh.edge_handle(h), midpoint(mesh, cm, curves, h));
    splits.push_back({v, a, b});
  }
  auto is_new = [&](VertexHandle v) { return static_cast<size_t>(v.idx()) >= first_new; };
  std::vector<EdgeHandle> to_flip;
  for (const auto& [v, a, b] : splits) {
    to_flip.clear();
    for (HalfedgeHandle h : Outgoing(mesh, v)) {
      const VertexHandle w = mesh.to_vertex_handle(h);
      if (w == a || w == b || is_new(w) || mesh.is_boundary(mesh.edge_handle(h))) continue;
      const VertexHandle l = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
      const VertexHandle r =
          mesh.to_vertex_handle(mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(h)));
      if (is_new(l) && is_new(r)) to_flip.push_back(mesh.edge_handle(h));
    }
    for (EdgeHandle e : to_flip) {
      if (cm.curve(e) == kNoCurve && mesh.is_flip_ok(e)) mesh.flip(e);
    }
  }
  return splits.size();
}

size_t bisect_longest(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                      const CurveProjector& curves, const std::vector<FaceHandle>& faces) {
  ConstrainedMesh cm(mesh, curve);
  // By their ends: a split renews the handles of the faces around it, and
  // two of `faces` may share their longest edge.
  std::vector<std::pair<VertexHandle, VertexHandle>> edges;
  for (FaceHandle f : faces) {
    HalfedgeHandle best;
    double longest = -1;
    for (HalfedgeHandle g : mesh.fh_range(f)) {
      const double l =
          (mesh.point(mesh.to_vertex_handle(g)) - mesh.point(mesh.from_vertex_handle(g))).sqrnorm();
      if (l > longest) {
        longest = l;
        best = g;
      }
    }
    const VertexHandle a = mesh.from_vertex_handle(best), b = mesh.to_vertex_handle(best);
    edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  size_t n = 0;
  for (const auto& [a, b] : edges) {
    const HalfedgeHandle h = mesh.find_halfedge(a, b);
    if (!h.is_valid()) continue;
    cm.split(mesh.edge_handle(h), midpoint(mesh, cm, curves, h));
    ++n;
  }
  return n;
}

}  // namespace nonobtuse::local
