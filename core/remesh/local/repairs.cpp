// The repairs of repairs.h. Why each is tried, and in which order, is
// said at the top of local_remeshing.cpp; here, why each works as it does.
#include "remesh/local/repairs.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace nonobtuse::local {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Largest distance, in target lengths, between the two diagonals of a flip
// (the height of their tetrahedron): flipping across a bend cuts the shape.
constexpr double kMaxFlipError = 0.1;
// Split variants (which ring edges to flip) tried with their neighbours moving.
constexpr int kSplitVariants = 3;
// Sweeps over a split's new vertex and its ring.
constexpr int kRelaxSweeps = 3;

inline double sqr(double x) {
  return x * x;
}

}  // namespace

Repairs::Repairs(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve, const AabbTree& surface,
                 InputOrientation& orientation, const CurveProjector& curves,
                 const LocalOptions& options, double length, LocalReport& report)
    : mesh_(mesh),
      cm_(mesh, curve),
      orientation_(orientation),
      length_(length),
      hi2_(sqr(4.0 / 3.0 * length)),
      lo_((options.angles.min_angle_deg + options.angle_margin_deg) * kDegToRad),
      hi_((options.angles.max_angle_deg - options.angle_margin_deg) * kDegToRad),
      lo_boundary_final_((std::min(options.boundary_min_angle_deg, options.angles.min_angle_deg) +
                          options.angle_margin_deg) *
                         kDegToRad),
      lo_boundary_(lo_),
      report_(report),
      star_(mesh, surface, curves, length, hi_, options.angle_margin_deg * kDegToRad,
            options.storage) {
  mesh_.request_vertex_status();
  mesh_.request_edge_status();
  mesh_.request_halfedge_status();
  mesh_.request_face_status();
}

// --- one bad face ----------------------------------------------------------

bool Repairs::is_obtuse_face(FaceHandle f) const {
  const HalfedgeHandle h = mesh_.halfedge_handle(f);
  const Vec3 &a = point(from(h)), &b = point(to(h)), &c = point(to(next(h)));
  return margin(a, b, c, -kInf) < 0;
}

OpenMesh::HalfedgeHandle Repairs::longest_halfedge(FaceHandle f) const {
  HalfedgeHandle h = mesh_.halfedge_handle(f), best = h;
  double longest = -1;
  for (int i = 0; i < 3; ++i, h = next(h)) {
    const double l = (point(to(h)) - point(from(h))).sqrnorm();
    if (l > longest) {
      longest = l;
      best = h;
    }
  }
  return best;
}

bool Repairs::hopeless(FaceHandle f) const {
  const HalfedgeHandle first = mesh_.halfedge_handle(f);
  HalfedgeHandle h = first;
  bool boundary = false;
  for (int i = 0; i < 3; ++i, h = next(h)) boundary = boundary || mesh_.is_boundary(from(h));
  const double lo = boundary ? lo_boundary_final_ : lo_;
  h = first;
  for (int i = 0; i < 3; ++i, h = next(h)) {
    const HalfedgeHandle in = mesh_.prev_halfedge_handle(h);
    if (cm_.curve_of(h) == kNoCurve || cm_.curve_of(in) == kNoCurve) continue;
    // Boundary edges are never released: nothing to gain.
    if (mesh_.is_boundary(mesh_.edge_handle(h)) && mesh_.is_boundary(mesh_.edge_handle(in))) {
      continue;
    }
    const VertexHandle v = from(h);
    if (cm_.classify(v).kind != VertexKind::kCorner) continue;
    const Vec3 u = point(to(h)) - point(v), w = point(from(in)) - point(v);
    if (std::atan2((u % w).norm(), u | w) < lo) return true;
  }
  return false;
}

bool Repairs::short_of_faces(VertexHandle v) const {
  if (!mesh_.is_boundary(v)) return false;
  double sum = 0;
  int n = 0;
  for_outgoing(v, [&](HalfedgeHandle g) {
    if (mesh_.is_boundary(g)) return;
    const Vec3 u = point(to(g)) - point(v), w = point(to(next(g))) - point(v);
    sum += std::atan2((u % w).norm(), u | w);
    ++n;
  });
  return n > 0 && sum > n * hi_;
}

void Repairs::repair(FaceHandle f, bool deep, bool stuck) {
  std::array<VertexHandle, 3> vs;
  std::array<EdgeHandle, 3> es;
  HalfedgeHandle h = mesh_.halfedge_handle(f);
  for (int i = 0; i < 3; ++i, h = next(h)) {
    vs[i] = from(h);
    es[i] = mesh_.edge_handle(h);
  }
  const bool obtuse = is_obtuse_face(f);
  if (obtuse) {
    if (flip_if_better(mesh_.edge_handle(longest_halfedge(f)))) return;
  } else {
    for (EdgeHandle e : es) {
      if (flip_if_better(e)) return;
    }
  }
  if (deep) {
    // Neighbours of the face's vertices give way first (their stars may only
    // get better), so the face's own vertices have room to move.
    neighbours_.clear();
    for (VertexHandle v : vs) {
      for_outgoing(v, [&](HalfedgeHandle g) { neighbours_.push_back(to(g)); });
    }
    std::sort(neighbours_.begin(), neighbours_.end());
    neighbours_.erase(std::unique(neighbours_.begin(), neighbours_.end()), neighbours_.end());
    for (VertexHandle n : neighbours_) {
      if (n != vs[0] && n != vs[1] && n != vs[2]) relocate(n, true);
    }
  }
  bool moved = false;
  for (VertexHandle v : vs) {
    if (mesh_.status(f).deleted()) return;
    if (relocate(v)) moved = true;
    if (face_margin(f) >= 0) return;
  }
  if (moved && !deep) return;
  const bool relax = deep || !stuck;
  if (obtuse) {
    if (split_obtuse(f, relax) || !patient_ || mesh_.status(f).deleted()) return;
    // A boundary vertex with two faces on a straight stretch of boundary has
    // one of them >= 90° wherever it moves, and a split next to it only
    // moves the problem to the new vertex: remove it instead.
    const VertexHandle apex = to(next(longest_halfedge(f)));
    outgoing_.clear();
    for_outgoing(apex, [&](HalfedgeHandle g) { outgoing_.push_back(g); });
    for (HalfedgeHandle g : outgoing_) {
      if (try_collapse(g)) return;
    }
    for (EdgeHandle e : es) {
      if (flip_relaxed(e)) return;
    }
  } else if (!collapse_small(f)) {
    // A small angle in a face that is also nearly obtuse can still go by
    // splitting the long edge.
    split_obtuse(f, relax);
  }
}

bool Repairs::split_opposite(FaceHandle f) {
  const HalfedgeHandle longest = longest_halfedge(f);
  const VertexHandle apex = to(next(longest));
  // By their ends: a split undone rebuilds the faces, and their handles.
  opposite_.clear();
  for_outgoing(apex, [&](HalfedgeHandle g) {
    if (mesh_.is_boundary(g)) return;
    const HalfedgeHandle o = next(g);
    if (o == longest || mesh_.is_boundary(mesh_.edge_handle(o))) return;
    opposite_.emplace_back(from(o), to(o));
  });
  for (const auto& [x, y] : opposite_) {
    const HalfedgeHandle o = mesh_.find_halfedge(x, y);
    if (o.is_valid() && !mesh_.is_boundary(o) && split_edge(o, true, apex, true)) return true;
  }
  return false;
}

// --- the fan of a repair ---------------------------------------------------

// The orientation a face that a repair rewrites must keep: its own normal,
// unless it is folded over, i.e. facing away from a neighbour and more than
// 90° off the input's orientation around it (InputOrientation); then the
// input's. A fold of the mesh (faces standing on a scan's sub-length step,
// crumpled by the repairs into a cluster of tiny faces) could otherwise
// never be unfolded: every move or collapse that lays its faces flat turns
// them by more than 90°.
Vec3 Repairs::reference_normal(FaceHandle f) {
  const Vec3 n = face_normal(f);
  bool folded = false;
  HalfedgeHandle h = mesh_.halfedge_handle(f);
  for (int i = 0; i < 3 && !folded; ++i, h = next(h)) {
    const HalfedgeHandle o = opp(h);
    if (!mesh_.is_boundary(o) && (face_normal(mesh_.face_handle(o)) | n) <= 0) folded = true;
  }
  const Vec3 own = unit(n);
  if (!folded) return own;
  h = mesh_.halfedge_handle(f);
  const Vec3 centre = (point(from(h)) + point(to(h)) + point(to(next(h)))) / 3.0;
  const Vec3 input = orientation_.normal_near(centre);
  return (own | input) > 0 || input.sqrnorm() == 0 ? own : input;
}

// Adds the fan face on ring halfedge g (b -> c), which today belongs to one
// of the faces the repair replaces.
void Repairs::add_star_face(HalfedgeHandle g, bool centre_on_boundary) {
  StarFace s;
  const VertexHandle vb = from(g), vc = to(g);
  s.b = point(vb);
  s.c = point(vc);
  s.ref = reference_normal(mesh_.face_handle(g));
  const HalfedgeHandle o = opp(g);
  s.has_outer = false;
  if (!mesh_.is_boundary(o) && cm_.curve_of(g) == kNoCurve) {
    s.outer = face_normal(mesh_.face_handle(o));
    s.has_outer = (s.outer | s.ref) > 0;
  }
  s.lo = face_lo(centre_on_boundary || mesh_.is_boundary(vb) || mesh_.is_boundary(vc));
  star_.add(s);
}

Site Repairs::site_of(VertexHandle v, const VertexClass& k) const {
  Site s;
  s.kind = k.kind;
  s.curve = k.curve;
  Vec3 n(0, 0, 0);
  Vec3 ends[2];
  int count = 0;
  for_outgoing(v, [&](HalfedgeHandle h) {
    if (!mesh_.is_boundary(h)) n += face_normal(mesh_.face_handle(h));
    if (cm_.curve_of(h) != kNoCurve && count < 2) ends[count++] = point(to(h));
  });
  s.normal = unit(n);
  if (k.kind == VertexKind::kCurve && count == 2) s.tangent = unit(ends[1] - ends[0]);
  return s;
}

void Repairs::note_changed(VertexHandle v) {
  for_outgoing(v, [&](HalfedgeHandle h) {
    if (!mesh_.is_boundary(h)) changed_.push_back(mesh_.face_handle(h));
  });
}

// --- moves and flips -------------------------------------------------------

// Moves v to the best place in its feasible region, if that improves its star.
bool Repairs::relocate(VertexHandle v, bool smoothing) {
  const VertexClass k = cm_.classify(v);
  if (k.kind == VertexKind::kCorner) return false;
  ++report_.attempts;
  star_.clear();
  old_faces_.clear();
  const bool on_boundary = mesh_.is_boundary(v);
  for_outgoing(v, [&](HalfedgeHandle h) {
    if (mesh_.is_boundary(h)) return;
    add_star_face(next(h), on_boundary);
    old_faces_.push_back(mesh_.face_handle(h));
  });
  const Vec3 p = point(v);
  const Score before = star_.evaluate(p);
  const Site site = site_of(v, k);
  Score at_start = before, after;
  const Vec3 start = star_.start_point(site, p, 0, at_start);
  const Vec3 x = star_.place(site, start, at_start, after);
  if (!better(after, before) || !star_.close_to_input(x, old_faces_) || !star_.covers(x, p))
    return false;
  if (is_journaling_) journal_.emplace_back(v, p);
  mesh_.set_point(v, x);
  note_changed(v);
  ++(smoothing ? report_.smoothing_moves : report_.relocations);
  return true;
}

// Whether flipping e keeps its two faces' orientation and stays within
// kMaxFlipError of the shape.
bool Repairs::flip_geometry_ok(EdgeHandle e) const {
  const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
  const Vec3 &pa = point(from(h)), &pb = point(to(h));
  const Vec3 &pc = point(to(next(h))), &pd = point(to(next(o)));
  const Vec3 n = face_normal(pa, pb, pc) + face_normal(pb, pa, pd);
  const Vec3 m0 = face_normal(pa, pd, pc), m1 = face_normal(pd, pb, pc);
  if ((m0 | n) <= 0 || (m1 | n) <= 0 || (m0 | m1) <= 0) return false;
  // Height of tetrahedron (a, b, c, d) between its diagonals: what the flip
  // takes off or adds to the shape.
  const Vec3 cross = (pb - pa) % (pd - pc);
  const double cn = cross.norm();
  return !(cn > 0 && std::abs((pc - pa) | cross) / cn > kMaxFlipError * length_);
}

// After the stall: flips e even if that makes its faces worse, lets the
// four vertices and their ring move, and keeps the result only if the
// whole region got better; otherwise undoes it exactly. E.g. a boundary
// vertex on a straight stretch, at the foot of a right triangle's altitude,
// needs a third face from across the hypotenuse's other end before any
// position of it can make both its faces acute.
bool Repairs::flip_relaxed(EdgeHandle e) {
  if (cm_.curve(e) != kNoCurve || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e)) return false;
  if (!flip_geometry_ok(e)) return false;
  ++report_.attempts;
  const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
  region_.assign({from(h), to(h), to(next(h)), to(next(o))});
  for (size_t i = 0; i < 4; ++i) {
    for_outgoing(region_[i], [&](HalfedgeHandle g) {
      if (std::find(region_.begin(), region_.end(), to(g)) == region_.end()) {
        region_.push_back(to(g));
      }
    });
  }
  const Score before = score_around(region_);
  const size_t saved_relocations = report_.relocations;
  journal_.clear();
  is_journaling_ = true;
  mesh_.flip(e);
  for (int sweep = 0; sweep < kRelaxSweeps; ++sweep) {
    for (VertexHandle r : region_) relocate(r);
  }
  is_journaling_ = false;
  report_.relocations = saved_relocations;
  for (VertexHandle r : region_) note_changed(r);
  if (better(score_around(region_), before)) {
    ++report_.flips;
    return true;
  }
  for (auto it = journal_.rbegin(); it != journal_.rend(); ++it) {
    mesh_.set_point(it->first, it->second);
  }
  mesh_.flip(e);
  return false;
}

// Flips e if the two faces' worst margin improves (Delaunay-like maximin).
bool Repairs::flip_if_better(EdgeHandle e) {
  if (cm_.curve(e) != kNoCurve || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e)) return false;
  ++report_.attempts;
  const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
  const VertexHandle a = from(h), b = to(h), c = to(next(h)), d = to(next(o));
  const Vec3 &pa = point(a), &pb = point(b), &pc = point(c), &pd = point(d);
  Score before, after;
  add_face_score(mesh_.face_handle(h), before);
  add_face_score(mesh_.face_handle(o), before);
  const bool ba = mesh_.is_boundary(a), bb = mesh_.is_boundary(b);
  const bool bc = mesh_.is_boundary(c), bd = mesh_.is_boundary(d);
  // Faces (a, b, c), (b, a, d) become (a, d, c), (d, b, c).
  after.add(margins(pa, pd, pc, face_lo(ba || bd || bc)));
  after.add(margins(pd, pb, pc, face_lo(bd || bb || bc)));
  if (!better(after, before) || !flip_geometry_ok(e)) return false;
  mesh_.flip(e);
  changed_.push_back(mesh_.face_handle(h));
  changed_.push_back(mesh_.face_handle(o));
  ++report_.flips;
  return true;
}

// --- splits: enumeration, placement, commit ------------------------------

// A split variant: which ring edges to flip outwards (a bit per ring
// halfedge), and how good a quick look at it found it.
struct Repairs::SplitVariant {
  unsigned mask;
  Score score;
};

// The split of one edge as it stands, and the variants to try.
struct Repairs::SplitPlan {
  FaceHandle f;             // the face of h
  EdgeHandle e;             // the edge to split
  HalfedgeHandle o;         // h's opposite
  bool one_side;            // e is a boundary edge: one face
  VertexHandle a, b, c, d;  // h's ends, and the faces' third vertices
  // Ring halfedges of the two (or one) faces, in order around the new vertex.
  std::array<HalfedgeHandle, 4> ring;
  int nring;
  std::array<bool, 4> expandable;         // the ring edge may be flipped outwards
  std::array<VertexHandle, 4> outer;      // the vertex across it
  bool centre_boundary;                   // the new vertex is on the boundary
  Site site;                              // where the new vertex may go
  Vec3 start;                             // the edge's midpoint, on the site
  std::array<SplitVariant, 16> variants;  // best first
  int nvariants;
};

// Splits the longest edge of obtuse face f (the edge opposite its largest
// angle): see split_edge.
bool Repairs::split_obtuse(FaceHandle f, bool relax) {
  return split_edge(longest_halfedge(f), relax);
}

// Splits the edge of h (a halfedge of a face f), flipping up to one edge of
// each new face pair outwards so that the new vertex gets valence 5 or 6,
// and places the vertex optimally; keeps the best of these variants if it
// beats the faces it replaces, or (relax) lets the region around it move.
// No edge at `keep` is flipped (the split is there to give it an edge).
// With `force`, the first relaxed variant is kept whatever its score.
bool Repairs::split_edge(HalfedgeHandle h, bool relax, VertexHandle keep, bool force) {
  SplitPlan plan = plan_split(h, keep);
  enumerate_split_variants(plan);
  if (plan.nvariants == 0) return false;
  unsigned mask = 0;
  Vec3 x;
  // The placement runs (and counts its attempts) even when forced.
  if (place_split(plan, mask, x) && !force && commit_split(plan, mask, x)) return true;
  if (!relax) return false;
  return split_relaxed(plan, force);
}

// The faces and the ring of a split of h's edge, which ring edges could be
// flipped outwards, and the new vertex's site and start; no variants yet.
Repairs::SplitPlan Repairs::plan_split(HalfedgeHandle h, VertexHandle keep) const {
  SplitPlan p;
  p.f = mesh_.face_handle(h);
  p.e = mesh_.edge_handle(h);
  const int32_t cid = cm_.curve(p.e);
  p.o = opp(h);
  p.one_side = mesh_.is_boundary(p.o);
  p.a = from(h);
  p.b = to(h);
  p.c = to(next(h));
  p.d = p.one_side ? VertexHandle() : to(next(p.o));
  p.ring = {next(h), next(next(h)), HalfedgeHandle(), HalfedgeHandle()};
  p.nring = 2;
  if (!p.one_side) {
    p.ring[2] = next(p.o);
    p.ring[3] = next(next(p.o));
    p.nring = 4;
  }
  p.expandable = {};
  for (int i = 0; i < p.nring; ++i) {
    const HalfedgeHandle g = p.ring[i];
    if (cm_.curve_of(g) != kNoCurve || mesh_.is_boundary(opp(g))) continue;
    if (from(g) == keep || to(g) == keep) continue;
    p.outer[i] = to(next(opp(g)));
    p.expandable[i] =
        p.outer[i] != p.a && p.outer[i] != p.b && p.outer[i] != p.c && p.outer[i] != p.d;
  }
  p.centre_boundary = p.one_side || (cid != kNoCurve && mesh_.is_boundary(p.e));
  p.site.kind = cid != kNoCurve ? VertexKind::kCurve : VertexKind::kFree;
  p.site.curve = cid;
  p.site.tangent = unit(point(p.b) - point(p.a));
  p.site.normal =
      unit(face_normal(p.f) + (p.one_side ? Vec3(0, 0, 0) : face_normal(mesh_.face_handle(p.o))));
  const Vec3 mid = 0.5 * (point(p.a) + point(p.b));
  p.start = star_.project(p.site, mid, mid);
  p.nvariants = 0;
  return p;
}

// Enumeration: every set of ring edges that may be flipped outwards at
// once (each expandable, no two towards the same outer vertex), scored by
// a quick look (place_quick) and sorted best first.
void Repairs::enumerate_split_variants(SplitPlan& p) {
  p.nvariants = 0;
  const unsigned full = (1u << p.nring) - 1;
  for (unsigned mask = 0; mask <= full; ++mask) {
    bool ok = true;
    for (int i = 0; i < p.nring && ok; ++i) {
      if ((mask >> i & 1) == 0) continue;
      if (!p.expandable[i]) ok = false;
      for (int j = 0; j < i && ok; ++j) {
        if ((mask >> j & 1) && p.outer[j] == p.outer[i]) ok = false;
      }
    }
    if (!ok) continue;
    build_split_star(p, mask);
    Score s;
    place_quick(p.site, p.start, s);
    p.variants[p.nvariants++] = {mask, s};
  }
  std::stable_sort(
      p.variants.begin(), p.variants.begin() + p.nvariants,
      [](const SplitVariant& x, const SplitVariant& y) { return better(x.score, y.score); });
}

// Placement: the first three variants with the new vertex placed
// optimally (pattern search); the best that beats the faces it replaces
// (the edge's and those across its flipped edges). False if none does.
bool Repairs::place_split(const SplitPlan& p, unsigned& best_mask, Vec3& best_x) {
  Score before;
  add_face_score(p.f, before);
  if (!p.one_side) add_face_score(mesh_.face_handle(p.o), before);
  Score best;
  best.valid = false;
  best_mask = 0;
  best_x = p.start;
  for (int k = 0; k < std::min(p.nvariants, 3); ++k) {
    if (!p.variants[k].score.valid) break;
    build_split_star(p, p.variants[k].mask);
    Score var_before = before;
    for (int i = 0; i < p.nring; ++i) {
      if (p.variants[k].mask >> i & 1) {
        add_face_score(mesh_.face_handle(opp(p.ring[i])), var_before);
      }
    }
    ++report_.attempts;
    Score at_start = star_.evaluate(p.start), s;
    const Vec3 from_start = star_.start_point(p.site, p.start, 0, at_start);
    const Vec3 x = star_.place(p.site, from_start, at_start, s);
    if (!better(s, var_before)) continue;
    if (!best.valid || better(s, best)) {
      best = s;
      best_mask = p.variants[k].mask;
      best_x = x;
    }
  }
  return best.valid;
}

// Commit: splits with variant `mask` at x if its faces stay close to the
// input; false (and nothing changed) otherwise.
bool Repairs::commit_split(const SplitPlan& p, unsigned mask, const Vec3& x) {
  build_split_star(p, mask);
  old_faces_.clear();
  old_faces_.push_back(p.f);
  if (!p.one_side) old_faces_.push_back(mesh_.face_handle(p.o));
  for (int i = 0; i < p.nring; ++i) {
    if (mask >> i & 1) old_faces_.push_back(mesh_.face_handle(opp(p.ring[i])));
  }
  if (!star_.close_to_input(x, old_faces_)) return false;
  const VertexHandle v = apply_split(p, mask, x);
  note_changed(v);
  ++report_.splits;
  return true;
}

// The new vertex alone cannot do it: its neighbours must give way too.
// Tries the variants in order (all of them once patient_), each committed
// with its region relaxed (relax_split) and undone unless it pays.
bool Repairs::split_relaxed(SplitPlan& p, bool force) {
  std::array<std::pair<VertexHandle, VertexHandle>, 4> ring_ends;
  for (int i = 0; i < p.nring; ++i) ring_ends[i] = {from(p.ring[i]), to(p.ring[i])};
  const int tried = patient_ ? p.nvariants : std::min(p.nvariants, kSplitVariants);
  for (int k = 0; k < tried; ++k) {
    if (!p.variants[k].score.valid) break;
    if (k > 0) {  // an undo rebuilt the faces: find the ring again
      for (int i = 0; i < p.nring; ++i) {
        p.ring[i] = mesh_.find_halfedge(ring_ends[i].first, ring_ends[i].second);
      }
    }
    if (relax_split(p, p.variants[k].mask, force)) return true;
  }
  return false;
}

// Commit with relaxation: splits with variant `mask`, lets the new vertex
// and its region move (each move improving its own star), and keeps the
// result only if the whole region got better (or `force`); otherwise
// undoes it exactly (flips are involutions, and collapsing the new vertex
// into a restores the edge).
bool Repairs::relax_split(const SplitPlan& p, unsigned mask, bool force) {
  split_region(p, mask);
  const Score region_before = score_around(region_);
  build_split_star(p, mask);
  Score at_start = star_.evaluate(p.start), s;
  const Vec3 from_start = star_.start_point(p.site, p.start, 0, at_start);
  const Vec3 x = star_.place(p.site, from_start, at_start, s);
  if (!s.valid) return false;
  ++report_.attempts;
  const size_t saved_relocations = report_.relocations;
  journal_.clear();
  is_journaling_ = true;
  const VertexHandle v = apply_split(p, mask, x);
  for (int sweep = 0; sweep < kRelaxSweeps; ++sweep) {
    relocate(v);
    for (VertexHandle r : region_) relocate(r);
  }
  relocate(v);
  is_journaling_ = false;
  region_.push_back(v);
  const Score region_after = score_around(region_);
  if ((force && no_further_over_max(region_after, region_before)) ||
      better(region_after, region_before)) {
    note_changed(v);
    for (VertexHandle r : region_) note_changed(r);
    report_.relocations = saved_relocations;
    ++report_.splits;
    ++report_.split_relaxations;
    return true;
  }
  report_.relocations = saved_relocations;
  undo_split(v);
  region_.pop_back();
  for (VertexHandle r : region_) note_changed(r);
  return false;
}

// region_: the vertices that move with a relaxed split, those of the
// edge's faces and across its flipped edges, and after the stall their
// ring too.
void Repairs::split_region(const SplitPlan& p, unsigned mask) {
  region_.assign({p.a, p.b, p.c});
  if (!p.one_side) region_.push_back(p.d);
  for (int i = 0; i < p.nring; ++i) {
    if (mask >> i & 1) region_.push_back(p.outer[i]);
  }
  if (patient_) {
    // After the stall, the region's own ring gives way too.
    const size_t inner = region_.size();
    for (size_t i = 0; i < inner; ++i) {
      for_outgoing(region_[i], [&](HalfedgeHandle g) {
        if (std::find(region_.begin(), region_.end(), to(g)) == region_.end()) {
          region_.push_back(to(g));
        }
      });
    }
  }
}

// Splits p's edge at x with the ring halfedges in `mask` flipped outwards;
// returns the new vertex. The flipped edges are remembered for undo_split.
OpenMesh::VertexHandle Repairs::apply_split(const SplitPlan& p, unsigned mask, const Vec3& x) {
  // The edges to flip are named by their vertices, which the split keeps.
  std::array<std::pair<VertexHandle, VertexHandle>, 4> pairs;
  int npairs = 0;
  for (int i = 0; i < p.nring; ++i) {
    if (mask >> i & 1) pairs[npairs++] = {from(p.ring[i]), to(p.ring[i])};
  }
  split_new_end_ = from(mesh_.halfedge_handle(p.e, 0));
  const VertexHandle v = cm_.split(p.e, x);  // a new edge joins v and split_new_end_
  flipped_.clear();
  for (int i = 0; i < npairs; ++i) {
    const HalfedgeHandle g = mesh_.find_halfedge(pairs[i].first, pairs[i].second);
    const EdgeHandle fe = mesh_.edge_handle(g);
    if (mesh_.is_flip_ok(fe)) {
      mesh_.flip(fe);
      flipped_.push_back(fe);
    }
  }
  return v;
}

// Collapsing v into the end its new edge joins removes that edge and keeps
// the split edge's handle (and curve) for the restored edge.
void Repairs::undo_split(VertexHandle v) {
  for (auto it = journal_.rbegin(); it != journal_.rend(); ++it) {
    mesh_.set_point(it->first, it->second);
  }
  for (auto it = flipped_.rbegin(); it != flipped_.rend(); ++it) mesh_.flip(*it);
  mesh_.collapse(mesh_.find_halfedge(v, split_new_end_));
}

Score Repairs::score_around(const std::vector<VertexHandle>& vs) {
  faces_.clear();
  for (VertexHandle v : vs) {
    for_outgoing(v, [&](HalfedgeHandle h) {
      if (!mesh_.is_boundary(h)) faces_.push_back(mesh_.face_handle(h));
    });
  }
  std::sort(faces_.begin(), faces_.end());
  faces_.erase(std::unique(faces_.begin(), faces_.end()), faces_.end());
  Score s;
  for (FaceHandle f : faces_) add_face_score(f, s);
  return s;
}

// A quick look at a variant: its score at the start point and a few steps.
void Repairs::place_quick(const Site& site, const Vec3& start, Score& s) const {
  s = star_.evaluate(start);
  Score t = s;
  star_.start_point(site, start, 0, t);
  if (better(t, s)) s = t;
}

// star_: the fan around the new vertex of variant `mask`.
void Repairs::build_split_star(const SplitPlan& p, unsigned mask) {
  star_.clear();
  for (int i = 0; i < p.nring; ++i) {
    if (mask >> i & 1) {
      const HalfedgeHandle o = opp(p.ring[i]);
      add_star_face(next(o), p.centre_boundary);
      add_star_face(next(next(o)), p.centre_boundary);
    } else {
      add_star_face(p.ring[i], p.centre_boundary);
    }
  }
}

// --- collapses ------------------------------------------------------------

// Collapses an edge of face f (shortest first) into one optimally placed
// vertex, if that beats the faces of both ends.
bool Repairs::collapse_small(FaceHandle f) {
  std::array<HalfedgeHandle, 3> hs;
  HalfedgeHandle h = mesh_.halfedge_handle(f);
  for (int i = 0; i < 3; ++i, h = next(h)) hs[i] = h;
  auto len = [&](HalfedgeHandle g) { return (point(to(g)) - point(from(g))).sqrnorm(); };
  std::sort(hs.begin(), hs.end(), [&](HalfedgeHandle x, HalfedgeHandle y) {
    const double lx = len(x), ly = len(y);
    return lx != ly ? lx < ly : x.idx() < y.idx();
  });
  for (HalfedgeHandle g : hs) {
    if (try_collapse(g)) return true;
  }
  return false;
}

bool Repairs::try_collapse(HalfedgeHandle h) {
  const EdgeHandle e = mesh_.edge_handle(h);
  VertexHandle v0 = from(h), v1 = to(h);
  const VertexClass k0 = cm_.classify(v0), k1 = cm_.classify(v1);
  // Remove v0 into v1 (OpenMesh's collapse(h)); prefer removing the freer end.
  if (!cm_.may_remove(k0, e)) {
    if (!cm_.may_remove(k1, e)) return false;
    h = opp(h);
    std::swap(v0, v1);
  }
  const VertexClass kept = cm_.classify(v1);
  if (!cm_.link_condition_ok(h) || !cm_.merges_ok(h)) return false;
  ++report_.attempts;
  star_.clear();
  old_faces_.clear();
  const bool centre_boundary = mesh_.is_boundary(v0) || mesh_.is_boundary(v1);
  Score before;
  for (VertexHandle w : {v0, v1}) {
    const VertexHandle other = w == v0 ? v1 : v0;
    for_outgoing(w, [&](HalfedgeHandle g) {
      if (mesh_.is_boundary(g)) return;
      const FaceHandle fg = mesh_.face_handle(g);
      const bool shared = to(g) == other || to(next(g)) == other;
      if (shared && w == v1) return;  // counted once, from v0
      old_faces_.push_back(fg);
      add_face_score(fg, before);
      if (!shared) add_star_face(next(g), centre_boundary);
    });
  }
  Site site = site_of(v1, kept);
  if (kept.kind == VertexKind::kFree) {
    Vec3 n(0, 0, 0);
    for (FaceHandle fo : old_faces_) n += face_normal(fo);
    site.normal = unit(n);
  }
  const Vec3 mid = kept.kind == VertexKind::kCorner
                       ? point(v1)
                       : star_.project(site, 0.5 * (point(v0) + point(v1)), point(v1));
  Score at_mid = star_.evaluate(mid, hi2_), at_v1 = star_.evaluate(point(v1), hi2_);
  const bool from_mid = better(at_mid, at_v1);
  Score at_start = from_mid ? at_mid : at_v1, after;
  const Vec3 start = star_.start_point(site, from_mid ? mid : point(v1), hi2_, at_start);
  const Vec3 x = star_.place(site, start, at_start, after, hi2_);
  if (!better(after, before) || !star_.close_to_input(x, old_faces_)) return false;
  if (!star_.covers(x, point(v0)) || !star_.covers(x, point(v1))) return false;
  cm_.collapse(h);
  mesh_.set_point(v1, x);
  note_changed(v1);
  ++report_.collapses;
  return true;
}

}  // namespace nonobtuse::local
