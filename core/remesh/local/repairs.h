// The local method's repairs of one bad face (internal to
// local_remeshing.cpp, whose round driver decides which faces to repair and
// when to give up): flips, vertex moves, edge splits with ring flips and edge
// collapses, each judged on the patch it rewrites before it is applied.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"
#include "remesh/local/input_orientation.h"
#include "remesh/local/star_placement.h"
#include "remesh/local_remeshing.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace nonobtuse::local {

// The repairs on one mesh, with the bound they aim at and the counters they
// add to (report's flips, relocations, splits, collapses, attempts, ...).
// References everything it is given, which must outlive it; requests the
// mesh's status flags.
class Repairs {
 public:
  using EdgeHandle = OpenMesh::EdgeHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using VertexHandle = OpenMesh::VertexHandle;

  // `curve`: the mesh's e:curve property; `length`: the target edge length L.
  Repairs(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve, const AabbTree& surface,
          InputOrientation& orientation, const CurveProjector& curves, const LocalOptions& options,
          double length, LocalReport& report);
  Repairs(const Repairs&) = delete;
  Repairs& operator=(const Repairs&) = delete;

  // Margins of face f against the current bound (each < 0 when broken).
  Margins face_margins(FaceHandle f) const {
    HalfedgeHandle h = mesh_.halfedge_handle(f);
    const VertexHandle a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
    const VertexHandle c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
    const bool boundary = mesh_.is_boundary(a) || mesh_.is_boundary(b) || mesh_.is_boundary(c);
    return margins(point(a), point(b), point(c), boundary ? lo_boundary_ : lo_);
  }

  // Margin of face f against the current bound: < 0 means outside it.
  double face_margin(FaceHandle f) const { return face_margins(f).both(); }

  // Whether f has an angle over θmax - m.
  bool is_obtuse_face(FaceHandle f) const;

  // f's halfedge on its longest edge (the one opposite its largest angle).
  HalfedgeHandle longest_halfedge(FaceHandle f) const;

  // Whether f's corner at a fixed vertex lies between two of its own
  // feature edges (not both boundary edges) at an angle below θmin (or the
  // boundary bound, at the boundary): no repair around it can lift that
  // angle while the features stay.
  bool hopeless(FaceHandle f) const;

  // Whether boundary vertex v has too few faces for its angle: their corners
  // at v sum to more than θmax - m each (two faces on a straight stretch of
  // boundary share 180°), so one of them stays obtuse wherever v and its ring
  // move along the boundary.
  bool short_of_faces(VertexHandle v) const;

  // Seed 000's order for one bad face: cheap flips and moves first, then the
  // split (obtuse) or collapse (small angle); in a deep round, first move the
  // vertices around the face to make room. A `stuck` face (bad for rounds
  // without change) gets relaxed splits only in deep rounds.
  void repair(FaceHandle f, bool deep, bool stuck);

  // Gives the vertex at obtuse face f's largest angle, a boundary vertex short
  // of faces, another edge whatever that costs its region (the driver's
  // force_splits, local_remeshing.cpp), but never one further over θmax:
  // splits an interior edge opposite it in one of its other faces, with no
  // flip of an edge at it, so the new vertex joins it. Splitting f's own
  // longest edge (split_obtuse) does that too, unless that edge is on the
  // boundary (f sits in a corner of the boundary): then the new vertex is a
  // boundary vertex on a straight stretch, as short of faces as the first.
  bool split_opposite(FaceHandle f);

  // The faces the repairs rewrote (with repeats) since the caller last
  // cleared it; the driver adds the faces it changes too.
  std::vector<FaceHandle>& changed() { return changed_; }

  // Lowers θmin for faces touching the boundary to boundary_min_angle_deg
  // (+ m); false if it is that low already.
  bool relax_boundary_bound() {
    if (!(lo_boundary_ > lo_boundary_final_)) return false;
    lo_boundary_ = lo_boundary_final_;
    return true;
  }

  // After the stall: every split variant is tried, and a wider region moves
  // with a relaxed split; false if the repairs were patient already.
  bool be_patient() {
    if (patient_) return false;
    patient_ = true;
    return true;
  }

 private:
  struct SplitVariant;
  struct SplitPlan;

  const Vec3& point(VertexHandle v) const { return mesh_.point(v); }
  VertexHandle to(HalfedgeHandle h) const { return mesh_.to_vertex_handle(h); }
  VertexHandle from(HalfedgeHandle h) const { return mesh_.from_vertex_handle(h); }
  HalfedgeHandle next(HalfedgeHandle h) const { return mesh_.next_halfedge_handle(h); }
  HalfedgeHandle opp(HalfedgeHandle h) const { return mesh_.opposite_halfedge_handle(h); }

  // f(h) for the outgoing halfedges h of v, in circulator order (Outgoing).
  template <class F>
  void for_outgoing(VertexHandle v, const F& f) const {
    for (HalfedgeHandle h : Outgoing(mesh_, v)) f(h);
  }
  Margins margins(const Vec3& a, const Vec3& b, const Vec3& c, double lo) const {
    return star_.margins(a, b, c, lo);
  }
  double margin(const Vec3& a, const Vec3& b, const Vec3& c, double lo) const {
    return margins(a, b, c, lo).both();
  }
  double face_lo(bool boundary) const { return boundary ? lo_boundary_ : lo_; }
  static Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a) % (c - a); }
  Vec3 face_normal(FaceHandle f) const {
    const HalfedgeHandle h = mesh_.halfedge_handle(f);
    return face_normal(point(from(h)), point(to(h)), point(to(next(h))));
  }
  static Vec3 unit(const Vec3& v) {
    const double n = v.norm();
    return n > 0 ? v / n : v;
  }
  void add_face_score(FaceHandle f, Score& s) const { s.add(face_margins(f)); }

  // The fan of a repair (star_), and the faces a repair changed.
  Vec3 reference_normal(FaceHandle f);
  void add_star_face(HalfedgeHandle g, bool centre_on_boundary);
  Site site_of(VertexHandle v, const VertexClass& k) const;
  void note_changed(VertexHandle v);
  Score score_around(const std::vector<VertexHandle>& vs);

  // Moves and flips.
  bool relocate(VertexHandle v, bool smoothing = false);
  bool flip_geometry_ok(EdgeHandle e) const;
  bool flip_relaxed(EdgeHandle e);
  bool flip_if_better(EdgeHandle e);

  // Splits: enumeration (plan_split, enumerate_split_variants, place_quick),
  // placement (place_split), commit (commit_split; with the region relaxed,
  // split_relaxed, relax_split and split_region; apply_split, undo_split).
  bool split_obtuse(FaceHandle f, bool relax = true);
  bool split_edge(HalfedgeHandle h, bool relax, VertexHandle keep = VertexHandle(),
                  bool force = false);
  SplitPlan plan_split(HalfedgeHandle h, VertexHandle keep) const;
  void enumerate_split_variants(SplitPlan& p);
  bool place_split(const SplitPlan& p, unsigned& best_mask, Vec3& best_x);
  bool commit_split(const SplitPlan& p, unsigned mask, const Vec3& x);
  bool split_relaxed(SplitPlan& p, bool force);
  bool relax_split(const SplitPlan& p, unsigned mask, bool force);
  void split_region(const SplitPlan& p, unsigned mask);
  VertexHandle apply_split(const SplitPlan& p, unsigned mask, const Vec3& x);
  void undo_split(VertexHandle v);
  void place_quick(const Site& site, const Vec3& start, Score& s) const;
  void build_split_star(const SplitPlan& p, unsigned mask);

  // Collapses.
  bool collapse_small(FaceHandle f);
  bool try_collapse(HalfedgeHandle h);

  TriMesh& mesh_;
  ConstrainedMesh cm_;
  InputOrientation& orientation_;
  const double length_, hi2_;
  const double lo_, hi_, lo_boundary_final_;
  double lo_boundary_;
  LocalReport& report_;
  Star star_;
  std::vector<FaceHandle> old_faces_, changed_, faces_;
  std::vector<VertexHandle> neighbours_, region_;
  std::vector<EdgeHandle> flipped_;
  std::vector<HalfedgeHandle> outgoing_;
  std::vector<std::pair<VertexHandle, VertexHandle>> opposite_;
  std::vector<std::pair<VertexHandle, Vec3>> journal_;
  bool is_journaling_ = false;
  bool patient_ = false;  // after the stall: every split variant, a wider region
  VertexHandle split_new_end_;
};

}  // namespace nonobtuse::local
