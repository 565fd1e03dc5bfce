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
//
// The repairs of one face are in local/repairs.{h,cpp}, how a repair is
// scored and where it puts its vertex in local/star_placement.{h,cpp}; this
// file holds the rounds (which faces, and when to give up) and remesh_local.
#include "remesh/local_remeshing.h"

#include "geometry/aabb_tree.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "quality/mesh_quality.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"
#include "remesh/local/altitude_split.h"
#include "remesh/local/corner_sector.h"
#include "remesh/local/input_orientation.h"
#include "remesh/local/refinement.h"
#include "remesh/local/repairs.h"
#include "remesh/local/star_placement.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace nonobtuse {
namespace {

using local::InputOrientation;
using local::kProgress;
using local::Repairs;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Seed 000 processes obtuse faces in batches of k; a round takes every bad
// face once, and this many rounds with nothing accepted end the repairs.
constexpr int kStallRounds = 2;
// Radians (~0.06°): the least a round must take off the bad faces' total
// deficit (when their number does not fall) to count as progress.
constexpr double kRoundProgress = 1e-3;
// Rounds a bad face may stay as it is before its relaxed splits wait for
// the deep rounds.
constexpr int kStuckRounds = 3;
// Radius, in target lengths, of the input's orientation around a point
// (InputOrientation): what a face folded over is compared with.
constexpr double kOrientationRadius = 0.5;

// Whether `unmet` faces are few enough for θmin to be within reach, so that
// refining them is worth it: else θmin is what is out of reach, and only
// lowering it helps (or nothing, at θmin itself with no face over θmax).
bool few(size_t unmet, size_t faces) {
  return unmet <= std::max<size_t>(16, faces / 1000);
}

// When a stall may let feature edges go. Released, the repairs may move the
// surface there by up to local::kMaxFaceError L: where that is a large part
// of the mesh (a low-poly asset, whose target edge is as long as its faces:
// a cube came back with its corners cut, 13.6 % of its diagonal off), the
// rounds hold them while the faces they stall on are few (`when_many`), so
// that the fallback's refinement, which keeps them, is tried first; passes
// that let them go are kept only if the shape stays close (keeps), and
// run_releasing lets them go where refining failed.
enum class Release { when_many, always };

// Largest share of the mesh's bounding-box diagonal that releasing a feature
// may cost at once (kMaxFaceError L) before it waits for refinement.
constexpr double kMaxReleaseShare = 0.01;

double bbox_diagonal(const TriangleMesh& mesh) {
  Vec3 lo = mesh.positions.front(), hi = lo;
  for (const Vec3& p : mesh.positions) {
    lo.minimize(p);
    hi.maximize(p);
  }
  return (hi - lo).norm();
}

Release release_policy(const TriangleMesh& mesh, double length) {
  return local::kMaxFaceError * length > kMaxReleaseShare * bbox_diagonal(mesh) ? Release::when_many
                                                                                : Release::always;
}

// The largest distance of an input vertex from the mesh: what a release
// costs where it cuts a corner.
double largest_vertex_distance(const TriangleMesh& input, const TriMesh& mesh) {
  const AabbTree tree(from_openmesh(mesh));
  double worst = 0;
  for (const Vec3& p : input.positions) worst = std::max(worst, tree.closest_point(p).sqr_distance);
  return std::sqrt(worst);
}

// Whether a feature (not boundary) edge meets a vertex of `faces`: what a
// stall would release around them.
bool feature_edge_at(const TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                     const std::vector<FaceHandle>& faces) {
  for (FaceHandle f : faces) {
    for (VertexHandle v : mesh.fv_range(f)) {
      for (HalfedgeHandle g : Outgoing(mesh, v)) {
        const EdgeHandle e = mesh.edge_handle(g);
        if (mesh.property(curve, e) != kNoCurve && !mesh.is_boundary(e)) return true;
      }
    }
  }
  return false;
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

// The rounds of repairs (seed 000's batches): each round takes every bad
// face once, and rounds that help too little make a stall, which in turn
// relaxes the boundary bound, releases features, makes the repairs patient
// and (once) forces splits, before the rounds give up.
class Rounds {
 public:
  Rounds(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve, const AabbTree& surface,
         InputOrientation& orientation, const CurveProjector& curves, const LocalOptions& options,
         double length, Release release, LocalReport& report)
      : release_(release),
        curve_(curve),
        mesh_(mesh),
        cm_(mesh, curve),
        repairs_(mesh, curve, surface, orientation, curves, options, length, report),
        report_(report) {}

  // Runs rounds until no face is bad, they stall, max_rounds pass,
  // keep_going(round, bad faces) is false between rounds, or over_budget()
  // is true between the repairs of a round.
  template <class KeepGoing, class OverBudget>
  void run(int max_rounds, const KeepGoing& keep_going, const OverBudget& over_budget) {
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
    if (!has_boundary) repairs_.relax_boundary_bound();
    int quiet_rounds = 0;
    size_t best_obtuse = std::numeric_limits<size_t>::max();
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
      if (obtuse_ < best_obtuse || bad_.size() < best_count ||
          deficit_ > best_deficit + kRoundProgress) {
        best_obtuse = std::min(best_obtuse, obtuse_);
        best_count = std::min(best_count, bad_.size());
        best_deficit = std::max(best_deficit, deficit_);
        quiet_rounds = 0;
      } else if (++quiet_rounds > kStallRounds) {
        // Once θmin stalls next to the boundary, accept the boundary bound
        // there and go on with what is left.
        if (repairs_.relax_boundary_bound()) {
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
          collect_bad();
        } else if (release_ == Release::when_many && few(bad_.size(), mesh_.n_faces()) &&
                   feature_edge_at(mesh_, curve_, bad_)) {
          // Held back: the fallback refines first, with the features kept
          // (and without the costly patience and forced splits below).
          keep_better_of_snapshot();
          report_.stalled = true;
          return;
        } else if (release_features(false) > 0 || release_features(true) > 0) {
          // A feature corner sharper than θmin (two feature lines meeting at
          // 20°, or scan noise) cannot be triangulated within the bound along
          // its lines: let the feature go where a face is stuck, its own
          // feature edges first, then those around its vertices.
          quiet_rounds = 0;
          best_count = std::numeric_limits<size_t>::max();
          best_deficit = -kInf;
          collect_bad();
        } else if (repairs_.be_patient()) {
          // The last few faces may only need a wider relaxation than the
          // rounds could afford on every bad face: give them that.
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
      ++report_.rounds;
      changed().clear();
      const bool deep = quiet_rounds > 0;
      for (FaceHandle f : bad_) {
        // A deep round over thousands of bad faces (θmin far out of reach)
        // can take minutes: the budget is kept within the round too.
        if (over_budget()) break;
        if (mesh_.status(f).deleted() || repairs_.face_margin(f) >= 0) continue;
        repairs_.repair(f, deep, is_stuck(f));
      }
      // Still-bad faces, plus every face a repair rewrote, are the next
      // round's candidates: a face no repair touched cannot have changed.
      candidates_ = bad_;
      candidates_.insert(candidates_.end(), changed().begin(), changed().end());
    }
    collect_bad();
    keep_better_of_snapshot();
    if (!bad_.empty()) report_.out_of_budget = true;
  }

 private:
  std::vector<FaceHandle>& changed() { return repairs_.changed(); }

  // Drops the feature (not boundary) edges of the bad faces, or with
  // `around`, every feature edge at their vertices; returns how many.
  size_t release_features(bool around) {
    size_t released = 0;
    auto release = [&](HalfedgeHandle g) {
      const EdgeHandle e = mesh_.edge_handle(g);
      if (cm_.curve(e) == kNoCurve || mesh_.is_boundary(e)) return;
      cm_.set_curve(e, kNoCurve);
      ++released;
      if (!mesh_.is_boundary(g)) changed().push_back(mesh_.face_handle(g));
      if (!mesh_.is_boundary(mesh_.opposite_halfedge_handle(g)))
        changed().push_back(mesh_.face_handle(mesh_.opposite_halfedge_handle(g)));
    };
    for (FaceHandle f : bad_) {
      HalfedgeHandle h = mesh_.halfedge_handle(f);
      for (int i = 0; i < 3; ++i, h = mesh_.next_halfedge_handle(h)) {
        if (around) {
          for (HalfedgeHandle g : Outgoing(mesh_, mesh_.from_vertex_handle(h))) release(g);
        } else {
          release(h);
        }
      }
    }
    report_.released_feature_edges += released;
    candidates_.insert(candidates_.end(), changed().begin(), changed().end());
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
      const bool release = repairs_.hopeless(f);
      if (!release) {
        const StuckFace now{face_key(f), repairs_.face_margin(f), 1};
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
      for (int i = 0; i < 3; ++i, h = mesh_.next_halfedge_handle(h)) {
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
    for (int i = 0; i < 3; ++i, h = mesh_.next_halfedge_handle(h))
      k[i] = mesh_.from_vertex_handle(h).idx();
    std::sort(k.begin(), k.end());
    return k;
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
      if (mesh_.status(f).deleted() || repairs_.face_margin(f) >= 0 || !repairs_.is_obtuse_face(f))
        continue;
      if (!repairs_.short_of_faces(
              mesh_.to_vertex_handle(mesh_.next_halfedge_handle(repairs_.longest_halfedge(f)))))
        continue;
      if (n == 0) {
        snapshot_ = mesh_;
        snapshot_report_ = report_;
        snapshot_bad_ = bad_;
        snapshot_deficit_ = deficit_;
        snapshot_obtuse_ = obtuse_;
        has_snapshot_ = true;
      }
      if (repairs_.split_opposite(f)) ++n;
    }
    candidates_ = bad_;
    candidates_.insert(candidates_.end(), changed().begin(), changed().end());
    return n;
  }

  // After force_splits: the mesh before it, unless the rounds since did
  // better: fewer faces over θmax first (the splits may have made some), then
  // fewer bad faces, then less deficit.
  void keep_better_of_snapshot() {
    if (!has_snapshot_) return;
    has_snapshot_ = false;
    if (obtuse_ != snapshot_obtuse_           ? obtuse_ < snapshot_obtuse_
        : bad_.size() != snapshot_bad_.size() ? bad_.size() < snapshot_bad_.size()
                                              : deficit_ > snapshot_deficit_ + kRoundProgress) {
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
    obtuse_ = snapshot_obtuse_;
  }

  void collect_bad() {
    std::sort(candidates_.begin(), candidates_.end());
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
    bad_.clear();
    deficit_ = 0;
    obtuse_ = 0;
    for (FaceHandle f : candidates_) {
      if (mesh_.status(f).deleted()) continue;
      const local::Margins m = repairs_.face_margins(f);
      if (m.both() < 0) {
        bad_.push_back(f);
        deficit_ += m.both();
        obtuse_ += m.hi < 0;
      }
    }
  }

  Release release_;
  OpenMesh::EPropHandleT<int32_t> curve_;
  TriMesh& mesh_;
  ConstrainedMesh cm_;
  Repairs repairs_;
  LocalReport& report_;
  std::vector<FaceHandle> candidates_, bad_;
  std::vector<StuckFace> stuck_, stuck_next_;   // sorted by key
  bool forced_ = false, has_snapshot_ = false;  // force_splits ran; its snapshot is kept
  TriMesh snapshot_;
  LocalReport snapshot_report_;
  std::vector<FaceHandle> snapshot_bad_;
  double snapshot_deficit_ = 0;
  size_t snapshot_obtuse_ = 0;
  double deficit_ = 0;  // sum of the bad faces' margins, from collect_bad
  size_t obtuse_ = 0;   // bad faces over θmax - m, from collect_bad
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

// How one face stands against the working bound [θmin + m, θmax - m] of o.
// It is forced below θmin + m when each of its corners below that lies in a
// sector below it between boundary edges or creases (local/corner_sector.h):
// whatever fills that corner has a smaller angle while the boundary and the
// features stay. It is unmet when it is below θmin + m, not forced, and not
// allowed there by the boundary's own bound.
struct FaceState {
  double min_deg, max_deg;
  bool over, below, boundary, below_boundary_min, forced, unmet;
};

FaceState face_state(const TriMesh& mesh, FaceHandle f, const LocalOptions& o) {
  const double lo = o.angles.min_angle_deg + o.angle_margin_deg;
  const double hi = o.angles.max_angle_deg - o.angle_margin_deg;
  const double lo_b =
      std::min(o.boundary_min_angle_deg, o.angles.min_angle_deg) + o.angle_margin_deg;
  const auto h = mesh.halfedge_handle(f);
  const std::array<VertexHandle, 3> v = {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h),
                                         mesh.to_vertex_handle(mesh.next_halfedge_handle(h))};
  Vec3 pa = mesh.point(v[0]), pb = mesh.point(v[1]), pc = mesh.point(v[2]);
  // As the file will hold it where storing could turn its angles by the
  // margin (local::stored_margins): the counts are the file's.
  if (o.storage.max_turn(pa, pb, pc) >= o.angle_margin_deg * kDegToRad) {
    pa = o.storage.round(pa);
    pb = o.storage.round(pb);
    pc = o.storage.round(pc);
  }
  const std::array<double, 3> angle = {angle_deg(pa, pb, pc), angle_deg(pb, pc, pa),
                                       angle_deg(pc, pa, pb)};
  FaceState s{};
  s.min_deg = std::min({angle[0], angle[1], angle[2]});
  s.max_deg = std::max({angle[0], angle[1], angle[2]});
  s.over = s.max_deg > hi;
  s.below = s.min_deg < lo;
  if (!s.below) return s;
  s.forced = true;
  // The corner at v[i] is h's, next(h)'s, prev(h)'s from-vertex's.
  const std::array<HalfedgeHandle, 3> out = {h, mesh.next_halfedge_handle(h),
                                             mesh.prev_halfedge_handle(h)};
  for (int i = 0; i < 3 && s.forced; ++i) {
    s.forced = !(angle[i] < lo) || local::sector_angle_deg(mesh, out[i], o.feature_angle_deg) < lo;
  }
  s.boundary = mesh.is_boundary(v[0]) || mesh.is_boundary(v[1]) || mesh.is_boundary(v[2]);
  s.below_boundary_min = s.boundary && s.min_deg < lo_b;
  s.unmet = !s.forced && (!s.boundary || s.below_boundary_min);
  return s;
}

// Final counts against the working bound, per face; returns how many faces
// are unmet (see FaceState).
size_t count_left(const TriMesh& mesh, const LocalOptions& o, LocalReport& r) {
  r.obtuse_left = r.below_min_left = r.boundary_below_min = r.below_boundary_min = 0;
  r.forced_below_min = 0;
  r.min_angle_deg = 180;
  r.max_angle_deg = 0;
  size_t unmet = 0;
  for (auto f : mesh.faces()) {
    const FaceState s = face_state(mesh, f, o);
    r.min_angle_deg = std::min(r.min_angle_deg, s.min_deg);
    r.max_angle_deg = std::max(r.max_angle_deg, s.max_deg);
    r.obtuse_left += s.over;
    r.below_min_left += s.below;
    r.forced_below_min += s.forced;
    r.boundary_below_min += s.below && s.boundary;
    r.below_boundary_min += s.below_boundary_min;
    unmet += s.unmet;
  }
  if (mesh.n_faces() == 0) r.min_angle_deg = r.max_angle_deg = 0;
  r.bound_met = r.obtuse_left == 0 && unmet == 0;
  r.min_angle_out_of_reach = unmet > 0;
  return unmet;
}

// An input's mean edge length, as a multiple of the target's, within which
// an input already inside the bound is returned as is (face counts within
// about 0.64-1.56x of the target's).
constexpr std::array<double, 2> kAsIsLengths = {0.8, 1.25};

// Whether every triangle, as it will be stored, is inside the working bound
// [θmin + m, θmax - m]; stops at the first that is not (most inputs: within
// a few faces).
bool every_face_in_bound(const TriangleMesh& mesh, const LocalOptions& o) {
  const double lo = o.angles.min_angle_deg + o.angle_margin_deg;
  const double hi = o.angles.max_angle_deg - o.angle_margin_deg;
  for (const Triangle& t : mesh.triangles) {
    const Vec3 a = o.storage.round(mesh.positions[t[0]]), b = o.storage.round(mesh.positions[t[1]]),
               c = o.storage.round(mesh.positions[t[2]]);
    const double x = angle_deg(a, b, c), y = angle_deg(b, c, a), z = angle_deg(c, a, b);
    if (std::min({x, y, z}) < lo || std::max({x, y, z}) > hi) return false;
  }
  return true;
}

// An input already inside the bound, a clean oriented 2-manifold with edges
// about the target length, is its own best remesh: every vertex, feature
// and attribute as it was, Hausdorff 0. (A vertex-coloured 224-face sphere
// made in bound came back resampled at its own size, its colours off by
// 0.27 at the 95th percentile.)
bool in_bound_as_is(const TriangleMesh& input, const LocalOptions& o) {
  if (!every_face_in_bound(input, o)) return false;
  const MeshQuality q = measure_quality(input);
  if (q.non_manifold_edges > 0 || q.non_manifold_vertices > 0 ||
      q.inconsistently_oriented_edges > 0 || q.degenerate_faces > 0 || q.unreferenced_vertices > 0)
    return false;
  const double length =
      o.keep_size || o.target_edge_length == 0 ? q.edge_length.mean : o.target_edge_length;
  return q.edge_length.mean >= kAsIsLengths[0] * length &&
         q.edge_length.mean <= kAsIsLengths[1] * length;
}

// Where one run stands on the method's progress scale after its preparation (conversion,
// features, the input's tree: a fifth of a 2.2M-face run, where the bar stood at 0 for
// seconds), after the isotropic start (half of it) and after the repair rounds.
constexpr double kPreparedAt = 0.2, kIsotropicTo = 0.7, kRoundsTo = 0.95;

// The most the fallback's passes may evaluate together, in first-pass
// budgets: about what beetle's default run, the costliest shared input,
// spent without a limit (2.0M evaluations; 1.75M with it).
constexpr double kFallbackBudgets = 16;

// The least a fallback pass may evaluate (the first pass's is 50,000).
constexpr double kFallbackMinAttempts = 5000;

// One pass of repair rounds, with a budget of its own on the repairs it
// evaluates. Bound to the mesh and what it is measured against.
struct PassContext {
  TriMesh& mesh;
  OpenMesh::EPropHandleT<int32_t> curve;
  const AabbTree& surface;
  InputOrientation& orientation;
  const CurveProjector& curves;
  double length, attempt_budget;
  // All passes together, the fallback's included, stop past this many
  // repairs evaluated (LocalReport::attempts).
  double attempt_limit;
  const StopToken& stop;
  Release release;
  const TriangleMesh& input;
};

// Whether the call's time or its repairs are spent: the fallback's passes,
// each with a budget of its own, would otherwise add up without end on a
// mesh whose faces keep failing (beetle at [30°, 80°]: over 10 minutes).
bool spent(const PassContext& c, const LocalReport& r) {
  return c.stop.expired() || static_cast<double>(r.attempts) > c.attempt_limit;
}

// A pass stops when the time budget is spent; the first pass's (`first`)
// bad faces are the report's bad_initial; stalled and out_of_budget are the
// last pass's.
void run_pass(const PassContext& c, const LocalOptions& o, LocalReport& r, bool first) {
  const size_t bad_initial = r.bad_initial;
  r.stalled = r.out_of_budget = false;
  Rounds rounds(c.mesh, c.curve, c.surface, c.orientation, c.curves, o, c.length, c.release, r);
  const size_t attempts = r.attempts;
  // The fallback's passes work on what the first left: a floor made for a
  // whole mesh would let each spin for seconds on a part of a few faces.
  const double budget =
      first ? c.attempt_budget
            : std::max(kFallbackMinAttempts,
                       o.max_attempts_per_face * static_cast<double>(c.mesh.n_faces()));
  auto over_budget = [&] {
    return static_cast<double>(r.attempts - attempts) > budget || spent(c, r);
  };
  rounds.run(
      o.max_rounds,
      [&](int round, size_t) {
        // Bad faces fall roughly geometrically; report rounds on a saturating scale.
        c.stop.checkpoint(
            kIsotropicTo + (kRoundsTo - kIsotropicTo) * (1.0 - 1.0 / (1.0 + 0.1 * round)), "local");
        return !over_budget();
      },
      over_budget);
  if (!first) r.bad_initial = bad_initial;
}

// The faces over θmax - m (`over`), or else the unmet ones (FaceState).
std::vector<FaceHandle> faces_to_refine(const TriMesh& mesh, const LocalOptions& o, bool over) {
  std::vector<FaceHandle> faces;
  for (auto f : mesh.faces()) {
    const FaceState s = face_state(mesh, f, o);
    if (over ? s.over : s.unmet) faces.push_back(f);
  }
  return faces;
}

// What the fallback minimises, θmax first: faces over θmax, then unmet.
using Left = std::pair<size_t, size_t>;

Left left(const TriMesh& mesh, const LocalOptions& o) {
  LocalReport r;
  const size_t unmet = count_left(mesh, o, r);
  return {r.obtuse_left, unmet};
}

// The options the fallback measures against at θmin itself: θmin is asked of
// the faces at the boundary too (issue 15: only input-forced faces may stay
// below θmin); the rounds accept boundary_min_angle_deg there, and so does
// the report.
LocalOptions strict_options(const LocalOptions& options) {
  LocalOptions strict = options;
  strict.boundary_min_angle_deg = options.angles.min_angle_deg;
  return strict;
}

// Whether passes run since the mesh was `kept` leave less (`now` against
// `before`) and may keep what they did. Where letting features go costs
// (Release::when_many) and they did, the shape must stay close: no input
// vertex further from the mesh than from `kept` by more than
// kMaxReleaseShare of the diagonal (a cube at θmin 40° had its corners cut
// 16 % of its diagonal deep for its last few faces, where refining with
// its edges kept meets the bound) -- but for the `last_resort`, where fewer
// faces over θmax, the first promise, is worth whatever the shape pays.
bool keeps(const PassContext& c, const TriMesh& kept, Left now, Left before, bool released,
           bool last_resort) {
  if (!(now < before)) return false;
  if (!released || c.release == Release::always) return true;
  if (last_resort && now.first < before.first) return true;
  return largest_vertex_distance(c.input, c.mesh) <=
         largest_vertex_distance(c.input, kept) + kMaxReleaseShare * bbox_diagonal(c.input);
}

// Puts back the mesh and report from before passes whose result is not
// kept; what they cost stays counted.
void undo_passes(TriMesh& mesh, TriMesh&& kept, LocalReport& r, const LocalReport& kept_report) {
  mesh = std::move(kept);
  const size_t attempts = r.attempts;
  const int rounds = r.rounds, passes = r.fallback_passes;
  r = kept_report;
  r.attempts = attempts;
  r.rounds = rounds;
  r.fallback_passes = passes;
}

// Refines the faces over θmax (or, with none, the unmet ones): bisection,
// or with `region` the 1-to-4 of the region around them; then runs a pass.
// Keeps the result only if it leaves less than `before`, and says whether.
bool refine_pass(const PassContext& c, const LocalOptions& o, LocalReport& r, Left before,
                 bool region) {
  const std::vector<FaceHandle> faces = faces_to_refine(c.mesh, o, before.first > 0);
  TriMesh kept = c.mesh;
  const LocalReport kept_report = r;
  const size_t edges = region ? local::refine_around(c.mesh, c.curve, c.curves, faces)
                              : local::bisect_longest(c.mesh, c.curve, c.curves, faces);
  ++r.fallback_passes;
  run_pass(c, o, r, false);
  if (keeps(c, kept, left(c.mesh, o), before,
            r.released_feature_edges > kept_report.released_feature_edges, false)) {
    r.refined_edges += edges;
    return true;
  }
  undo_passes(c.mesh, std::move(kept), r, kept_report);
  return false;
}

// Steps of the fallback's θmin (degrees), below θmin itself.
constexpr std::array<double, 4> kFallbackMinSteps = {30, 20, 10, 0};
// Refinements at one θmin step.
constexpr int kRefineLevels = 3;

// Refinements at step o (θmin as the fallback asks it): while faces are
// over θmax, or with `at_min` (o's θmin is the user's) a few unmet, and
// θmin is within reach at o (few unmet faces), refine and run a pass.
void refine_levels(const PassContext& c, const LocalOptions& o, LocalReport& r, bool at_min) {
  for (int level = 0; level < kRefineLevels && !spent(c, r); ++level) {
    const Left now = left(c.mesh, o);
    if (now.first == 0 && (!at_min || now.second == 0)) return;
    if (!few(now.second, c.mesh.n_faces())) return;
    // Bisection first (it cuts the bad angles themselves), else the
    // region's 1-to-4 (more room around them, e.g. a cube's square face).
    if (!refine_pass(c, o, r, now, false) && !refine_pass(c, o, r, now, true)) return;
  }
}

// The fallback, once the first pass left faces over θmax, or a few below
// θmin (issue 15: no budget that gives up with the bound broken; issue 21:
// θmax first). At each θmin step, from θmin itself down to 0 (where no face
// can be below θmin and only θmax is asked), while faces are over θmax: if
// θmin is within reach at this step (few unmet faces), refine the region
// around them (more vertices where the rounds had none to move) and run a
// pass; otherwise, or when refining stops helping, the next, lower, step
// gives the repairs room. Once none is over θmax, a last pass asks θmin
// itself again (the repairs may lift the angles the lower steps let fall,
// never above θmax), and a few unmet faces left are refined the same way.
// Each refinement's pass is kept only if it leaves less (Left). The time
// budget stops it, as it stops the rounds.
void run_fallback(const PassContext& c, const LocalOptions& options, LocalReport& r) {
  const LocalOptions strict = strict_options(options);
  count_left(c.mesh, options, r);
  const size_t unmet = left(c.mesh, strict).second;
  r.fallback_min_angle_deg = options.angles.min_angle_deg;
  if (r.obtuse_left == 0 && (unmet == 0 || !few(unmet, c.mesh.n_faces()))) return;
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> steps = {options.angles.min_angle_deg};
  for (double s : kFallbackMinSteps) {
    if (s < steps.back()) steps.push_back(s);
  }
  for (size_t k = 0; k < steps.size() && !spent(c, r); ++k) {
    LocalOptions o = options;
    o.angles.min_angle_deg = steps[k];
    o.boundary_min_angle_deg = std::min(o.boundary_min_angle_deg, steps[k]);
    if (k > 0) {
      if (r.obtuse_left == 0) break;
      r.fallback_min_angle_deg = steps[k];
      ++r.fallback_passes;
      run_pass(c, o, r, false);
    }
    refine_levels(c, k == 0 ? strict : o, r, k == 0);
    count_left(c.mesh, options, r);
  }
  if (r.fallback_min_angle_deg < options.angles.min_angle_deg && !spent(c, r)) {
    ++r.fallback_passes;
    run_pass(c, options, r, false);
    refine_levels(c, strict, r, true);
    count_left(c.mesh, options, r);
  }
  r.fallback_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The last resort, once the rounds and the fallback kept the features
// (Release::when_many) and still left faces over θmax or below θmin next to
// them: a pass that lets them go where it stalls, and the fallback again
// after it, kept as `keeps` says.
void run_releasing(const PassContext& c, const LocalOptions& options, LocalReport& r) {
  const LocalOptions strict = strict_options(options);
  const Left before = left(c.mesh, strict);
  if (c.release == Release::always || before == Left{0, 0} || spent(c, r)) return;
  std::vector<FaceHandle> faces = faces_to_refine(c.mesh, strict, true);
  const std::vector<FaceHandle> unmet = faces_to_refine(c.mesh, strict, false);
  faces.insert(faces.end(), unmet.begin(), unmet.end());
  if (!feature_edge_at(c.mesh, c.curve, faces)) return;
  const auto start = std::chrono::steady_clock::now();
  TriMesh kept = c.mesh;
  const LocalReport kept_report = r;
  PassContext releasing = c;
  releasing.release = Release::always;
  ++r.fallback_passes;
  run_pass(releasing, options, r, false);
  run_fallback(releasing, options, r);
  const bool better = keeps(c, kept, left(c.mesh, strict), before,
                            r.released_feature_edges > kept_report.released_feature_edges, true);
  if (!better) undo_passes(c.mesh, std::move(kept), r, kept_report);
  r.fallback_ms =
      kept_report.fallback_ms +
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// --- parts thinner than the target edge ------------------------------------

// The faces of each connected component of m (faces joined through shared
// vertices), in order of their first face.
std::vector<std::vector<uint32_t>> component_faces(const TriangleMesh& m) {
  std::vector<uint32_t> parent(m.positions.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<uint32_t>(i);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Triangle& t : m.triangles) {
    for (int k = 1; k < 3; ++k) {
      const uint32_t a = find(t[0]), b = find(t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> index(m.positions.size(), -1);
  std::vector<std::vector<uint32_t>> parts;
  for (size_t f = 0; f < m.triangles.size(); ++f) {
    const uint32_t root = find(m.triangles[f][0]);
    if (index[root] < 0) {
      index[root] = static_cast<int>(parts.size());
      parts.emplace_back();
    }
    parts[static_cast<size_t>(index[root])].push_back(static_cast<uint32_t>(f));
  }
  return parts;
}

TriangleMesh sub_mesh(const TriangleMesh& m, const std::vector<uint32_t>& faces) {
  TriangleMesh out;
  std::vector<uint32_t> map(m.positions.size(), UINT32_MAX);
  for (uint32_t f : faces) {
    Triangle t = m.triangles[f];
    for (uint32_t& v : t) {
      if (map[v] == UINT32_MAX) {
        map[v] = static_cast<uint32_t>(out.positions.size());
        out.positions.push_back(m.positions[v]);
      }
      v = map[v];
    }
    out.triangles.push_back(t);
  }
  return out;
}

// The target length a part gets from its own dimensions: a quarter of the
// square root of its area (a sheet a few L across, e.g. a fin a repair cut
// off, gets vertices inside, without which its faces cannot move), and if
// it is closed its thickness 3V/A (r for a ball, 1.5 r for a tube: a chain
// link, a handle), when these are shorter than L.
double own_length(const TriangleMesh& part, double length) {
  double area = 0, volume = 0;
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (const Triangle& t : part.triangles) {
    const Vec3 &a = part.positions[t[0]], &b = part.positions[t[1]], &c = part.positions[t[2]];
    area += 0.5 * ((b - a) % (c - a)).norm();
    volume += (a | (b % c)) / 6.0;
    for (int i = 0; i < 3; ++i) ++edges[std::minmax(t[i], t[(i + 1) % 3])];
  }
  if (!(area > 0)) return length;
  double own = std::sqrt(area) / 4;
  const bool closed =
      std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
  if (closed && std::abs(volume) > 0) own = std::min(own, 3 * std::abs(volume) / area);
  return std::min(length, own);
}

// The report's warnings on what the counts say (count_left).
void add_warnings(const LocalOptions& options, LocalReport& r) {
  const double boundary_min =
      std::min(options.boundary_min_angle_deg, options.angles.min_angle_deg);
  if (!r.bound_met) {
    std::ostringstream w;
    w << "angle bound not met: " << r.obtuse_left << " faces over "
      << options.angles.max_angle_deg - options.angle_margin_deg << "°, " << r.below_min_left
      << " below " << options.angles.min_angle_deg + options.angle_margin_deg << "° ("
      << r.boundary_below_min << " touching the boundary, " << r.below_boundary_min
      << " of them below " << boundary_min << "°) after " << r.rounds << " rounds"
      << (r.out_of_budget ? " (budget ran out)"
          : r.stalled     ? " (stalled)"
                          : "");
    if (r.obtuse_left == 0 && r.min_angle_out_of_reach) {
      w << ": θmin " << options.angles.min_angle_deg << "° was out of reach within θmax "
        << options.angles.max_angle_deg << "° (smallest angle reached " << r.min_angle_deg
        << "°; none over θmax)";
    }
    r.warnings.push_back(w.str());
  } else if (r.boundary_below_min > r.forced_below_min) {
    std::ostringstream w;
    w << r.boundary_below_min << " faces touching the boundary have an angle below "
      << options.angles.min_angle_deg << "° (all >= " << boundary_min << "°)";
    r.warnings.push_back(w.str());
  }
  if (r.forced_below_min > 0) {
    std::ostringstream w;
    w << r.forced_below_min << " faces are below " << options.angles.min_angle_deg
      << "° at boundary or feature corners of the input sharper than that (forced)";
    r.warnings.push_back(w.str());
  }
  if (r.fallback_passes > 0) {
    std::ostringstream w;
    w << "fallback: " << r.fallback_passes
      << " passes after the rounds left faces over θmax or below θmin (" << r.refined_edges
      << " edges refined, θmin lowered to " << r.fallback_min_angle_deg << "°), " << r.fallback_ms
      << " ms";
    r.warnings.push_back(w.str());
  }
}

// How the warning of remesh_retrying starts.
constexpr std::string_view kRestartWarning = "the run at the target edge left ";

// Adds the report of one part to the whole's (but its warnings: the
// whole's are made from the whole's counts).
void add_part(LocalReport& r, const LocalReport& p) {
  IsotropicReport& i = r.isotropic;
  i.iterations = std::max(i.iterations, p.isotropic.iterations);
  i.splits += p.isotropic.splits;
  i.collapses += p.isotropic.collapses;
  i.flips += p.isotropic.flips;
  i.feature_edges += p.isotropic.feature_edges;
  i.pruned_feature_edges += p.isotropic.pruned_feature_edges;
  i.boundary_edges += p.isotropic.boundary_edges;
  i.seam_edges += p.isotropic.seam_edges;
  i.corners += p.isotropic.corners;
  i.rejected_moves += p.isotropic.rejected_moves;
  i.warnings.insert(i.warnings.end(), p.isotropic.warnings.begin(), p.isotropic.warnings.end());
  r.rounds = std::max(r.rounds, p.rounds);
  r.bad_initial += p.bad_initial;
  r.flips += p.flips;
  r.relocations += p.relocations;
  r.splits += p.splits;
  r.collapses += p.collapses;
  r.split_relaxations += p.split_relaxations;
  r.smoothing_moves += p.smoothing_moves;
  r.attempts += p.attempts;
  r.released_feature_edges += p.released_feature_edges;
  r.stalled = r.stalled || p.stalled;
  r.out_of_budget = r.out_of_budget || p.out_of_budget;
  r.fallback_passes += p.fallback_passes;
  r.refined_edges += p.refined_edges;
  if (p.fallback_passes > 0) {
    r.fallback_min_angle_deg = std::min(r.fallback_min_angle_deg, p.fallback_min_angle_deg);
  }
  r.fallback_ms += p.fallback_ms;
  r.restarts += p.restarts;
  // A part's own warnings are left out (the whole's are made from the
  // whole's counts), but that it was run again is said.
  for (const std::string& w : p.warnings)
    if (p.restarts > 0 && w.starts_with(kRestartWarning)) r.warnings.push_back(w);
}

// Adds what a part's remesh cost to the whole's report where the remesh is
// not what is kept (as undo_passes keeps it): its repairs evaluated, rounds,
// fallback passes and time.
void add_cost(LocalReport& r, const LocalReport& p) {
  r.attempts += p.attempts;
  r.rounds = std::max(r.rounds, p.rounds);
  r.fallback_passes += p.fallback_passes;
  if (p.fallback_passes > 0) {
    r.fallback_min_angle_deg = std::min(r.fallback_min_angle_deg, p.fallback_min_angle_deg);
  }
  r.fallback_ms += p.fallback_ms;
}

// One run of the method on `input` as one piece: the isotropic start, the
// first pass of repairs, the fallback and the last resort.
TriangleMesh remesh_once(const TriangleMesh& input, const LocalOptions& options,
                         const StopToken& stop, LocalReport& r) {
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

  stop.checkpoint(0.05, "local");
  const FeatureSet features = detect_features(mesh, {.feature_angle_deg = options.feature_angle_deg,
                                                     .min_curve_length = length,
                                                     .seams = options.seams});
  const CurveProjector curves(mesh, features);
  stop.checkpoint(0.1, "local");
  const AabbTree surface(input, options.parallelism);
  stop.checkpoint(0.15, "local");
  const auto curve = start_remeshing(mesh, features, length,
                                     !options.keep_size && options.isotropic_iterations > 0);
  stop.checkpoint(kPreparedAt, "local");

  if (!options.keep_size && options.isotropic_iterations > 0) {
    const IsotropicOptions iso{.target_edge_length = length,
                               .iterations = options.isotropic_iterations,
                               .feature_angle_deg = options.feature_angle_deg,
                               .parallelism = options.parallelism};
    r.isotropic.feature_edges = features.feature_edges;
    r.isotropic.pruned_feature_edges = features.pruned_edges;
    r.isotropic.boundary_edges = features.boundary_edges;
    r.isotropic.seam_edges = features.seam_edges;
    r.isotropic.corners = features.corners;
    remesh_isotropic_in_place(mesh, curve, surface, curves, iso,
                              stop.part(kPreparedAt, kIsotropicTo), r.isotropic);
  }

  stop.checkpoint(kIsotropicTo, "local");
  const double attempt_budget =
      std::max(50000.0, options.max_attempts_per_face * static_cast<double>(mesh.n_faces()));
  InputOrientation orientation(input, surface, kOrientationRadius * length);
  const PassContext pass{mesh,           curve,
                         surface,        orientation,
                         curves,         length,
                         attempt_budget, (1 + kFallbackBudgets) * attempt_budget,
                         stop,           release_policy(input, length),
                         input};
  run_pass(pass, options, r, true);
  run_fallback(pass, options, r);
  run_releasing(pass, options, r);
  stop.checkpoint(kRoundsTo, "local");
  count_left(mesh, options, r);
  add_warnings(options, r);
  return from_openmesh(mesh);
}

// Target lengths, as multiples of the asked one, of the runs made again when
// a run leaves faces over θmax. Where a run ends is sensitive to where the
// isotropic start put its vertices: a three-face fin that a repair cut off
// the dirty beetle ended with 0, 3 or 6 faces over 90° (up to 110.8°) at
// lengths 1 % apart; another start, not more effort on the same one (four
// times the fallback's work changed nothing there), is what finds a mesh
// within θmax.
constexpr std::array<double, 4> kRetryLengths = {0.9, 1.1, 0.8, 1.25};

// remesh_once, and while a few faces are left over θmax (the first promise)
// and the time lasts, again from other isotropic starts (kRetryLengths);
// keeps the run that leaves the least (Left: faces over θmax, then unmet).
TriangleMesh remesh_retrying(const TriangleMesh& input, const LocalOptions& options,
                             const StopToken& stop, LocalReport& r) {
  TriangleMesh best = remesh_once(input, options, stop, r);
  // Many faces over θmax (θmax out of reach, e.g. acute bounds on a dirty
  // mesh) are not a matter of the start: the runs would only multiply the time.
  if (r.obtuse_left == 0 || !few(r.obtuse_left, best.triangles.size()) || options.keep_size ||
      options.isotropic_iterations == 0)
    return best;
  const LocalOptions strict = strict_options(options);
  auto left_of = [&](const TriangleMesh& m) { return left(to_openmesh(m), strict); };
  Left best_left = left_of(best);
  const size_t first_over = r.obtuse_left;
  size_t attempts = r.attempts;
  double chosen = 1;
  int restarts = 0;
  for (double k : kRetryLengths) {
    if (best_left.first == 0 || stop.expired()) break;
    ++restarts;
    LocalOptions o = options;
    o.target_edge_length = k * options.target_edge_length;
    LocalReport p;
    TriangleMesh m = remesh_once(input, o, stop, p);
    attempts += p.attempts;
    const Left now = left_of(m);
    if (now < best_left) {
      best = std::move(m);
      best_left = now;
      r = std::move(p);
      chosen = k;
    }
  }
  r.attempts = attempts;
  r.restarts = restarts;
  std::ostringstream w;
  w << kRestartWarning << first_over << " faces over θmax: ";
  if (chosen == 1) {
    w << "runs from other isotropic starts did no better";
  } else {
    w << "kept the run at " << chosen << " x the target edge (" << r.obtuse_left << " over θmax)";
  }
  r.warnings.push_back(w.str());
  return best;
}

// Parts of at most this many faces, thinner than the target edge, are also
// built from their own faces (local/altitude_split.h): the pieces a repair
// cuts off a dirty mesh at its non-manifold edges (1-4 faces on the beetle).
constexpr size_t kMaxBuiltFaces = 32;

// A small part built from its own faces, each face over θmax - m split at
// the foot of its largest corner's altitude (a cascade of at most a few
// splits per face).
TriangleMesh build_part(const TriangleMesh& part, const LocalOptions& o) {
  return local::altitude_split(part, o.angles.max_angle_deg - o.angle_margin_deg, o.storage,
                               8 + 4 * part.triangles.size());
}

}  // namespace

TriangleMesh remesh_local(const TriangleMesh& input, const LocalOptions& options,
                          const StopToken& stop, LocalReport* report) {
  validate(options);
  LocalReport local;
  LocalReport& r = report ? *report : local;
  r = {};
  if (input.triangles.empty()) return {};
  if (in_bound_as_is(input, options)) {
    count_left(to_openmesh(input), options, r);
    r.warnings.push_back(
        "the input is already inside the bound at the target size: returned as is");
    return input;
  }
  // Parts thinner than the target edge (issue 15) are remeshed apart, each
  // at the length of its own dimensions (or, small, built from their own
  // faces where that leaves less); the rest together, as before.
  if (!options.keep_size) {
    const std::vector<std::vector<uint32_t>> parts = component_faces(input);
    std::vector<uint32_t> rest;
    std::vector<std::pair<TriangleMesh, double>> thin;
    for (const std::vector<uint32_t>& faces : parts) {
      if (parts.size() == 1) break;
      TriangleMesh part = sub_mesh(input, faces);
      const double own = own_length(part, options.target_edge_length);
      if (own < options.target_edge_length) {
        thin.emplace_back(std::move(part), own);
      } else {
        rest.insert(rest.end(), faces.begin(), faces.end());
      }
    }
    if (!thin.empty()) {
      if (!rest.empty()) thin.emplace_back(sub_mesh(input, rest), options.target_edge_length);
      TriangleMesh out;
      r.fallback_min_angle_deg = options.angles.min_angle_deg;
      const size_t n_thin = thin.size() - (rest.empty() ? 0 : 1);
      size_t built = 0, built_only = 0;
      for (size_t i = 0; i < thin.size(); ++i) {
        LocalOptions o = options;
        o.target_edge_length = thin[i].second;
        const bool small = i < n_thin && thin[i].first.triangles.size() <= kMaxBuiltFaces;
        TriangleMesh part = small ? build_part(thin[i].first, options) : TriangleMesh{};
        const Left part_left = small ? left(to_openmesh(part), strict_options(options)) : Left{};
        if (small && part_left == Left{0, 0}) {
          ++built, ++built_only;
          append(out, part);
          continue;
        }
        LocalReport p;
        TriangleMesh remeshed = remesh_local(thin[i].first, o, stop, &p);
        if (small && part_left < left(to_openmesh(remeshed), strict_options(options))) {
          ++built;
          append(out, part);
          add_cost(r, p);
          continue;
        }
        append(out, remeshed);
        add_part(r, p);
      }
      count_left(to_openmesh(out), options, r);
      add_warnings(options, r);
      std::ostringstream w;
      w << n_thin << " parts thinner than the target edge remeshed at their own length (down to "
        << std::min_element(thin.begin(), thin.end(),
                            [](const auto& x, const auto& y) { return x.second < y.second; })
               ->second
        << ")";
      if (built > 0) {
        w << ", " << built << " of them built instead from their own faces split at altitude feet ("
          << built_only << " not remeshed: inside the bound as built)";
      }
      r.warnings.push_back(w.str());
      return out;
    }
  }

  return remesh_retrying(input, options, stop, r);
}

std::ostream& operator<<(std::ostream& os, const LocalReport& r) {
  os << r.isotropic << "; local: " << r.rounds << " rounds, " << r.bad_initial
     << " bad faces at start, " << r.flips << " flips, " << r.relocations << " relocations, "
     << r.smoothing_moves << " smoothing moves, " << r.splits << " splits, " << r.collapses
     << " collapses (" << r.attempts << " evaluated); left: " << r.obtuse_left << " obtuse, "
     << r.below_min_left << " below min (" << r.boundary_below_min << " at the boundary, "
     << r.below_boundary_min << " below the boundary bound, " << r.forced_below_min
     << " forced); angles [" << r.min_angle_deg << "°, " << r.max_angle_deg << "°]"
     << (r.stalled ? ", stalled" : "") << (r.out_of_budget ? ", out of budget" : "");
  for (const std::string& w : r.warnings) os << "; " << w;
  return os;
}

}  // namespace nonobtuse
