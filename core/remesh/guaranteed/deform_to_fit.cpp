// Seed 002 moves the vertex of highest gain first with a global priority
// queue. Here each pass ranks the vertices once by the gain they reached in
// the previous pass and recomputes each move fresh when its turn comes: the
// same greedy order up to staleness within a pass, at one QP per visit
// instead of one per neighbour of every move.
#include "remesh/guaranteed/deform_to_fit.h"

#include "mesh/ring_sweep.h"
#include "parallel/parallel_for.h"
#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <ostream>

namespace nonobtuse {
namespace {

struct Ring {
  std::vector<Vec3> points;
  Vec3 centroid{0, 0, 0};
  Vec3 normal{0, 0, 0};  // area-weighted, unit (zero if degenerate)
  double mean_edge = 0;
};

bool gather_ring(const TriMesh& mesh, TriMesh::VertexHandle v, Ring& ring) {
  ring.points.clear();
  if (mesh.is_boundary(v)) return false;
  for (auto w : mesh.vv_range(v)) ring.points.push_back(mesh.point(w));
  const size_t k = ring.points.size();
  if (k < 3) return false;
  const Vec3& c = mesh.point(v);
  ring.centroid = Vec3(0, 0, 0);
  ring.normal = Vec3(0, 0, 0);
  ring.mean_edge = 0;
  for (size_t i = 0; i < k; ++i) {
    ring.centroid += ring.points[i];
    ring.mean_edge += (ring.points[i] - c).norm();
    ring.normal += (ring.points[i] - c) % (ring.points[(i + 1) % k] - c);
  }
  ring.centroid /= double(k);
  ring.mean_edge /= double(k);
  const double len = ring.normal.norm();
  ring.normal = len > 0 ? Vec3(ring.normal / len) : Vec3(0, 0, 0);
  return true;
}

// A vertex's move: to `to` with `gain` > 0, or none (rejected when every
// step back along the minimiser still broke the bound).
struct Move {
  double gain = 0;
  Vec3 to{0, 0, 0};
  bool rejected = false;
};

// Minimises 0.5 d^T H d + g^T d over the feasible region of `from`'s ring
// (d = x - from), then rounds and checks the move exactly, backing off
// along the step when rounding or the linearisation's limits bite. Reads
// nothing but its arguments: the same ring gives the same move on any thread.
Move plan_move(const Vec3& from, const Ring& ring, const Eigen::Matrix3d& H,
               const Eigen::Vector3d& g, double min_gain, const DeformOptions& o) {
  const Eigen::Vector3d d =
      feasible_step(from, ring.points, H, g, {.min_angle_deg = o.bound.min_angle_deg});
  for (double t : {1.0, 0.5, 0.25}) {
    const Eigen::Vector3d dt = t * d;
    const double gain = -(0.5 * dt.dot(H * dt) + g.dot(dt));
    if (!(gain > min_gain)) return {};
    const Vec3 to = round_to_float(from + to_vec3(dt));
    if (to == from) return {};
    if (fan_move_ok(from, to, ring.points, true, o.bound)) return {.gain = gain, .to = to};
  }
  return {.rejected = true};
}

}  // namespace

DeformReport& DeformReport::operator+=(const DeformReport& o) {
  moves += o.moves;
  rejected += o.rejected;
  evaluations += o.evaluations;
  passes += o.passes;
  stopped = stopped || o.stopped;
  return *this;
}

namespace {

// What a vertex is fitted to, found before its pass: its own position is
// all it depends on, and only the vertex itself moves it.
struct FitTerm {
  Quadric q;
  uint32_t triangle = SurfaceFit::kNoHint;  // the closest input triangle; kNoHint if targeted
};

FitTerm fit_term(const TriMesh& mesh, TriMesh::VertexHandle v, const SurfaceFit& fit,
                 const DeformOptions& o, uint32_t hint) {
  FitTerm term;
  Vec3 target;
  if (o.feature_target && o.feature_target(v.idx(), mesh.point(v), &target)) {
    term.q.A = Eigen::Matrix3d::Identity();
    term.q.b = to_eigen(target);
    term.q.c = term.q.b.squaredNorm();
  } else {
    ClosestPoint cp;
    term.q = fit.quadric_near(mesh.point(v), &cp, hint);
    term.triangle = cp.triangle;
  }
  return term;
}

// The fit move of x with ring `ring` towards `q`. Smoothness acts
// tangentially only (seed 002's |x - C|^2 also pulls towards the centroid
// along the normal, which shrinks curved parts and fights the fit); a small
// isotropic part keeps H definite.
Move plan_fit_move(const Vec3& position, const Ring& ring, const Quadric& q,
                   const DeformOptions& o) {
  const double alpha = o.alpha;
  const Eigen::Vector3d x = to_eigen(position);
  const Eigen::Vector3d n = to_eigen(ring.normal);
  const Eigen::Matrix3d P =
      Eigen::Matrix3d::Identity() - n * n.transpose() + 1e-3 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d H = 2 * (alpha * q.A + (1 - alpha) * P);
  const Eigen::Vector3d g =
      2 * (alpha * (q.A * x - q.b) + (1 - alpha) * P * (x - to_eigen(ring.centroid)));
  return plan_move(position, ring, H, g, o.min_gain * ring.mean_edge * ring.mean_edge, o);
}

constexpr size_t kFitGrain = 256;
constexpr size_t kSweepGrain = 8;  // vertices per chunk of a level: each is one QP
// Levels smaller than this on average run as one sequential sweep.
constexpr size_t kMinLevelSize = 4 * kSweepGrain;

// What one vertex's turn in a sweep did, for the counts and the next pass.
struct Turn {
  bool evaluated = false;  // it had an interior ring
  Move move;
};

// Adds the turns to the report; applied moves were set already.
void count_turns(const std::vector<Turn>& turns, DeformReport& r) {
  for (const Turn& t : turns) {
    if (!t.evaluated) continue;
    ++r.evaluations;
    if (t.move.gain > 0)
      ++r.moves;
    else if (t.move.rejected)
      ++r.rejected;
  }
}

}  // namespace

void deform_to_fit(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& o,
                   DeformReport* report, const std::vector<uint32_t>* seeds) {
  DeformReport r;
  const size_t n = mesh.n_vertices();
  std::vector<double> priority(n, std::numeric_limits<double>::infinity());
  std::vector<char> active(n, seeds ? 0 : 1), next(n, 0);
  if (seeds) {
    for (uint32_t s : *seeds) {
      const TriMesh::VertexHandle v{int(s)};
      active[s] = 1;
      for (auto w : mesh.vv_range(v)) active[w.idx()] = 1;
    }
  }
  std::vector<uint32_t> order, items;
  std::vector<size_t> level_begin;
  std::vector<Turn> turns;
  // The input triangle closest to each vertex when it was last fitted, or
  // to a neighbour: moves are small, so it bounds the next search tightly.
  // Any hint gives the same term. A vertex writes its own only, and reads
  // its ring's, which no vertex of its level writes.
  std::vector<uint32_t> near(n, SurfaceFit::kNoHint);
  auto hint_for = [&](TriMesh::VertexHandle v) {
    if (near[v.idx()] != SurfaceFit::kNoHint) return near[v.idx()];
    for (auto w : mesh.vv_range(v))
      if (near[w.idx()] != SurfaceFit::kNoHint) return near[w.idx()];
    return SurfaceFit::kNoHint;
  };
  std::atomic<bool> stopped{false};
  for (int pass = 0; pass < o.max_passes; ++pass) {
    order.clear();
    for (uint32_t i = 0; i < n; ++i)
      if (active[i] && !mesh.is_boundary(TriMesh::VertexHandle(int(i)))) order.push_back(i);
    if (order.empty()) break;
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return priority[a] > priority[b]; });
    std::fill(next.begin(), next.end(), 0);
    ++r.passes;
    // The greedy sweep over `order`, run in levels (ring_sweep.h): the same
    // moves as one after the other. A vertex's position at its turn is its
    // position at the pass's start (only its own turn moves it), and so is
    // its fit term.
    const Parallelism threads =
        ring_sweep_levels(mesh, order, o.parallelism, kMinLevelSize, items, level_begin);
    turns.assign(order.size(), Turn{});
    parallel_levels(level_begin, kSweepGrain, threads, [&](size_t begin, size_t end) {
      if (o.stop && o.stop->expired()) stopped = true;
      if (stopped.load(std::memory_order_relaxed)) return;
      Ring ring;
      for (size_t k = begin; k < end; ++k) {
        const uint32_t i = items[k];
        const TriMesh::VertexHandle v{int(order[i])};
        const FitTerm term = fit_term(mesh, v, fit, o, hint_for(v));
        if (term.triangle != SurfaceFit::kNoHint) near[v.idx()] = term.triangle;
        if (!gather_ring(mesh, v, ring)) continue;
        Turn& turn = turns[i];
        turn.evaluated = true;
        turn.move = plan_fit_move(mesh.point(v), ring, term.q, o);
        if (turn.move.gain > 0) mesh.set_point(v, turn.move.to);
      }
    });
    count_turns(turns, r);
    for (size_t i = 0; i < order.size(); ++i) {
      const TriMesh::VertexHandle v{int(order[i])};
      priority[v.idx()] = turns[i].move.gain;
      if (turns[i].move.gain > 0) {
        next[v.idx()] = 1;
        for (auto w : mesh.vv_range(v)) next[w.idx()] = 1;
      }
    }
    if (stopped) {
      r.stopped = true;
      break;
    }
    active.swap(next);
  }
  if (report) *report += r;
}

namespace {

// Flipping a -- b, the edge shared by (b, a, c) and (a, b, d) (counter-
// clockwise), gives (c, b, d) and (d, a, c): in bound with the margin, and
// each new normal within 60° of the old pair's.
bool flip_keeps_bound(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                      const RingCheckOptions& bound) {
  if (!fan_in_bound(c, {b, d}, false, bound) || !fan_in_bound(d, {a, c}, false, bound))
    return false;
  const Vec3 n_old = (a - b) % (c - b) + (b - a) % (d - a);
  const Vec3 n1 = (b - c) % (d - c), n2 = (a - d) % (c - d);
  return (n1 | n_old) > 0.5 * n1.norm() * n_old.norm() &&
         (n2 | n_old) > 0.5 * n2.norm() * n_old.norm();
}

void add_quad(const TriMesh& mesh, TriMesh::EdgeHandle e, std::vector<uint32_t>* touched) {
  if (!touched) return;
  for (int i = 0; i < 2; ++i) {
    const auto h = mesh.halfedge_handle(e, i);
    touched->push_back(uint32_t(mesh.to_vertex_handle(h).idx()));
    touched->push_back(uint32_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx()));
  }
}

}  // namespace

size_t fit_flips(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& o, int passes,
                 std::vector<uint32_t>* touched) {
  size_t flips = 0;
  const AabbTree& tree = fit.tree();
  // Each pass's distances are found before it, for every edge at once: an
  // edge keeps its ends until its own turn (a flip changes only the edge
  // flipped), and its opposite corners too unless a flip next to it came
  // first, when the other diagonal's is found again.
  struct Distances {
    double now = 0;       // squared, of the edge's midpoint
    int c = -1, d = -1;   // the opposite corners when it was found
    bool closer = false;  // the other diagonal's midpoint gains
  };
  std::vector<Distances> found;
  auto corners = [&](TriMesh::EdgeHandle e, int& c, int& d) {
    c = mesh.to_vertex_handle(mesh.next_halfedge_handle(mesh.halfedge_handle(e, 0))).idx();
    d = mesh.to_vertex_handle(mesh.next_halfedge_handle(mesh.halfedge_handle(e, 1))).idx();
  };
  // A clear gain only (a factor 2 in squared distance), so that flips never
  // cycle within a pass and noise-level differences do nothing. Bounded by
  // what would count as a gain: the search stops early.
  auto closer = [&](int c, int d, double now) {
    const Vec3 m =
        0.5 * (mesh.point(TriMesh::VertexHandle(c)) + mesh.point(TriMesh::VertexHandle(d)));
    return tree.closest_point(m, 0.5 * now).sqr_distance < 0.5 * now;
  };
  for (int pass = 0; pass < passes; ++pass) {
    found.assign(mesh.n_edges(), Distances{});
    parallel_chunks(mesh.n_edges(), kFitGrain, o.parallelism,
                    [&](size_t, size_t begin, size_t end) {
                      for (size_t i = begin; i < end; ++i) {
                        const TriMesh::EdgeHandle e{int(i)};
                        if (mesh.is_boundary(e)) continue;
                        Distances& f = found[i];
                        const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
                        f.now = tree.closest_point(0.5 * (mesh.point(mesh.to_vertex_handle(h0)) +
                                                          mesh.point(mesh.to_vertex_handle(h1))))
                                    .sqr_distance;
                        if (f.now == 0) continue;
                        corners(e, f.c, f.d);
                        f.closer = closer(f.c, f.d, f.now);
                      }
                    });
    size_t flipped = 0;
    for (auto e : mesh.edges()) {
      if (o.stop && (e.idx() & 1023) == 0 && o.stop->expired()) return flips + flipped;
      if (mesh.is_boundary(e) || !mesh.is_flip_ok(e)) continue;
      const Distances& f = found[size_t(e.idx())];
      if (f.now == 0) continue;
      int c = -1, d = -1;
      corners(e, c, d);
      if (!(c == f.c && d == f.d ? f.closer : closer(c, d, f.now))) continue;
      const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      // Faces (b, a, c) and (a, b, d), counter-clockwise.
      const Vec3 a = mesh.point(mesh.to_vertex_handle(h0)),
                 b = mesh.point(mesh.to_vertex_handle(h1));
      if (!flip_keeps_bound(a, b, mesh.point(TriMesh::VertexHandle(c)),
                            mesh.point(TriMesh::VertexHandle(d)), o.bound))
        continue;
      add_quad(mesh, e, touched);
      mesh.flip(e);
      ++flipped;
    }
    flips += flipped;
    if (flipped == 0) break;
  }
  return flips;
}

size_t valence_flips(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& o,
                     double min_distance, std::vector<uint32_t>* touched) {
  const AabbTree& tree = fit.tree();
  size_t flips = 0;
  std::vector<TriMesh::VertexHandle> ring;
  std::vector<Vec3> points, new_points;
  // Only a vertex's own turn moves it: where each is now is where it is at
  // its turn, so the closest points are found for all of them at once
  // (those earlier flips bring down to valence 5 find theirs at their turn).
  std::vector<ClosestPoint> closest(mesh.n_vertices());
  parallel_chunks(mesh.n_vertices(), kFitGrain, o.parallelism,
                  [&](size_t, size_t begin, size_t end) {
                    for (size_t i = begin; i < end; ++i) {
                      const TriMesh::VertexHandle v{int(i)};
                      if (!mesh.is_boundary(v) && mesh.valence(v) <= 5)
                        closest[i] = tree.closest_point(mesh.point(v));
                    }
                  });
  for (auto v : mesh.vertices()) {
    if (o.stop && (v.idx() & 1023) == 0 && o.stop->expired()) break;
    if (mesh.is_boundary(v) || mesh.valence(v) > 5) continue;
    const Vec3 x = mesh.point(v);
    // A vertex with a target of its own (a feature curve or corner) is
    // measured against it, not against the surface.
    Vec3 target;
    const bool targeted = o.feature_target && o.feature_target(v.idx(), x, &target);
    const ClosestPoint& found = closest[size_t(v.idx())];
    const ClosestPoint cp = std::isfinite(found.sqr_distance) ? found : tree.closest_point(x);
    const double start2 = targeted ? (x - target).sqrnorm() : cp.sqr_distance;
    if (!(start2 > min_distance * min_distance)) continue;
    auto distance2 = [&](const Vec3& y) {
      return targeted ? (y - target).sqrnorm() : tree.closest_point(y).sqr_distance;
    };
    ring.clear();
    points.clear();
    for (auto w : mesh.vv_range(v)) {
      ring.push_back(w);
      points.push_back(mesh.point(w));
    }
    const size_t k = ring.size();
    Vec3 old_normal(0, 0, 0);
    for (size_t i = 0; i < k; ++i) old_normal += (points[i] - x) % (points[(i + 1) % k] - x);
    // The new fan with v at y: in bound and every face within 60° of the old
    // fan's mean orientation.
    auto fan_ok = [&](const Vec3& y) {
      if (!fan_in_bound(y, new_points, true, o.bound)) return false;
      for (size_t i = 0; i < new_points.size(); ++i) {
        const Vec3 n = (new_points[i] - y) % (new_points[(i + 1) % new_points.size()] - y);
        if ((n | old_normal) <= 0.5 * n.norm() * old_normal.norm()) return false;
      }
      return true;
    };
    TriMesh::EdgeHandle best;
    Vec3 best_position = x;
    double best_distance = std::numeric_limits<double>::infinity();
    // The link edge of each face (v, a, b) and the face (b, a, c) beyond it.
    for (auto h : mesh.voh_range(v)) {
      const auto link = mesh.next_halfedge_handle(h);
      const auto e = mesh.edge_handle(link);
      if (mesh.is_boundary(e) || !mesh.is_flip_ok(e)) continue;
      const auto a = mesh.to_vertex_handle(h), b = mesh.to_vertex_handle(link);
      if (mesh.valence(a) <= 4 || mesh.valence(b) <= 4) continue;
      const auto c =
          mesh.to_vertex_handle(mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(link)));
      // c joins the ring between a and b.
      const size_t ia = size_t(std::find(ring.begin(), ring.end(), a) - ring.begin());
      const size_t ib = size_t(std::find(ring.begin(), ring.end(), b) - ring.begin());
      if (ia == k || ib == k) continue;
      const size_t after = (ia + 1) % k == ib ? ia : ib;  // c goes after this one
      new_points.assign(points.begin(), points.begin() + after + 1);
      new_points.push_back(mesh.point(c));
      new_points.insert(new_points.end(), points.begin() + after + 1, points.end());
      // The flip alone, or with v moved part or all of the way onto the
      // input: its new fan has room the old one had not.
      Vec3 centroid(0, 0, 0);
      for (const Vec3& p : new_points) centroid += p;
      centroid /= double(new_points.size());
      const Vec3 onto = targeted ? target : cp.point;
      for (const Vec3& y :
           {x, Vec3(0.5 * (x + onto)), onto, centroid, tree.closest_point(centroid).point}) {
        const Vec3 yr = round_to_float(y);
        if (!fan_ok(yr)) continue;
        const double d = distance2(yr);
        if (d < best_distance) {
          best_distance = d;
          best = e;
          best_position = yr;
        }
      }
    }
    if (!best.is_valid()) continue;
    add_quad(mesh, best, touched);
    mesh.flip(best);
    mesh.set_point(v, best_position);
    ++flips;
  }
  return flips;
}

void constrained_smoothing(TriMesh& mesh, const DeformOptions& o, DeformReport* report) {
  DeformReport r;
  ++r.passes;
  // Index order, run in levels as deform_to_fit's sweep.
  std::vector<uint32_t> order(mesh.n_vertices()), items;
  std::iota(order.begin(), order.end(), 0u);
  std::vector<size_t> level_begin;
  const Parallelism threads =
      ring_sweep_levels(mesh, order, o.parallelism, kMinLevelSize, items, level_begin);
  std::vector<Turn> turns(order.size());
  std::atomic<bool> stopped{false};
  parallel_levels(level_begin, kSweepGrain, threads, [&](size_t begin, size_t end) {
    if (o.stop && o.stop->expired()) stopped = true;
    if (stopped.load(std::memory_order_relaxed)) return;
    Ring ring;
    for (size_t k = begin; k < end; ++k) {
      const TriMesh::VertexHandle v{int(order[items[k]])};
      Vec3 target;
      if (o.feature_target && o.feature_target(v.idx(), mesh.point(v), &target)) continue;
      if (!gather_ring(mesh, v, ring)) continue;
      const Vec3 x = mesh.point(v);
      Vec3 t = ring.centroid - x;
      t -= (t | ring.normal) * ring.normal;
      const Eigen::Vector3d n = to_eigen(ring.normal);
      const Eigen::Matrix3d H =
          2 * (Eigen::Matrix3d::Identity() + o.smooth_normal_stiffness * n * n.transpose());
      const Eigen::Vector3d g = -2 * to_eigen(t);
      Turn& turn = turns[items[k]];
      turn.evaluated = true;
      turn.move = plan_move(x, ring, H, g, o.min_gain * ring.mean_edge * ring.mean_edge, o);
      if (turn.move.gain > 0) mesh.set_point(v, turn.move.to);
    }
  });
  count_turns(turns, r);
  r.stopped = stopped;
  if (report) *report += r;
}

std::ostream& operator<<(std::ostream& os, const DeformReport& r) {
  return os << "{moves " << r.moves << ", rejected " << r.rejected << ", evaluations "
            << r.evaluations << ", passes " << r.passes << (r.stopped ? ", stopped" : "") << "}";
}

}  // namespace nonobtuse
