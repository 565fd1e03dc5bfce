// The curve-keeping edits and OpenMesh's link condition without its
// allocation. Why the curve rules are what they are is in the header; here
// only why the edits are written the way they are.
#include "remesh/constrained_mesh.h"

#include <algorithm>

namespace nonobtuse {

bool ConstrainedMesh::link_condition_ok(HalfedgeHandle h) {
  const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
  const VertexHandle v0 = mesh_.to_vertex_handle(o), v1 = mesh_.to_vertex_handle(h);
  // vl and vr, the vertices opposite the edge (invalid on a boundary side);
  // false if a face of the edge has its two other edges on the boundary: it
  // would collapse to a dangling edge.
  VertexHandle vl, vr;
  auto opposite = [&](HalfedgeHandle g, VertexHandle& v) {
    if (mesh_.is_boundary(g)) return true;
    const HalfedgeHandle g1 = mesh_.next_halfedge_handle(g);
    const HalfedgeHandle g2 = mesh_.next_halfedge_handle(g1);
    v = mesh_.to_vertex_handle(g1);
    return !(mesh_.is_boundary(mesh_.opposite_halfedge_handle(g1)) &&
             mesh_.is_boundary(mesh_.opposite_halfedge_handle(g2)));
  };
  if (!opposite(h, vl) || !opposite(o, vr)) return false;
  if (vl == vr) return false;
  // The two ends may share no neighbour but the two opposite vertices, or
  // the collapse would pinch the surface into a non-manifold edge.
  ring_.clear();
  for (HalfedgeHandle g : outgoing(v0)) ring_.push_back(mesh_.to_vertex_handle(g));
  for (HalfedgeHandle g : outgoing(v1)) {
    const VertexHandle w = mesh_.to_vertex_handle(g);
    if (w == vl || w == vr) continue;
    if (std::find(ring_.begin(), ring_.end(), w) != ring_.end()) return false;
  }
  // An interior edge between two boundary vertices would pinch the surface.
  return !(mesh_.is_boundary(v0) && mesh_.is_boundary(v1) && !mesh_.is_boundary(h) &&
           !mesh_.is_boundary(o));
}

OpenMesh::VertexHandle ConstrainedMesh::split(EdgeHandle e, const Vec3& p) {
  const int32_t c = curve(e);
  const VertexHandle a = mesh_.from_vertex_handle(mesh_.halfedge_handle(e, 0));
  const VertexHandle v = mesh_.add_vertex(p);
  mesh_.split(e, v);  // e now joins v and b; a new edge joins v and a
  // OpenMesh gives the new edges a default-constructed property (0, a curve
  // id), not e's: every edge at v is set.
  for (HalfedgeHandle g : outgoing(v)) set_curve(mesh_.edge_handle(g), kNoCurve);
  if (c != kNoCurve) {
    set_curve(e, c);
    set_curve(mesh_.edge_handle(mesh_.find_halfedge(v, a)), c);
  }
  return v;
}

void ConstrainedMesh::collapse(HalfedgeHandle h) {
  // OpenMesh keeps v1's edges of the two removed faces and deletes v0's.
  auto merge = [&](HalfedgeHandle lost, HalfedgeHandle kept) {
    if (curve_of(kept) == kNoCurve) set_curve(mesh_.edge_handle(kept), curve_of(lost));
  };
  const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
  if (!mesh_.is_boundary(h)) merge(mesh_.prev_halfedge_handle(h), mesh_.next_halfedge_handle(h));
  if (!mesh_.is_boundary(o)) merge(mesh_.next_halfedge_handle(o), mesh_.prev_halfedge_handle(o));
  mesh_.collapse(h);
}

}  // namespace nonobtuse
