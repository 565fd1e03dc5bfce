// Obtuse triangle elimination by local operations, after "Obtuse Triangle
// Elimination for Isotropic Remeshing" (seed 000: split the longest edge of
// obtuse faces and flip to raise the new vertex's valence, collapse the edge
// opposite small angles, valence flips and smoothing, in batches, until every
// angle is inside (θmin, θmax)), with vertex placement inside the feasible
// region of "Guaranteed nonobtuse remeshing" (seed 002): a vertex goes where
// the worst angle of its star is best, not to the one-ring centroid.
//
// Why every repair is judged on the patch it rewrites, before it is applied:
// a split or a collapse near faces that are already inside the bound easily
// pushes one of them out, and the loop then chases its own tail. Accepting a
// repair only if the worst margin of the patch does not get worse (and the
// patch improves) makes the number of bad faces, weighted by how bad they are,
// fall monotonically, so the rounds converge or stall, never cycle.
//
// Why the split is evaluated together with its flips: splitting an edge on
// flat ground makes a valence-4 vertex whose two angles on each side sum to
// 180°, so one of them is >= 90° whatever the position; only with one flip on
// each side (valence 5 or 6) can the new vertex have all corners acute.
//
// Why positions are judged by angle margin in radians and accepted with a
// small epsilon: the loop must make finite progress per accepted repair, or
// a vertex could creep by 1e-15 per round until the round budget runs out.
#include "remesh/local_remeshing.h"

#include "geometry/aabb_tree.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"
#include "remesh/local/input_orientation.h"
#include "remesh/local/star_placement.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace nonobtuse {
namespace {

using local::better;
using local::InputOrientation;
using local::kProgress;
using local::Score;
using local::Site;
using local::Star;
using local::StarFace;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Largest distance, in target lengths, between the two diagonals of a flip
// (the height of their tetrahedron): flipping across a bend cuts the shape.
constexpr double kMaxFlipError = 0.1;
// Seed 000 processes obtuse faces in batches of k; a round takes every bad
// face once, and this many rounds with nothing accepted end the repairs.
constexpr int kStallRounds = 2;
// Radians (~0.06°): the least a round must take off the bad faces' total
// deficit (when their number does not fall) to count as progress.
constexpr double kRoundProgress = 1e-3;
// Rounds a bad face may stay as it is before its relaxed splits wait for
// the deep rounds.
constexpr int kStuckRounds = 3;
// Split variants (which ring edges to flip) tried with their neighbours moving.
constexpr int kSplitVariants = 3;
// Sweeps over a split's new vertex and its ring.
constexpr int kRelaxSweeps = 3;
// Radius, in target lengths, of the input's orientation around a point
// (InputOrientation): what a face folded over is compared with.
constexpr double kOrientationRadius = 0.5;

inline double sqr(double x) {
  return x * x;
}

// A bad face as seen at the start of a round: how many rounds in a row it
// has been bad with these vertices and no better than `margin`.
struct StuckFace {
  std::array<int, 3> key;
  double margin;
  int rounds;
};

inline bool by_key(const StuckFace& x, const StuckFace& y) {
  return x.key < y.key;
}

class Repairer {
 public:
  Repairer(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve, const AabbTree& surface,
           InputOrientation& orientation, const CurveProjector& curves, const LocalOptions& options,
           double length, LocalReport& report)
      : mesh_(mesh),
        cm_(mesh, curve),
        surface_(surface),
        orientation_(orientation),
        curves_(curves),
        length_(length),
        hi2_(sqr(4.0 / 3.0 * length)),
        lo_((options.angles.min_angle_deg + options.angle_margin_deg) * kDegToRad),
        hi_((options.angles.max_angle_deg - options.angle_margin_deg) * kDegToRad),
        lo_boundary_final_((std::min(options.boundary_min_angle_deg, options.angles.min_angle_deg) +
                            options.angle_margin_deg) *
                           kDegToRad),
        lo_boundary_(lo_),
        report_(report),
        star_(mesh, surface, curves, length, hi_) {
    mesh_.request_vertex_status();
    mesh_.request_edge_status();
    mesh_.request_halfedge_status();
    mesh_.request_face_status();
  }

  // Margin of face f against the current bound: < 0 means outside it.
  double face_margin(FaceHandle f) const {
    HalfedgeHandle h = mesh_.halfedge_handle(f);
    const VertexHandle a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
    const VertexHandle c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
    const bool boundary = mesh_.is_boundary(a) || mesh_.is_boundary(b) || mesh_.is_boundary(c);
    return margin(point(a), point(b), point(c), boundary ? lo_boundary_ : lo_);
  }

  // Runs the repair rounds; returns false if stopped by `keep_going`.
  template <class KeepGoing>
  void run(int max_rounds, const KeepGoing& keep_going) {
    candidates_.clear();
    for (auto f : mesh_.faces()) candidates_.push_back(f);
    // Without a boundary the boundary bound is never looked at: relaxing it
    // at the first stall would only cost that stall's rounds.
    bool has_boundary = false;
    for (auto h : mesh_.halfedges()) {
      if (mesh_.is_boundary(h)) {
        has_boundary = true;
        break;
      }
    }
    if (!has_boundary) lo_boundary_ = lo_boundary_final_;
    int quiet_rounds = 0;
    size_t best_count = std::numeric_limits<size_t>::max();
    double best_deficit = -kInf;
    for (int round = 0; round < max_rounds; ++round) {
      collect_bad();
      if (round == 0) report_.bad_initial = bad_.size();
      if (bad_.empty()) return;
      triage_stuck();
      // Progress is judged on the whole set of bad faces: fewer of them, or
      // less deficit in total. Single repairs always improve their patch, but
      // by so little, near a face nothing can fix, that the rounds would
      // otherwise run to the budget.
      if (bad_.size() < best_count || deficit_ > best_deficit + kRoundProgress) {
        best_count = std::min(best_count, bad_.size());
        best_deficit = std::max(best_deficit, deficit_);
        quiet_rounds = 0;
      } else if (++quiet_rounds > kStallRounds) {
        // Once θmin stalls next to the boundary, accept the boundary bound
        // there and go on with what is left.
        if (lo_boundary_ > lo_boundary_final_) {
          lo_boundary_ = lo_boundary_final_;
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
          collect_bad();
        } else if (release_features(false) > 0 || release_features(true) > 0) {
          // A feature corner sharper than θmin (two feature lines meeting at
          // 20°, or scan noise) cannot be triangulated within the bound along
          // its lines: let the feature go where a face is stuck, its own
          // feature edges first, then those around its vertices.
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
          collect_bad();
        } else if (!patient_) {
          // The last few faces may only need a wider relaxation than the
          // rounds could afford on every bad face: give them that.
          patient_ = true;
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
        } else if (!forced_ && force_splits() > 0) {
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
          collect_bad();  // with the faces the splits made
        } else {
          keep_better_of_snapshot();
          report_.stalled = true;
          return;
        }
        if (bad_.empty()) return;
      }
      if (!keep_going(round, bad_.size())) {
        keep_better_of_snapshot();
        report_.out_of_budget = true;
        return;
      }
      report_.rounds = round + 1;
      changed_.clear();
      const bool deep = quiet_rounds > 0;
      for (FaceHandle f : bad_) {
        if (mesh_.status(f).deleted() || face_margin(f) >= 0) continue;
        repair(f, deep);
      }
      // Still-bad faces, plus every face a repair rewrote, are the next
      // round's candidates: a face no repair touched cannot have changed.
      candidates_ = bad_;
      candidates_.insert(candidates_.end(), changed_.begin(), changed_.end());
    }
    collect_bad();
    keep_better_of_snapshot();
    if (!bad_.empty()) report_.out_of_budget = true;
  }

 private:
  // Drops the feature (not boundary) edges of the bad faces, or with
  // `around`, every feature edge at their vertices; returns how many.
  size_t release_features(bool around) {
    size_t released = 0;
    auto release = [&](HalfedgeHandle g) {
      const EdgeHandle e = mesh_.edge_handle(g);
      if (cm_.curve(e) == kNoCurve || mesh_.is_boundary(e)) return;
      cm_.set_curve(e, kNoCurve);
      ++released;
      if (!mesh_.is_boundary(g)) changed_.push_back(mesh_.face_handle(g));
      if (!mesh_.is_boundary(opp(g))) changed_.push_back(mesh_.face_handle(opp(g)));
    };
    for (FaceHandle f : bad_) {
      HalfedgeHandle h = mesh_.halfedge_handle(f);
      for (int i = 0; i < 3; ++i, h = next(h)) {
        if (around) {
          for_outgoing(from(h), release);
        } else {
          release(h);
        }
      }
    }
    report_.released_feature_edges += released;
    candidates_.insert(candidates_.end(), changed_.begin(), changed_.end());
    return released;
  }

  // A face whose corner at a fixed vertex lies between two of its own
  // feature edges, at an angle below θmin, stays below it whatever is split,
  // flipped or moved around it: the vertex stays and the lines keep their
  // directions. Only releasing the face's feature edges can fix it, which the
  // stall would do anyway, but only after every round until then has spent
  // its costliest repairs (splits relaxed with their neighbours) on it.
  //
  // A bad face that keeps its vertices and its margin round after round (e.g.
  // a free vertex facing a chain of short feature edges between corners) is
  // not provably stuck, so it waits for the stall as before, but after
  // kStuckRounds such rounds it gets the relaxed splits only in the deep
  // rounds: they are nearly all the repair time, and spent on it in vain.
  void triage_stuck() {
    size_t released = 0;
    stuck_next_.clear();
    for (FaceHandle f : bad_) {
      const bool release = hopeless(f);
      if (!release) {
        const StuckFace now{face_key(f), face_margin(f), 1};
        const auto it = std::lower_bound(stuck_.begin(), stuck_.end(), now, by_key);
        StuckFace next = now;
        if (it != stuck_.end() && it->key == now.key && now.margin < it->margin + kProgress) {
          next.rounds = it->rounds + 1;
          next.margin = std::max(now.margin, it->margin);
        }
        stuck_next_.push_back(next);
      }
      if (!release) continue;
      HalfedgeHandle h = mesh_.halfedge_handle(f);
      for (int i = 0; i < 3; ++i, h = next(h)) {
        const EdgeHandle e = mesh_.edge_handle(h);
        if (cm_.curve(e) == kNoCurve || mesh_.is_boundary(e)) continue;
        cm_.set_curve(e, kNoCurve);
        ++released;
      }
    }
    std::sort(stuck_next_.begin(), stuck_next_.end(), by_key);
    stuck_.swap(stuck_next_);
    report_.released_feature_edges += released;
  }

  bool is_stuck(FaceHandle f) const {
    const StuckFace key{face_key(f), 0, 0};
    const auto it = std::lower_bound(stuck_.begin(), stuck_.end(), key, by_key);
    return it != stuck_.end() && it->key == key.key && it->rounds >= kStuckRounds;
  }

  // A face by its vertices, which outlive the face handles that splits
  // undone and collapses recycle.
  std::array<int, 3> face_key(FaceHandle f) const {
    HalfedgeHandle h = mesh_.halfedge_handle(f);
    std::array<int, 3> k{};
    for (int i = 0; i < 3; ++i, h = next(h)) k[i] = from(h).idx();
    std::sort(k.begin(), k.end());
    return k;
  }

  bool hopeless(FaceHandle f) const {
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

  size_t accepted() const {
    return report_.flips + report_.relocations + report_.splits + report_.collapses +
           report_.smoothing_moves;
  }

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

  double margin(const Vec3& a, const Vec3& b, const Vec3& c, double lo) const {
    return local::angle_margin(a, b, c, lo, hi_);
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

  void add_face_score(FaceHandle f, Score& s) const { s.add(face_margin(f)); }

  // --- the fan of a repair and where to put its centre ----------------------

  // The orientation a face that a repair rewrites must keep: its own normal,
  // unless it is folded over, i.e. facing away from a neighbour and more than
  // 90° off the input's orientation around it (InputOrientation); then the
  // input's. A fold of the mesh (faces standing on a scan's sub-length step,
  // crumpled by the repairs into a cluster of tiny faces) could otherwise
  // never be unfolded: every move or collapse that lays its faces flat turns
  // them by more than 90°.
  Vec3 reference_normal(FaceHandle f) {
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
  void add_star_face(HalfedgeHandle g, bool centre_on_boundary) {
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

  Site site_of(VertexHandle v, const VertexClass& k) const {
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

  void note_changed(VertexHandle v) {
    for_outgoing(v, [&](HalfedgeHandle h) {
      if (!mesh_.is_boundary(h)) changed_.push_back(mesh_.face_handle(h));
    });
  }

  // --- repairs --------------------------------------------------------------

  // Moves v to the best place in its feasible region, if that improves its star.
  bool relocate(VertexHandle v, bool smoothing = false) {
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
  bool flip_geometry_ok(EdgeHandle e) const {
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
  bool flip_relaxed(EdgeHandle e) {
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
  bool flip_if_better(EdgeHandle e) {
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
    after.add(margin(pa, pd, pc, face_lo(ba || bd || bc)));
    after.add(margin(pd, pb, pc, face_lo(bd || bb || bc)));
    if (!better(after, before) || !flip_geometry_ok(e)) return false;
    mesh_.flip(e);
    changed_.push_back(mesh_.face_handle(h));
    changed_.push_back(mesh_.face_handle(o));
    ++report_.flips;
    return true;
  }

  // Splits the longest edge of obtuse face f (the edge opposite its largest
  // angle): see split_edge.
  bool split_obtuse(FaceHandle f, bool relax = true) {
    return split_edge(longest_halfedge(f), relax);
  }

  // --- splits: enumeration, placement, commit ------------------------------

  // A split variant: which ring edges to flip outwards (a bit per ring
  // halfedge), and how good a quick look at it found it.
  struct SplitVariant {
    unsigned mask;
    Score score;
  };

  // The split of one edge as it stands, and the variants to try.
  struct SplitPlan {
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

  // Splits the edge of h (a halfedge of a face f), flipping up to one edge of
  // each new face pair outwards so that the new vertex gets valence 5 or 6,
  // and places the vertex optimally; keeps the best of these variants if it
  // beats the faces it replaces, or (relax) lets the region around it move.
  // No edge at `keep` is flipped (the split is there to give it an edge).
  // With `force`, the first relaxed variant is kept whatever its score.
  bool split_edge(HalfedgeHandle h, bool relax, VertexHandle keep = VertexHandle(),
                  bool force = false) {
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
  SplitPlan plan_split(HalfedgeHandle h, VertexHandle keep) const {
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
  void enumerate_split_variants(SplitPlan& p) {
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
  bool place_split(const SplitPlan& p, unsigned& best_mask, Vec3& best_x) {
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
  bool commit_split(const SplitPlan& p, unsigned mask, const Vec3& x) {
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
  bool split_relaxed(SplitPlan& p, bool force) {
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
  bool relax_split(const SplitPlan& p, unsigned mask, bool force) {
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
    if (force || better(region_after, region_before)) {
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
  void split_region(const SplitPlan& p, unsigned mask) {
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
  VertexHandle apply_split(const SplitPlan& p, unsigned mask, const Vec3& x) {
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
  void undo_split(VertexHandle v) {
    for (auto it = journal_.rbegin(); it != journal_.rend(); ++it) {
      mesh_.set_point(it->first, it->second);
    }
    for (auto it = flipped_.rbegin(); it != flipped_.rend(); ++it) mesh_.flip(*it);
    mesh_.collapse(mesh_.find_halfedge(v, split_new_end_));
  }

  Score score_around(const std::vector<VertexHandle>& vs) {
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
  void place_quick(const Site& site, const Vec3& start, Score& s) const {
    s = star_.evaluate(start);
    Score t = s;
    star_.start_point(site, start, 0, t);
    if (better(t, s)) s = t;
  }

  // star_: the fan around the new vertex of variant `mask`.
  void build_split_star(const SplitPlan& p, unsigned mask) {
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

  HalfedgeHandle longest_halfedge(FaceHandle f) const {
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

  // Collapses an edge of face f (shortest first) into one optimally placed
  // vertex, if that beats the faces of both ends.
  bool collapse_small(FaceHandle f) {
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

  bool try_collapse(HalfedgeHandle h) {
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

  // Seed 000's order for one bad face: cheap flips and moves first, then the
  // split (obtuse) or collapse (small angle); in a deep round, first move the
  // vertices around the face to make room.
  void repair(FaceHandle f, bool deep) {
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
    const bool relax = deep || !is_stuck(f);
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

  // Whether boundary vertex v has too few faces for its angle: their corners
  // at v sum to more than θmax - m each (two faces on a straight stretch of
  // boundary share 180°), so one of them stays obtuse wherever v and its ring
  // move along the boundary.
  bool short_of_faces(VertexHandle v) const {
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

  // Gives the vertex at obtuse face f's largest angle, a boundary vertex short
  // of faces, another edge whatever that costs its region (see force_splits):
  // splits an interior edge opposite it in one of its other faces, with no
  // flip of an edge at it, so the new vertex joins it. Splitting f's own
  // longest edge (split_obtuse) does that too, unless that edge is on the
  // boundary (f sits in a corner of the boundary): then the new vertex is a
  // boundary vertex on a straight stretch, as short of faces as the first.
  bool split_opposite(FaceHandle f) {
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

  // The last resort, once everything else stalled, for boundary vertices short
  // of faces at a bad face's largest angle (e.g. the bunny's base: a corner
  // of 23.6° at the tip of a tongue 0.25 L long between two slits; the
  // boundary vertex between it and the slit's end has two faces on a
  // straight stretch, and one of them at 90.006°). Each needs another edge,
  // and no split that gives it one makes its region better at once: the new
  // faces are all smaller than their neighbours and need rounds of repairs
  // of their own. So these splits are made whatever they cost, and the
  // rounds go on from there; the mesh as it was is kept aside, and comes
  // back if the rounds end with more bad faces (or as many, and no less
  // deficit). Once per run, so the rounds still end.
  size_t force_splits() {
    forced_ = true;
    size_t n = 0;
    for (FaceHandle f : bad_) {
      if (mesh_.status(f).deleted() || face_margin(f) >= 0 || !is_obtuse_face(f)) continue;
      if (!short_of_faces(to(next(longest_halfedge(f))))) continue;
      if (n == 0) {
        snapshot_ = mesh_;
        snapshot_report_ = report_;
        snapshot_bad_ = bad_;
        snapshot_deficit_ = deficit_;
        has_snapshot_ = true;
      }
      if (split_opposite(f)) ++n;
    }
    candidates_ = bad_;
    candidates_.insert(candidates_.end(), changed_.begin(), changed_.end());
    return n;
  }

  // After force_splits: the mesh before it, unless the rounds since did better.
  void keep_better_of_snapshot() {
    if (!has_snapshot_) return;
    has_snapshot_ = false;
    if (bad_.size() < snapshot_bad_.size() ||
        (bad_.size() == snapshot_bad_.size() && deficit_ > snapshot_deficit_ + kRoundProgress)) {
      snapshot_ = TriMesh();
      return;
    }
    mesh_ = std::move(snapshot_);
    snapshot_ = TriMesh();
    const size_t attempts = report_.attempts;
    const int rounds = report_.rounds;
    report_ = snapshot_report_;
    report_.attempts = attempts;
    report_.rounds = rounds;
    bad_ = snapshot_bad_;
    deficit_ = snapshot_deficit_;
  }

  bool is_obtuse_face(FaceHandle f) const {
    const HalfedgeHandle h = mesh_.halfedge_handle(f);
    const Vec3 &a = point(from(h)), &b = point(to(h)), &c = point(to(next(h)));
    return margin(a, b, c, -kInf) < 0;
  }

  void collect_bad() {
    std::sort(candidates_.begin(), candidates_.end());
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
    bad_.clear();
    deficit_ = 0;
    for (FaceHandle f : candidates_) {
      if (mesh_.status(f).deleted()) continue;
      const double m = face_margin(f);
      if (m < 0) {
        bad_.push_back(f);
        deficit_ += m;
      }
    }
  }

  TriMesh& mesh_;
  ConstrainedMesh cm_;
  const AabbTree& surface_;
  InputOrientation& orientation_;
  const CurveProjector& curves_;
  const double length_, hi2_;
  const double lo_, hi_, lo_boundary_final_;
  double lo_boundary_;
  LocalReport& report_;
  Star star_;
  std::vector<FaceHandle> old_faces_, candidates_, bad_, changed_, faces_;
  std::vector<VertexHandle> neighbours_, region_;
  std::vector<EdgeHandle> flipped_;
  std::vector<HalfedgeHandle> outgoing_;
  std::vector<std::pair<VertexHandle, VertexHandle>> opposite_;
  std::vector<StuckFace> stuck_, stuck_next_;  // sorted by key
  std::vector<std::pair<VertexHandle, Vec3>> journal_;
  bool is_journaling_ = false;
  bool forced_ = false, has_snapshot_ = false;  // force_splits ran; its snapshot is kept
  TriMesh snapshot_;
  LocalReport snapshot_report_;
  std::vector<FaceHandle> snapshot_bad_;
  double snapshot_deficit_ = 0;
  bool patient_ = false;  // after the stall: every split variant, a wider region
  double deficit_ = 0;    // sum of the bad faces' margins, from collect_bad
  VertexHandle split_new_end_;
};

void validate(const LocalOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("local remeshing: ") + what);
  };
  require(std::isfinite(o.target_edge_length) && o.target_edge_length >= 0 &&
              (o.keep_size || o.target_edge_length > 0),
          "target edge length must be a finite number > 0");
  validate(o.angles);
  require(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180,
          "feature angle must be in [0, 180] degrees");
  require(o.isotropic_iterations >= 0, "isotropic iterations must be >= 0");
  require(o.max_rounds >= 0, "rounds must be >= 0");
  require(o.max_attempts_per_face > 0, "repair attempts per face must be > 0");
  require(o.angle_margin_deg >= 0 && o.angle_margin_deg <= 1,
          "angle margin must be in [0, 1] degrees");
  require(o.boundary_min_angle_deg >= 0 && o.boundary_min_angle_deg <= 60,
          "boundary min angle must be in [0, 60] degrees");
}

double mean_edge_length(const TriMesh& mesh) {
  double sum = 0;
  size_t n = 0;
  for (auto e : mesh.edges()) {
    const HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    sum += (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).norm();
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0;
}

double angle_deg(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 a = q - p, b = r - p;
  return std::atan2((a % b).norm(), a | b) / kDegToRad;
}

// Final counts against the working bound, per face.
void count_left(const TriMesh& mesh, const LocalOptions& o, LocalReport& r) {
  const double lo = o.angles.min_angle_deg + o.angle_margin_deg;
  const double hi = o.angles.max_angle_deg - o.angle_margin_deg;
  const double lo_b =
      std::min(o.boundary_min_angle_deg, o.angles.min_angle_deg) + o.angle_margin_deg;
  r.obtuse_left = r.below_min_left = r.boundary_below_min = r.below_boundary_min = 0;
  r.min_angle_deg = 180;
  r.max_angle_deg = 0;
  for (auto f : mesh.faces()) {
    const auto h = mesh.halfedge_handle(f);
    const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
    const auto c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
    const Vec3 &pa = mesh.point(a), &pb = mesh.point(b), &pc = mesh.point(c);
    const double A = angle_deg(pa, pb, pc), B = angle_deg(pb, pc, pa), C = angle_deg(pc, pa, pb);
    const double mn = std::min({A, B, C}), mx = std::max({A, B, C});
    r.min_angle_deg = std::min(r.min_angle_deg, mn);
    r.max_angle_deg = std::max(r.max_angle_deg, mx);
    if (mx > hi) ++r.obtuse_left;
    if (mn < lo) {
      ++r.below_min_left;
      if (mesh.is_boundary(a) || mesh.is_boundary(b) || mesh.is_boundary(c)) {
        ++r.boundary_below_min;
        if (mn < lo_b) ++r.below_boundary_min;
      }
    }
  }
  if (mesh.n_faces() == 0) r.min_angle_deg = r.max_angle_deg = 0;
  r.bound_met =
      r.obtuse_left == 0 && r.below_min_left == r.boundary_below_min && r.below_boundary_min == 0;
}

}  // namespace

TriangleMesh remesh_local(const TriangleMesh& input, const LocalOptions& options,
                          const StopToken& stop, LocalReport* report) {
  validate(options);
  LocalReport local;
  LocalReport& r = report ? *report : local;
  r = {};
  if (input.triangles.empty()) return {};

  ConversionReport conversion;
  TriMesh mesh = to_openmesh(input, &conversion);
  append_warnings(conversion, r.warnings);
  if (mesh.n_faces() == 0) return {};

  double length = options.target_edge_length;
  if (length == 0) length = mean_edge_length(mesh);
  if (!(length > 0)) return from_openmesh(mesh);  // every edge has zero length

  const double area = [&] {
    double sum = 0;
    for (const Triangle& t : input.triangles) {
      const Vec3& a = input.positions[t[0]];
      sum += 0.5 * ((input.positions[t[1]] - a) % (input.positions[t[2]] - a)).norm();
    }
    return sum;
  }();
  if (area / (std::sqrt(3.0) / 4.0 * length * length) > kMaxPredictedFaces) {
    std::ostringstream m;
    m << "local remeshing: target edge length " << length << " would make more than "
      << static_cast<uint64_t>(kMaxPredictedFaces) << " faces";
    throw std::invalid_argument(m.str());
  }

  const FeatureSet features = detect_features(
      mesh, {.feature_angle_deg = options.feature_angle_deg, .min_curve_length = length});
  const CurveProjector curves(mesh, features);
  const AabbTree surface(input);
  const auto curve = start_remeshing(mesh, features, length,
                                     !options.keep_size && options.isotropic_iterations > 0);

  if (!options.keep_size && options.isotropic_iterations > 0) {
    const IsotropicOptions iso{.target_edge_length = length,
                               .iterations = options.isotropic_iterations,
                               .feature_angle_deg = options.feature_angle_deg};
    r.isotropic.feature_edges = features.feature_edges;
    r.isotropic.pruned_feature_edges = features.pruned_edges;
    r.isotropic.boundary_edges = features.boundary_edges;
    r.isotropic.corners = features.corners;
    remesh_isotropic_in_place(mesh, curve, surface, curves, iso, stop.part(0, 0.5), r.isotropic);
  }

  stop.checkpoint(0.5, "local");
  const double attempt_budget =
      std::max(50000.0, options.max_attempts_per_face * static_cast<double>(mesh.n_faces()));
  InputOrientation orientation(input, surface, kOrientationRadius * length);
  Repairer repairer(mesh, curve, surface, orientation, curves, options, length, r);
  repairer.run(options.max_rounds, [&](int round, size_t bad) {
    // Bad faces fall roughly geometrically; report rounds on a saturating scale.
    stop.checkpoint(0.5 + 0.5 * (1.0 - 1.0 / (1.0 + 0.1 * round)), "local");
    (void)bad;
    if (r.attempts > attempt_budget) return false;
    return !stop.expired();
  });
  count_left(mesh, options, r);
  if (!r.bound_met) {
    std::ostringstream w;
    w << "angle bound not met: " << r.obtuse_left << " faces over "
      << options.angles.max_angle_deg - options.angle_margin_deg << "°, " << r.below_min_left
      << " below " << options.angles.min_angle_deg + options.angle_margin_deg << "° ("
      << r.boundary_below_min << " touching the boundary, " << r.below_boundary_min
      << " of them below " << options.boundary_min_angle_deg << "°) after " << r.rounds << " rounds"
      << (r.out_of_budget ? " (budget ran out)"
          : r.stalled     ? " (stalled)"
                          : "");
    r.warnings.push_back(w.str());
  } else if (r.boundary_below_min > 0) {
    std::ostringstream w;
    w << r.boundary_below_min << " faces touching the boundary have an angle below "
      << options.angles.min_angle_deg << "° (all >= " << options.boundary_min_angle_deg << "°)";
    r.warnings.push_back(w.str());
  }
  return from_openmesh(mesh);
}

std::ostream& operator<<(std::ostream& os, const LocalReport& r) {
  os << r.isotropic << "; local: " << r.rounds << " rounds, " << r.bad_initial
     << " bad faces at start, " << r.flips << " flips, " << r.relocations << " relocations, "
     << r.smoothing_moves << " smoothing moves, " << r.splits << " splits, " << r.collapses
     << " collapses (" << r.attempts << " evaluated); left: " << r.obtuse_left << " obtuse, "
     << r.below_min_left << " below min (" << r.boundary_below_min << " at the boundary, "
     << r.below_boundary_min << " below the boundary bound); angles [" << r.min_angle_deg << "°, "
     << r.max_angle_deg << "°]" << (r.stalled ? ", stalled" : "")
     << (r.out_of_budget ? ", out of budget" : "");
  for (const std::string& w : r.warnings) os << "; " << w;
  return os;
}

}  // namespace nonobtuse
