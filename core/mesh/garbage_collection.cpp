#include "mesh/garbage_collection.h"

#include <cassert>
#include <vector>

namespace nonobtuse {
namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

std::vector<OpenMesh::BaseProperty*> live(OpenMesh::BaseKernel::prop_iterator begin,
                                          OpenMesh::BaseKernel::prop_iterator end) {
  std::vector<OpenMesh::BaseProperty*> props;
  for (auto it = begin; it != end; ++it) {
    if (*it) props.push_back(*it);
  }
  return props;
}

// OpenMesh's compaction of n elements: the first deleted one swaps with the
// last live one until the two meet (the status is a property, so it swaps
// too). Returns the new size; moved[i - new size] = the new index of the
// element that was at i, for every live i at or past the new size.
template <class Deleted, class Swap>
size_t compact(size_t n, const Deleted& deleted, const Swap& swap, std::vector<int>& moved) {
  moved.clear();
  if (n == 0) return 0;
  std::vector<std::pair<size_t, size_t>> moves;  // (to, from)
  size_t i0 = 0, i1 = n - 1;
  for (;;) {
    while (!deleted(i0) && i0 < i1) ++i0;
    while (deleted(i1) && i0 < i1) --i1;
    if (i0 >= i1) break;
    swap(i0, i1);
    moves.push_back({i0, i1});
  }
  const size_t size = deleted(i0) ? i0 : i0 + 1;
  moved.assign(n - size, -1);
  for (const auto& [to, from] : moves) moved[from - size] = static_cast<int>(to);
  return size;
}

}  // namespace

void collect_garbage(TriMesh& mesh) {
  assert(mesh.has_vertex_status() && mesh.has_edge_status() && mesh.has_face_status());
  std::vector<int> moved_v, moved_e, moved_f;

  const auto vprops = live(mesh.vprops_begin(), mesh.vprops_end());
  const size_t nv = compact(
      mesh.n_vertices(),
      [&](size_t i) { return mesh.status(VertexHandle(static_cast<int>(i))).deleted(); },
      [&](size_t i, size_t j) {
        std::swap(mesh.vertex(VertexHandle(static_cast<int>(i))),
                  mesh.vertex(VertexHandle(static_cast<int>(j))));
        for (auto* p : vprops) p->swap(i, j);
      },
      moved_v);
  const auto eprops = live(mesh.eprops_begin(), mesh.eprops_end());
  const auto hprops = live(mesh.hprops_begin(), mesh.hprops_end());
  const size_t ne = compact(
      mesh.n_edges(),
      [&](size_t i) { return mesh.status(EdgeHandle(static_cast<int>(i))).deleted(); },
      [&](size_t i, size_t j) {
        std::swap(mesh.edge(EdgeHandle(static_cast<int>(i))),
                  mesh.edge(EdgeHandle(static_cast<int>(j))));
        for (auto* p : eprops) p->swap(i, j);
        for (auto* p : hprops) {
          p->swap(2 * i, 2 * j);
          p->swap(2 * i + 1, 2 * j + 1);
        }
      },
      moved_e);
  const auto fprops = live(mesh.fprops_begin(), mesh.fprops_end());
  const size_t nf = compact(
      mesh.n_faces(),
      [&](size_t i) { return mesh.status(FaceHandle(static_cast<int>(i))).deleted(); },
      [&](size_t i, size_t j) {
        std::swap(mesh.face(FaceHandle(static_cast<int>(i))),
                  mesh.face(FaceHandle(static_cast<int>(j))));
        for (auto* p : fprops) p->swap(i, j);
      },
      moved_f);
  mesh.resize(nv, ne, nf);

  // Handles below the new sizes (and invalid ones, -1) stay as they are.
  const int iv = static_cast<int>(nv), ih = static_cast<int>(2 * ne), jf = static_cast<int>(nf);
  auto map_v = [&](VertexHandle v) {
    return v.idx() < iv ? v : VertexHandle(moved_v[static_cast<size_t>(v.idx() - iv)]);
  };
  auto map_h = [&](HalfedgeHandle h) {
    if (h.idx() < ih) return h;
    const size_t e = static_cast<size_t>(h.idx() >> 1) - ne;
    return HalfedgeHandle(2 * moved_e[e] + (h.idx() & 1));
  };
  auto map_f = [&](FaceHandle f) {
    return f.idx() < jf ? f : FaceHandle(moved_f[static_cast<size_t>(f.idx() - jf)]);
  };
  for (int v = 0; v < iv; ++v) {
    const VertexHandle vh(v);
    mesh.set_halfedge_handle(vh, map_h(mesh.halfedge_handle(vh)));
  }
  for (int f = 0; f < jf; ++f) {
    const FaceHandle fh(f);
    mesh.set_halfedge_handle(fh, map_h(mesh.halfedge_handle(fh)));
  }
  for (int i = 0; i < ih; ++i) {
    const HalfedgeHandle h(i);
    mesh.set_vertex_handle(h, map_v(mesh.to_vertex_handle(h)));
    mesh.set_face_handle(h, map_f(mesh.face_handle(h)));
    // Both links of every halfedge, each where it is stored: no scattered writes.
    const HalfedgeHandle next = mesh.next_halfedge_handle(h), prev = mesh.prev_halfedge_handle(h);
    if (map_h(next) != next) mesh.set_next_halfedge_handle(h, map_h(next));
    if (map_h(prev) != prev) mesh.set_prev_halfedge_handle(h, map_h(prev));
  }
}

}  // namespace nonobtuse
