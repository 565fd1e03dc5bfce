// Isotropic remeshing after M. Botsch and L. Kobbelt, "A Remeshing Approach to
// Multiresolution Modeling", Symposium on Geometry Processing 2004, in the
// shape pmp-library's uniform_remeshing and CGAL's isotropic_remeshing give it:
// per pass split, collapse, flip, relax, project.
//
// Why 4/3 and 4/5 of L (B&K): splitting an edge of 4/3 L gives halves of
// 2/3 L, exactly as far from L as the edge was, so every split of a longer
// edge brings lengths closer to L. Halves of 2/3 L are below 4/5 L and could
// be collapsed again; the collapse therefore refuses to create any edge over
// 4/3 L, which is what keeps split and collapse from undoing each other.
//
// Why project after relaxing (and not only after splitting): relaxation moves
// vertices in the tangent plane, which leaves the surface by O(step^2 *
// curvature); one projection per pass keeps the error at that of the final
// sampling instead of letting it accumulate over passes.
//
// Features and boundaries are curves (feature_detection.h), kept through
// splits and collapses by the rules of constrained_mesh.h, which the local
// method shares.
//
// Where this departs from plain B&K, and why (each measured on the shared
// meshes at the PEERS length):
// - A collapse removes whichever end changes the shape less, and none that
//   moves the surface by more than L/4: keeping the higher-valence end (pmp)
//   cuts tips and thin parts, pass after pass.
// - Valence targets on curves count per side (see equalize_valences), and an
//   edge opposite a cap is flipped regardless of valence: otherwise strips
//   of sheared, obtuse faces line every crease.
// - Two curves that run side by side around a sliver may merge (merge_ok):
//   scan noise makes such pairs, and nothing else can remove the sliver.
#include "remesh/isotropic_remeshing.h"

#include "geometry/aabb_tree.h"
#include "mesh/garbage_collection.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "mesh/ring_sweep.h"
#include "mesh/spatial_order.h"
#include "mesh/uniform_subdivision.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace nonobtuse {
namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// Shape of a face: |e1 x e2| / longest^2, i.e. about the sine of its smallest
// angle (0.866 for an equilateral face). Below kDegenerateShape the normal's
// direction is rounding noise, so orientation is not compared.
constexpr double kDegenerateShape = 1e-10;
// The faces an operation rewrites may not end up with their worst one thinner
// than this (about 1.1°) unless their worst one was thinner still before:
// collapses and moves near slivers must stay possible, or the slivers could
// never be removed.
constexpr double kMinShape = 0.02;

// Curves bending by more than this at a vertex are corners (as in
// detect_features' default): cos(60°).
constexpr double kCosCornerTurn = 0.5;
// Largest distance, in target lengths, by which a collapse may move the
// surface (the removed vertex's distance to the faces that replace its star).
// Without a bound, tips and thin parts erode pass by pass (Hausdorff 1.5-2.5%
// of the diagonal on homer and cheburashka, CGAL: 0.65-0.78%).
constexpr double kMaxCollapseError = 0.25;
// Largest move_error, in target lengths, a relaxation move may have: smooth
// parts move by far less (step^2 * curvature). At 0.1 cheburashka keeps its
// tips (Hausdorff 0.43% of the diagonal instead of 1.48%; CGAL: 0.78%), for
// a few more obtuse faces on every mesh.
constexpr double kMaxMoveError = 0.1;
// See Remesher::large.
constexpr size_t kReorderFaces = 80'000;
// The relaxation's sweep: vertices per chunk of a level (each is a projection
// onto the input), and the smallest mean level worth the threads' waits.
constexpr size_t kRelaxGrain = 16;
constexpr size_t kMinRelaxLevel = 4 * kRelaxGrain;

struct FaceShape {
  Vec3 normal;   // unnormalised, |normal| = 2 * area
  double shape;  // |normal| / longest^2
};

inline FaceShape face_shape(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a) % (c - a);
  const double longest = std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()});
  return {n, longest > 0 ? n.norm() / longest : 0.0};
}

// The faces an operation replaces, before and after. No face may turn over
// or become degenerate, and the worst face of the patch may not end up
// thinner than kMinShape unless the worst one before was thinner still. The
// rule is per patch, not per face: in a patch of slivers a move that fixes
// the worst face while thinning another would be refused face by face, and
// relaxation would freeze (a third of all moves, upsampling homer to L/2).
class ShapeGuard {
 public:
  // A face that the operation removes.
  void removed(const FaceShape& before) { worst_before_ = std::min(worst_before_, before.shape); }
  // A face that becomes `after`.
  void replaced(const FaceShape& before, const FaceShape& after) {
    removed(before);
    worst_after_ = std::min(worst_after_, after.shape);
    if (!(after.shape > kDegenerateShape)) is_ok_ = false;
    if (before.shape > kDegenerateShape && (before.normal | after.normal) <= 0) is_ok_ = false;
  }
  bool ok() const { return is_ok_ && (worst_after_ > kMinShape || worst_after_ >= worst_before_); }

 private:
  double worst_before_ = std::numeric_limits<double>::infinity();
  double worst_after_ = std::numeric_limits<double>::infinity();
  bool is_ok_ = true;
};

class Remesher {
 public:
  Remesher(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve, const AabbTree& surface,
           const CurveProjector& curves, const IsotropicOptions& options, IsotropicReport& report)
      : mesh_(mesh),
        surface_(surface),
        curves_(curves),
        project_(options.project),
        parallelism_(options.parallelism),
        length_(options.target_edge_length),
        lo2_(sqr(4.0 / 5.0 * options.target_edge_length)),
        hi2_(sqr(4.0 / 3.0 * options.target_edge_length)),
        report_(report),
        cm_(mesh, curve) {
    mesh_.request_vertex_status();
    mesh_.request_edge_status();
    mesh_.request_halfedge_status();
    mesh_.request_face_status();
  }
  Remesher(const Remesher&) = delete;
  Remesher& operator=(const Remesher&) = delete;

  // Room for the output size predicted by the target length, so that the
  // first pass's splits do not reallocate every property array repeatedly.
  void reserve_for(double area) {
    const double faces = area / (std::sqrt(3.0) / 4.0 * length_ * length_);
    const double cap = 1.25 * std::min(faces, kMaxPredictedFaces);
    const auto nf = std::max(mesh_.n_faces(), static_cast<size_t>(cap));
    mesh_.reserve(nf / 2 + mesh_.n_vertices() / 8 + 16, 3 * nf / 2 + 16, nf + 16);
    // Splitting never needs much more than the area predicts, except on
    // needles (a vertex pulled 1e7 away: splits along a strip narrower than
    // an edge, which collapses cannot keep up with). Such input is refused
    // before it takes the machine's memory.
    predicted_faces_ = faces;
    max_faces_ =
        std::min(1.25 * kMaxPredictedFaces, std::max(4 * faces, double(mesh_.n_faces()) + 1e6));
  }

  // Large enough for memory order to matter: beyond the caches, a pass in
  // the order that splits and garbage collection leave ran 3-5x slower than
  // after reorder_spatially (spot at a million faces); below, renumbering
  // costs more than it saves (measured at 50k faces). Judged by the size the
  // target predicts, not by the current one, which the first splits inflate:
  // the order changes the result, and a mesh that ends small gains nothing.
  bool large() const { return predicted_faces_ >= kReorderFaces; }

  // Before the first pass: an input (or a subdivision) in scattered order
  // would slow the first pass as much as the others.
  void start() {
    if (large()) reorder_spatially(mesh_);
  }

  void pass() {
    forget_constrained_vertices();
    // Renumbered where a phase added or moved more than 1/16 of the
    // vertices: the passes after the first change a few percent.
    const size_t before = mesh_.n_vertices(), collapses = report_.collapses;
    split_long_edges();
    const size_t added = mesh_.n_vertices() - before;
    if (large() && added > before / 16) reorder_spatially(mesh_);
    collapse_short_edges();
    forget_constrained_vertices();
    collect_garbage(mesh_);
    if (large() && report_.collapses - collapses > mesh_.n_vertices() / 16) {
      reorder_spatially(mesh_);
    }
    equalize_valences();
    flag_constrained_vertices();
    tangential_relaxation();
    forget_constrained_vertices();
  }

 private:
  static double sqr(double x) { return x * x; }
  const Vec3& point(VertexHandle v) const { return mesh_.point(v); }
  Outgoing outgoing(VertexHandle v) const { return {mesh_, v}; }

  VertexClass classify(VertexHandle v) const {
    // Most vertices have no constrained edge: one flag instead of a
    // circulation, whose steps miss the cache on a large mesh.
    const size_t i = static_cast<size_t>(v.idx());
    if (i < may_be_constrained_.size() && !may_be_constrained_[i])
      return {VertexKind::kFree, kNoCurve};
    return cm_.classify(v);
  }

  // Whether moving v to q keeps every incident face oriented and non-thin,
  // and makes no fold between two of its faces (dihedral angle over 90° across
  // an unconstrained edge) that was not there before: CGAL's check_normals,
  // which keeps relaxation from sliding vertices over a ridge.
  bool move_ok(VertexHandle v, const Vec3& q) const {
    const Vec3& p = point(v);
    ShapeGuard guard;
    for (auto h : outgoing(v)) {
      if (mesh_.is_boundary(h)) continue;
      const Vec3& b = point(mesh_.to_vertex_handle(h));
      const Vec3& c = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      const FaceShape before = face_shape(p, b, c), after = face_shape(q, b, c);
      guard.replaced(before, after);
      const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
      if (mesh_.is_boundary(o) || cm_.curve_of(h) != kNoCurve) continue;
      const Vec3& d = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)));
      const Vec3 other_after = (q - b) % (d - b);
      if ((after.normal | other_after) <= 0 && (before.normal | ((p - b) % (d - b))) > 0) {
        return false;
      }
    }
    return guard.ok();
  }

  // How far v's old position ends up from its star after v moves to q (its
  // distance to the plane of the new star): what the move takes off the
  // shape. Relaxation slides the vertex at a tip or on a thin fin sideways
  // and projection puts it back lower down, so the tip erodes pass by pass.
  double move_error(VertexHandle v, const Vec3& q) const {
    Vec3 n(0, 0, 0);
    for (auto h : outgoing(v)) {
      if (mesh_.is_boundary(h)) continue;
      const Vec3& b = point(mesh_.to_vertex_handle(h));
      const Vec3& c = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      n += (b - q) % (c - q);
    }
    const double len = n.norm();
    return len > 0 ? std::abs((point(v) - q) | n) / len : 0.0;
  }

  // The vertex was within about L of the surface before it moved from `from`
  // to q, so a ball of |q - from| + L around q holds its closest point; the
  // unbounded query is the fallback if that guess was wrong.
  Vec3 project_to_surface(const Vec3& from, const Vec3& q) const {
    const double r = (q - from).norm() + length_;
    ClosestPoint cp = surface_.closest_point(q, r * r);
    if (!(cp.sqr_distance < std::numeric_limits<double>::infinity())) {
      cp = surface_.closest_point(q);
    }
    return cp.point;
  }

  // Whether h's face has no edge longer than h's (of squared length len2).
  bool longest_in_a_face(HalfedgeHandle h, double len2) const {
    if (mesh_.is_boundary(h)) return false;
    const HalfedgeHandle n = mesh_.next_halfedge_handle(h);
    const Vec3& c = point(mesh_.to_vertex_handle(n));
    return (c - point(mesh_.to_vertex_handle(h))).sqrnorm() <= len2 &&
           (c - point(mesh_.from_vertex_handle(h))).sqrnorm() <= len2;
  }
  // Longest edge first (as CGAL): bisecting the longest edge of a face keeps
  // its angles bounded (Rivara), while splitting a long edge down to L in one
  // go leaves fans of slivers towards the opposite corner, which collapses
  // and flips cannot all undo (homer at L/2: 7000 obtuse faces, some flat).
  // In rounds, without a queue: each round halves once every edge over 4/3 L
  // that is the longest of one of its faces. Halving every long edge each
  // round also bisected the medians the round before had made, and left
  // twice the vertices the target needs (spot at 10x and 40x its faces;
  // the collapses then took a third of the call).
  void split_long_edges() {
    for (bool again = true; again;) {
      again = false;
      const size_t n = mesh_.n_edges();
      for (size_t i = 0; i < n; ++i) {
        const EdgeHandle e(static_cast<int>(i));
        const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
        const VertexHandle a = mesh_.from_vertex_handle(h);
        const Vec3 pa = point(a), pb = point(mesh_.to_vertex_handle(h));
        const double len2 = (pb - pa).sqrnorm();
        if (len2 <= hi2_) continue;
        again = true;
        if (!longest_in_a_face(h, len2) &&
            !longest_in_a_face(mesh_.opposite_halfedge_handle(h), len2)) {
          continue;  // a longer edge of both its faces goes first
        }
        const int32_t c = cm_.curve(e);
        const Vec3 mid = 0.5 * (pa + pb);
        const VertexHandle v = cm_.split(e, mid);
        if (c != kNoCurve) {
          // On the input's curve, not on the chord: a crease or a boundary
          // resampled at chord midpoints would lose its shape. Only if the
          // foot still splits the edge: a foot at (or near) an end would
          // leave the long half as long as the edge, round after round.
          const Vec3 q = curves_.closest_point(c, mid);
          const double limit = 0.5625 * (pb - pa).sqrnorm();  // (3/4 |ab|)^2
          if ((q - pa).sqrnorm() < limit && (q - pb).sqrnorm() < limit && move_ok(v, q)) {
            mesh_.set_point(v, q);
          }
        }
        ++report_.splits;
        if ((report_.splits & 4095) == 0 && double(mesh_.n_faces()) > max_faces_) {
          std::ostringstream m;
          m << "isotropic remeshing: splitting long edges passed " << mesh_.n_faces()
            << " faces (limit " << uint64_t(max_faces_) << "; the area predicts "
            << uint64_t(predicted_faces_) << " at target edge length " << length_ << ")"
            << ": the input has a needle or spike much longer than it is wide";
          throw InputError(InputErrorCode::kTooLarge, m.str());
        }
      }
    }
  }

  // Whether h's from-vertex v0 may be collapsed into its to-vertex v1: the
  // mesh stays manifold, the curves intact, every face oriented and not thin,
  // and no edge grows over 4/3 L. Returns the distance from v0 to the faces
  // that replace its star (how much shape the collapse removes), or a negative
  // value if the collapse is not allowed.
  double collapse_error(HalfedgeHandle h) {
    if (!cm_.merges_ok(h)) return -1;
    const VertexHandle v1 = mesh_.to_vertex_handle(h);
    const Vec3& p0 = point(mesh_.from_vertex_handle(h));
    const Vec3& p1 = point(v1);
    double error = 0;
    ShapeGuard guard;
    for (auto g : outgoing(mesh_.from_vertex_handle(h))) {
      const VertexHandle b = mesh_.to_vertex_handle(g);
      // A collapse that makes an edge longer than 4/3 L would be split again
      // next pass: B&K's guard against split/collapse oscillation.
      if (b != v1 && (point(b) - p1).sqrnorm() > hi2_) return -1;
      if (mesh_.is_boundary(g)) continue;
      const VertexHandle c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g));
      const Vec3& pb = point(b);
      const Vec3& pc = point(c);
      if (b == v1 || c == v1) {  // one of the two faces that disappear
        guard.removed(face_shape(p0, pb, pc));
        continue;
      }
      const FaceShape after = face_shape(p1, pb, pc);
      guard.replaced(face_shape(p0, pb, pc), after);
      error = std::max(error, std::abs((p0 - p1) | after.normal) / after.normal.norm());
    }
    return guard.ok() ? error : -1;
  }

  // \pre collapse_error(h) >= 0.
  void collapse(HalfedgeHandle h) {
    // v1 takes over v0's edges, and the curves the collapse merges: those
    // are on edges at v0 (or at the removed faces' third vertices, flagged
    // already).
    const size_t v0 = static_cast<size_t>(mesh_.from_vertex_handle(h).idx());
    const size_t v1 = static_cast<size_t>(mesh_.to_vertex_handle(h).idx());
    if (v0 >= may_be_constrained_.size() || may_be_constrained_[v0]) {
      if (v1 < may_be_constrained_.size()) may_be_constrained_[v1] = 1;
    }
    cm_.collapse(h);
    ++report_.collapses;
  }

  // Flags every vertex with a constrained edge (may_be_constrained_). The
  // flags stay conservative through collapses (see collapse) and flips (which
  // leave constrained edges alone); splits and garbage collection add or
  // move vertices, so they drop the flags (forget_constrained_vertices) and
  // classify circulates again until the next call.
  void flag_constrained_vertices() {
    may_be_constrained_.assign(mesh_.n_vertices(), 0);
    for (auto e : mesh_.edges()) {
      if (cm_.curve(e) == kNoCurve) continue;
      may_be_constrained_[static_cast<size_t>(e.v0().idx())] = 1;
      may_be_constrained_[static_cast<size_t>(e.v1().idx())] = 1;
    }
  }
  void forget_constrained_vertices() { may_be_constrained_.clear(); }

  void collapse_short_edges() {
    flag_constrained_vertices();
    const size_t n = mesh_.n_edges();
    for (size_t i = 0; i < n; ++i) {
      const EdgeHandle e(static_cast<int>(i));
      if (mesh_.status(e).deleted()) continue;
      const HalfedgeHandle h01 = mesh_.halfedge_handle(e, 0);
      const HalfedgeHandle h10 = mesh_.halfedge_handle(e, 1);
      const VertexHandle v0 = mesh_.to_vertex_handle(h10), v1 = mesh_.to_vertex_handle(h01);
      if ((point(v1) - point(v0)).sqrnorm() >= lo2_) continue;
      const bool remove0 = cm_.may_remove(classify(v0), e);
      const bool remove1 = cm_.may_remove(classify(v1), e);
      if ((!remove0 && !remove1) || !cm_.link_condition_ok(h01)) continue;
      double e01 = remove0 ? collapse_error(h01) : -1;
      double e10 = remove1 ? collapse_error(h10) : -1;
      // A collapse that moves the surface by more than a quarter of the
      // target length removes a tip, a fin or a thin part rather than
      // resampling it.
      if (e01 > kMaxCollapseError * length_) e01 = -1;
      if (e10 > kMaxCollapseError * length_) e10 = -1;
      if (e01 < 0 && e10 < 0) continue;
      // Remove the vertex whose loss changes the shape least: a tip or a
      // ridge vertex stays and its flat neighbour goes. pmp keeps the vertex of
      // higher valence instead, which erodes spikes (their tips have low
      // valence); valence still breaks ties, e.g. on flat ground.
      bool use01;
      if (e01 < 0 || e10 < 0) {
        use01 = e01 >= 0;
      } else if (std::abs(e01 - e10) > 1e-3 * length_) {
        use01 = e01 < e10;
      } else {
        use01 = mesh_.valence(v0) <= mesh_.valence(v1);
      }
      collapse(use01 ? h01 : h10);
    }
  }

  // Faces around a constrained vertex between two of its constrained edges:
  // the sector holding the face of h, an outgoing halfedge of the vertex.
  // \pre the vertex has a constrained edge.
  struct Sector {
    int edges = 0;   // faces + 1, like the valence of a boundary vertex
    int target = 0;  // edges if its faces were equilateral: round(angle / 60°) + 1
  };
  Sector sector(HalfedgeHandle h) const {
    const Vec3& p = point(mesh_.from_vertex_handle(h));
    int faces = 0;
    double angle = 0;
    auto add = [&](HalfedgeHandle g) {
      const Vec3 a = point(mesh_.to_vertex_handle(g)) - p;
      const Vec3 b = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g))) - p;
      angle += std::atan2((a % b).norm(), a | b);
      ++faces;
    };
    for (HalfedgeHandle g = h;;) {
      add(g);
      g = mesh_.opposite_halfedge_handle(mesh_.prev_halfedge_handle(g));
      if (cm_.curve_of(g) != kNoCurve) break;
    }
    for (HalfedgeHandle g = h; cm_.curve_of(g) == kNoCurve;) {
      g = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(g));
      add(g);
    }
    const int ideal = std::max(1, static_cast<int>(std::lround(angle / (std::numbers::pi / 3))));
    return {faces + 1, ideal + 1};
  }

  // B&K's valence equalisation. A free vertex aims at valence 6. A vertex on
  // a curve or corner aims, in each sector between its constrained edges, at
  // as many faces as 60° corners fit in the sector's angle: a crease vertex
  // then wants three faces on each side, as a boundary vertex does (B&K's 4),
  // which a target of 6 for the whole star would not ask for; no flip can
  // move a face from one side of a crease to the other.
  void equalize_valences() {
    const size_t nv = mesh_.n_vertices();
    valence_.resize(nv);
    is_constrained_.resize(nv);
    std::fill(valence_.begin(), valence_.end(), 0);
    std::fill(is_constrained_.begin(), is_constrained_.end(), 0);
    for (auto h : mesh_.halfedges()) ++valence_[mesh_.to_vertex_handle(h).idx()];
    for (auto e : mesh_.edges()) {
      if (cm_.curve(e) == kNoCurve) continue;
      is_constrained_[e.v0().idx()] = 1;
      is_constrained_[e.v1().idx()] = 1;
    }
    // Squared deviation from the target at the corner of h's face at h's
    // from-vertex, before and after that vertex gains `delta` edges there.
    auto deviation = [&](HalfedgeHandle h, int delta, int& before, int& after) {
      const int v = mesh_.from_vertex_handle(h).idx();
      int edges = valence_[v], target = 6;
      if (is_constrained_[v]) {
        const Sector s = sector(h);
        edges = s.edges;
        target = s.target;
      }
      before += (edges - target) * (edges - target);
      after += (edges + delta - target) * (edges + delta - target);
    };
    for (auto e : mesh_.edges()) {
      if (cm_.curve(e) != kNoCurve || mesh_.is_boundary(e)) continue;
      const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
      const HalfedgeHandle o = mesh_.halfedge_handle(e, 1);
      const VertexHandle a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
      const VertexHandle c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
      const VertexHandle d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o));
      const Vec3 &pa = point(a), &pb = point(b), &pc = point(c), &pd = point(d);
      // An edge opposite a cap is flipped whatever the valences say (as
      // CGAL does): a cap next to a curve or corner, which no vertex move can
      // open up, otherwise stays for good.
      const bool is_cap = is_cap_corner(pc, pa, pb) || is_cap_corner(pd, pa, pb);
      if (!is_cap) {
        int before = 0, after = 0;
        deviation(h, -1, before, after);
        deviation(mesh_.next_halfedge_handle(h), -1, before, after);
        deviation(mesh_.prev_halfedge_handle(h), 1, before, after);
        deviation(mesh_.prev_halfedge_handle(o), 1, before, after);
        if (after >= before) continue;
      }
      if (!mesh_.is_flip_ok(e)) continue;
      // Faces (a, b, c), (b, a, d) become (a, d, c), (d, b, c). The new faces
      // must face the same way as the old pair (the quad is not folded over
      // the new diagonal) and not be slivers.
      const FaceShape old0 = face_shape(pa, pb, pc), old1 = face_shape(pb, pa, pd);
      const FaceShape new0 = face_shape(pa, pd, pc), new1 = face_shape(pd, pb, pc);
      const double worst_old = std::min(old0.shape, old1.shape);
      const double worst_new = std::min(new0.shape, new1.shape);
      if (!(worst_new > kMinShape || worst_new >= worst_old)) continue;
      if (!(worst_new > kDegenerateShape)) continue;
      const Vec3 n = old0.normal + old1.normal;
      if ((new0.normal | n) <= 0 || (new1.normal | n) <= 0 || (new0.normal | new1.normal) <= 0) {
        continue;
      }
      mesh_.flip(e);
      --valence_[a.idx()];
      --valence_[b.idx()];
      ++valence_[c.idx()];
      ++valence_[d.idx()];
      ++report_.flips;
    }
  }

  // Where relaxation would move v, from the current positions; false if v
  // stays (a corner, or a curve vertex at a bend).
  bool relaxed_position(VertexHandle v, Vec3& t) const {
    const VertexClass k = classify(v);
    const Vec3& p = point(v);
    if (k.kind == VertexKind::kCorner) return false;
    if (k.kind == VertexKind::kCurve) {
      Vec3 ends[2];
      int n = 0;
      for (auto h : outgoing(v)) {
        if (cm_.curve_of(h) != kNoCurve && n < 2) ends[n++] = point(mesh_.to_vertex_handle(h));
      }
      // A bend sharper than a corner (made since detection, e.g. by a
      // collapse) stays put: sliding along it would cut it off.
      const Vec3 da = ends[0] - p, db = ends[1] - p;
      if (-(da | db) < kCosCornerTurn * da.norm() * db.norm()) return false;
      // Midway between its curve neighbours, back on the input's curve.
      t = curves_.closest_point(k.curve, 0.5 * (ends[0] + ends[1]));
      return true;
    }
    // Uniform Laplacian in the tangent plane (B&K, pmp, CGAL). An
    // area-weighted centroid keeps the surface a little closer but leaves
    // about twice as many obtuse faces (measured on the shared meshes).
    Vec3 centroid(0, 0, 0), normal(0, 0, 0);
    int valence = 0;
    for (auto h : outgoing(v)) {
      centroid += point(mesh_.to_vertex_handle(h));
      ++valence;
      if (mesh_.is_boundary(h)) continue;
      const Vec3& b = point(mesh_.to_vertex_handle(h));
      const Vec3& c = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      normal += (b - p) % (c - p);  // area-weighted vertex normal
    }
    const double nn = normal.norm();
    if (valence == 0 || !(nn > 0)) return false;
    normal /= nn;
    const Vec3 step = centroid / valence - p;
    t = p + step - normal * (step | normal);
    if (project_) t = project_to_surface(p, t);
    return true;
  }

  // Gauss-Seidel: each vertex moves in turn, seeing the new positions of the
  // neighbours before it. Against Jacobi (all targets from the old mesh) it
  // halves the obtuse faces left after 5 passes on the shared meshes, and it
  // has no alternating mode: Jacobi's 1D Laplacian along a curve swaps short
  // and long edges forever unless damped.
  //
  // The sweep runs in levels (ring_sweep.h): each step reads v's one-ring
  // only (its centroid, its star and the faces beyond the star's edges) and
  // writes v, so the result is the sequential sweep's on any thread count.
  void tangential_relaxation() {
    std::vector<uint32_t> order(mesh_.n_vertices()), items;
    std::iota(order.begin(), order.end(), 0u);
    std::vector<size_t> level_begin;
    const Parallelism threads =
        ring_sweep_levels(mesh_, order, parallelism_, kMinRelaxLevel, items, level_begin);
    std::vector<uint8_t> rejected(order.size(), 0);
    parallel_levels(level_begin, kRelaxGrain, threads, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        const VertexHandle v(static_cast<int>(items[k]));
        if (!mesh_.status(v).deleted()) rejected[items[k]] = relax(v) ? 0 : 1;
      }
    });
    report_.rejected_moves += static_cast<size_t>(std::count(rejected.begin(), rejected.end(), 1));
  }

  // One vertex's step; false when its move was refused.
  bool relax(VertexHandle v) {
    Vec3 t;
    if (!relaxed_position(v, t)) return true;
    if (move_error(v, t) <= kMaxMoveError * length_ && move_ok(v, t)) {
      mesh_.set_point(v, t);
      return true;
    }
    // At least put the vertex back on the surface if that alone is safe.
    if (project_ && classify(v).kind == VertexKind::kFree) {
      const Vec3 q = project_to_surface(point(v), point(v));
      if (move_ok(v, q)) mesh_.set_point(v, q);
    }
    return false;
  }

  TriMesh& mesh_;
  const AabbTree& surface_;
  const CurveProjector& curves_;
  const bool project_;
  const Parallelism parallelism_;
  const double length_, lo2_, hi2_;
  double max_faces_ = 1.25 * kMaxPredictedFaces;  // split_long_edges refuses beyond this
  double predicted_faces_ = 0;                    // by the area, at the target length
  IsotropicReport& report_;
  ConstrainedMesh cm_;
  std::vector<int> valence_;
  std::vector<uint8_t> is_constrained_;
  // 0: the vertex has no constrained edge; see flag_constrained_vertices.
  std::vector<uint8_t> may_be_constrained_;
};

double surface_area(const TriMesh& mesh) {
  double area = 0;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    area += 0.5 * ((b - a) % (c - a)).norm();
  }
  return area;
}

void validate(const IsotropicOptions& o) {
  if (!(o.target_edge_length > 0) || !std::isfinite(o.target_edge_length)) {
    throw std::invalid_argument(
        "isotropic remeshing: target edge length must be a finite number > 0");
  }
  if (o.iterations < 0) throw std::invalid_argument("isotropic remeshing: iterations must be >= 0");
  if (!(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180)) {
    throw std::invalid_argument("isotropic remeshing: feature angle must be in [0, 180] degrees");
  }
}

}  // namespace

TriangleMesh remesh_isotropic(const TriangleMesh& input, const IsotropicOptions& options,
                              const StopToken& stop, IsotropicReport* report) {
  validate(options);
  IsotropicReport local;
  IsotropicReport& r = report ? *report : local;
  r = {};
  if (input.triangles.empty()) return {};

  ConversionReport conversion;
  TriMesh mesh = to_openmesh(input, &conversion);
  append_warnings(conversion, r.warnings);
  if (mesh.n_faces() == 0) return {};

  const FeatureSet features = detect_features(mesh, {.feature_angle_deg = options.feature_angle_deg,
                                                     .min_curve_length = options.target_edge_length,
                                                     .seams = options.seams});
  r.feature_edges = features.feature_edges;
  r.pruned_feature_edges = features.pruned_edges;
  r.boundary_edges = features.boundary_edges;
  r.seam_edges = features.seam_edges;
  r.corners = features.corners;
  const CurveProjector curves(mesh, features);
  const AabbTree surface(input, options.parallelism);

  const double area = surface_area(mesh);
  const double predicted =
      area / (std::sqrt(3.0) / 4.0 * options.target_edge_length * options.target_edge_length);
  if (options.iterations > 0 && predicted > kMaxPredictedFaces) {
    std::ostringstream m;
    m << "isotropic remeshing: target edge length " << options.target_edge_length
      << " would make about " << static_cast<uint64_t>(predicted) << " faces (limit "
      << static_cast<uint64_t>(kMaxPredictedFaces) << ")";
    throw std::invalid_argument(m.str());
  }
  const auto curve =
      start_remeshing(mesh, features, options.target_edge_length, options.iterations > 0);
  remesh_isotropic_in_place(mesh, curve, surface, curves, options, stop, r);
  return from_openmesh(mesh);
}

OpenMesh::EPropHandleT<int32_t> start_remeshing(TriMesh& mesh, const FeatureSet& features,
                                                double target_edge_length, bool may_subdivide) {
  std::vector<int32_t> parent;
  if (may_subdivide) {
    const double predicted =
        surface_area(mesh) / (std::sqrt(3.0) / 4.0 * target_edge_length * target_edge_length);
    // To edges of about 2L, not L: the first pass then still bisects them,
    // which breaks up the grid. A regular grid of the input's shapes (right
    // triangles, from quads) is at rest under valence flips and tangential
    // relaxation and would stay: spot subdivided down to L kept 20x the
    // obtuse faces.
    const double ratio = predicted / static_cast<double>(mesh.n_faces()) / 4;
    const int n = ratio >= 4 ? static_cast<int>(std::floor(std::sqrt(ratio))) : 1;
    if (n > 1) {
      Subdivision s = subdivide_uniformly(mesh, n);
      mesh = std::move(s.mesh);
      parent = std::move(s.parent_edge);
    }
  }
  OpenMesh::EPropHandleT<int32_t> curve;
  mesh.add_property(curve, "e:curve");
  for (auto e : mesh.edges()) {
    const int32_t from = parent.empty() ? e.idx() : parent[static_cast<size_t>(e.idx())];
    mesh.property(curve, e) = from < 0 ? kNoCurve : features.edge_curve[static_cast<size_t>(from)];
  }
  return curve;
}

void remesh_isotropic_in_place(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                               const AabbTree& surface, const CurveProjector& curves,
                               const IsotropicOptions& options, const StopToken& stop,
                               IsotropicReport& r) {
  if (options.iterations > 0) {
    // Splitting long edges down to 4/3 L adds about len / L vertices per edge
    // before any collapse runs: on a needle (an edge far longer than the
    // surface is wide, e.g. one corrupt coordinate) that is unbounded even
    // when the area predicts few faces.
    double splits = 0;
    for (auto e : mesh.edges()) splits += mesh.calc_edge_length(e) / options.target_edge_length;
    if (!(2 * splits <= kMaxPredictedFaces)) {
      std::ostringstream m;
      m << "the input's edges are too long for target edge length " << options.target_edge_length
        << ": splitting them would make about " << 2 * splits << " faces (limit "
        << static_cast<uint64_t>(kMaxPredictedFaces) << "); is a coordinate corrupt?";
      throw InputError(InputErrorCode::kTooLarge, m.str());
    }
  }
  Remesher remesher(mesh, curve, surface, curves, options, r);
  remesher.reserve_for(surface_area(mesh));
  if (options.iterations > 0) remesher.start();
  for (int it = 0; it < options.iterations; ++it) {
    stop.checkpoint(static_cast<double>(it) / options.iterations, "isotropic");
    if (it > 0 && stop.expired()) {
      std::ostringstream w;
      w << "time budget of " << stop.time_budget_s() << " s reached after " << it << " of "
        << options.iterations << " passes";
      r.warnings.push_back(w.str());
      break;
    }
    remesher.pass();
    r.iterations = it + 1;
  }
}

double edge_length_for_faces(double area, uint64_t faces) {
  if (faces == 0 || !(area > 0)) return 0;
  return std::sqrt(4.0 * area / (std::sqrt(3.0) * static_cast<double>(faces)));
}

std::ostream& operator<<(std::ostream& os, const IsotropicReport& r) {
  os << "isotropic: " << r.iterations << " passes, " << r.splits << " splits, " << r.collapses
     << " collapses, " << r.flips << " flips, " << r.feature_edges << " feature edges ("
     << r.pruned_feature_edges << " pruned), " << r.boundary_edges << " boundary edges, "
     << r.seam_edges << " seam edges, " << r.corners << " corners, " << r.rejected_moves
     << " rejected moves";
  for (const std::string& w : r.warnings) os << "; " << w;
  return os;
}

}  // namespace nonobtuse
