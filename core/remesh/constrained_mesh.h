// The constrained-edge kernel of the remeshers that keep curves (`isotropic`
// and `local`): a halfedge mesh whose feature and boundary edges carry a curve
// id (the `e:curve` property of start_remeshing, kNoCurve on free edges), and
// the predicates and edits that keep those curves intact through splits and
// collapses. As pmp-library keeps is_collapse_ok and is_flip_ok on its
// SurfaceMesh, these live once, on the mesh; the remeshers decide which
// operation to try and where to put vertices.
//
// A vertex knows whether it is free, on a curve or a corner only from the
// constrained edges around it (classify), so no vertex flag can go stale when
// edges are split or collapsed.
#pragma once

#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "remesh/feature_detection.h"

#include <cstdint>
#include <vector>

namespace nonobtuse {

// How a vertex may move, from the constrained edges around it.
enum class VertexKind : uint8_t {
  kFree,    // no constrained edge: moves on the surface
  kCurve,   // exactly two, on the same curve: moves along that curve
  kCorner,  // any other count, or two on different curves: fixed
};

struct VertexClass {
  VertexKind kind = VertexKind::kFree;
  int32_t curve = kNoCurve;  // the curve of a kCurve vertex; kNoCurve otherwise
};

// The outgoing halfedges of a vertex in OpenMesh's circulator order
// (clockwise, from mesh.halfedge_handle(v)), without the smart circulators'
// validity checks on every step: they made up ~8% of an isotropic pass. An
// isolated vertex has none. `for (HalfedgeHandle h : Outgoing(mesh, v))`.
class Outgoing {
 public:
  Outgoing(const TriMesh& mesh, OpenMesh::VertexHandle v)
      : mesh_(mesh), start_(mesh.halfedge_handle(v)) {}
  struct End {};
  class Iterator {
   public:
    Iterator(const TriMesh& mesh, OpenMesh::HalfedgeHandle start)
        : mesh_(&mesh), h_(start), start_(start), done_(!start.is_valid()) {}
    OpenMesh::HalfedgeHandle operator*() const { return h_; }
    Iterator& operator++() {
      h_ = mesh_->next_halfedge_handle(mesh_->opposite_halfedge_handle(h_));
      done_ = h_ == start_;
      return *this;
    }
    bool operator!=(End) const { return !done_; }

   private:
    const TriMesh* mesh_;
    OpenMesh::HalfedgeHandle h_, start_;
    bool done_;
  };
  Iterator begin() const { return {mesh_, start_}; }
  End end() const { return {}; }

 private:
  const TriMesh& mesh_;
  OpenMesh::HalfedgeHandle start_;
};

// Whether the corner at p of triangle (p, q, r) is over 150°, which makes the
// face a cap (CGAL uses 160°).
inline bool is_cap_corner(const Vec3& p, const Vec3& q, const Vec3& r) {
  constexpr double kCosCap = 0.8660254037844386;  // cos(30°)
  const Vec3 a = q - p, b = r - p;
  return (a | b) < -kCosCap * a.norm() * b.norm();
}

// A mesh and its edges' curve ids, seen together. Holds references: the mesh
// and the property must outlive it. Not thread-safe (link_condition_ok reuses
// a scratch buffer); one per remesher.
class ConstrainedMesh {
 public:
  using EdgeHandle = OpenMesh::EdgeHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using VertexHandle = OpenMesh::VertexHandle;

  // \pre `curve` is an edge property of `mesh`.
  ConstrainedMesh(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve)
      : mesh_(mesh), curve_(curve) {}

  // The curve id of edge e (of h's edge), kNoCurve if it is free.
  int32_t curve(EdgeHandle e) const { return mesh_.property(curve_, e); }
  int32_t curve_of(HalfedgeHandle h) const { return curve(mesh_.edge_handle(h)); }
  void set_curve(EdgeHandle e, int32_t c) { mesh_.property(curve_, e) = c; }

  Outgoing outgoing(VertexHandle v) const { return {mesh_, v}; }

  // Free with no constrained edge, on curve c with exactly two of curve c,
  // a corner otherwise (one edge, three or more, or two of different curves).
  // Circulates the vertex: callers that classify every vertex of a large mesh
  // skip the free ones by a flag of their own first.
  VertexClass classify(VertexHandle v) const {
    int count = 0;
    int32_t first = kNoCurve;
    bool same = true;
    for (HalfedgeHandle h : outgoing(v)) {
      const int32_t c = curve_of(h);
      if (c == kNoCurve) continue;
      if (count++ == 0) {
        first = c;
      } else if (c != first) {
        same = false;
      }
    }
    if (count == 0) return {VertexKind::kFree, kNoCurve};
    if (count == 2 && same) return {VertexKind::kCurve, first};
    return {VertexKind::kCorner, kNoCurve};
  }

  // Whether a vertex of class k may be removed by collapsing edge e: only if
  // it is free, or e is one of its two curve edges (it slides along its own
  // curve). A corner never goes.
  bool may_remove(const VertexClass& k, EdgeHandle e) const {
    if (k.kind == VertexKind::kFree) return true;
    return k.kind == VertexKind::kCurve && curve(e) != kNoCurve;
  }

  // A collapse of v0 into v1 merges edge `lost` (vl, v0) of a removed face
  // into `kept` (v1, vl). Two constrained edges may only merge where the face
  // is a cap at v0 (two curves running side by side around a sliver, as scan
  // noise makes them, and nothing else can remove the sliver): the curve
  // through v0 then simply joins the other. Otherwise the curve would fold
  // onto itself or a three-edge loop vanish. Boundary edges never merge.
  bool merge_ok(HalfedgeHandle lost, HalfedgeHandle kept) const {
    if (curve_of(lost) == kNoCurve || curve_of(kept) == kNoCurve) return true;
    if (mesh_.is_boundary(mesh_.edge_handle(lost)) || mesh_.is_boundary(mesh_.edge_handle(kept))) {
      return false;
    }
    return is_cap_corner(mesh_.point(mesh_.to_vertex_handle(lost)),
                         mesh_.point(mesh_.from_vertex_handle(kept)),
                         mesh_.point(mesh_.from_vertex_handle(lost)));
  }

  // merge_ok for both faces of h (one at the boundary) when h's from-vertex
  // is collapsed into its to-vertex: (prev(h), next(h)) on h's face,
  // (next(o), prev(o)) on the opposite one. On the opposite face the cap
  // test reads the corner at the far vertex from a zero-length side, which
  // is never a cap: there two constrained edges never merge. The outputs
  // depend on it, so it stays as it is until a change that may alter them.
  bool merges_ok(HalfedgeHandle h) const {
    const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
    if (!mesh_.is_boundary(h) &&
        !merge_ok(mesh_.prev_halfedge_handle(h), mesh_.next_halfedge_handle(h))) {
      return false;
    }
    return mesh_.is_boundary(o) ||
           merge_ok(mesh_.next_halfedge_handle(o), mesh_.prev_halfedge_handle(o));
  }

  // OpenMesh's is_collapse_ok for h, the link condition plus its boundary
  // rules (no face left with two boundary edges, no interior edge between two
  // boundary vertices), without its per-call allocation and status tagging,
  // which cost about 15% of an isotropic pass. Symmetric in the edge's two
  // directions. Says nothing about curves: see may_remove and merges_ok.
  // \pre h is not deleted.
  bool link_condition_ok(HalfedgeHandle h);

  // Splits e at p and returns the new vertex v. Both halves keep e's curve
  // (e itself now joins v and e's halfedge 0's to-vertex; a new edge joins v
  // and its from-vertex); the edges from v across e's faces are free.
  VertexHandle split(EdgeHandle e, const Vec3& p);

  // Collapses h's from-vertex v0 into its to-vertex v1 (OpenMesh's
  // collapse(h), which keeps v1's edges of the two removed faces): a curve
  // through v0 moves onto v1's edge, which keeps its own curve if it has one
  // (see merge_ok). \pre the collapse is allowed (link_condition_ok,
  // may_remove for v0, merges_ok); garbage is left for garbage collection.
  void collapse(HalfedgeHandle h);

 private:
  TriMesh& mesh_;
  OpenMesh::EPropHandleT<int32_t> curve_;
  std::vector<VertexHandle> ring_;  // link_condition_ok's scratch
};

}  // namespace nonobtuse
