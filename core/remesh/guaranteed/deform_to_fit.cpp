// Seed 002 moves the vertex of highest gain first with a global priority
// queue. Here each pass ranks the vertices once by the gain they reached in
// the previous pass and recomputes each move fresh when its turn comes: the
// same greedy order up to staleness within a pass, at one QP per visit
// instead of one per neighbour of every move.
#include "remesh/guaranteed/deform_to_fit.h"

#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <algorithm>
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

// Minimises 0.5 d^T H d + g^T d over the feasible region of `from`'s ring
// (d = x - from), then rounds and checks the move exactly, backing off
// along the step when rounding or the linearisation's limits bite. Returns
// the gain of the applied move (0 if none).
double constrained_move(TriMesh& mesh, TriMesh::VertexHandle v, const Ring& ring,
                        const Eigen::Matrix3d& H, const Eigen::Vector3d& g, double min_gain,
                        const DeformOptions& o, DeformReport& r) {
  const Vec3 from = mesh.point(v);
  ++r.evaluations;
  const Eigen::Vector3d d =
      feasible_step(from, ring.points, H, g, {.min_angle_deg = o.bound.min_angle_deg});
  for (double t : {1.0, 0.5, 0.25}) {
    const Eigen::Vector3d dt = t * d;
    const double gain = -(0.5 * dt.dot(H * dt) + g.dot(dt));
    if (!(gain > min_gain)) return 0;
    const Vec3 to = round_to_float(from + to_vec3(dt));
    if (to == from) return 0;
    if (fan_move_ok(from, to, ring.points, true, o.bound)) {
      mesh.set_point(v, to);
      ++r.moves;
      return gain;
    }
  }
  ++r.rejected;
  return 0;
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
  std::vector<uint32_t> order;
  Ring ring;
  const double alpha = o.alpha;
  // The input triangle closest to each vertex when it was last fitted, or
  // to a neighbour: moves are small, so it bounds the next search tightly.
  std::vector<uint32_t> near(n, SurfaceFit::kNoHint);
  auto hint_for = [&](TriMesh::VertexHandle v) {
    if (near[v.idx()] != SurfaceFit::kNoHint) return near[v.idx()];
    for (auto w : mesh.vv_range(v))
      if (near[w.idx()] != SurfaceFit::kNoHint) return near[w.idx()];
    return SurfaceFit::kNoHint;
  };
  for (int pass = 0; pass < o.max_passes; ++pass) {
    order.clear();
    for (uint32_t i = 0; i < n; ++i)
      if (active[i]) order.push_back(i);
    if (order.empty()) break;
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return priority[a] > priority[b]; });
    std::fill(next.begin(), next.end(), 0);
    ++r.passes;
    for (size_t i = 0; i < order.size(); ++i) {
      if (o.stop && (i & 1023) == 0 && o.stop->expired()) {
        r.stopped = true;
        break;
      }
      const TriMesh::VertexHandle v(order[i]);
      priority[v.idx()] = 0;
      if (!gather_ring(mesh, v, ring)) continue;
      const Eigen::Vector3d x = to_eigen(mesh.point(v));
      Quadric q;
      Vec3 target;
      if (o.feature_target && o.feature_target(v.idx(), mesh.point(v), &target)) {
        q.A = Eigen::Matrix3d::Identity();
        q.b = to_eigen(target);
        q.c = q.b.squaredNorm();
      } else {
        ClosestPoint cp;
        q = fit.quadric_near(mesh.point(v), &cp, hint_for(v));
        near[v.idx()] = cp.triangle;
      }
      // Smoothness acts tangentially only (seed 002's |x - C|^2 also pulls
      // towards the centroid along the normal, which shrinks curved parts and
      // fights the fit); a small isotropic part keeps H definite.
      const Eigen::Vector3d n = to_eigen(ring.normal);
      const Eigen::Matrix3d P =
          Eigen::Matrix3d::Identity() - n * n.transpose() + 1e-3 * Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d H = 2 * (alpha * q.A + (1 - alpha) * P);
      const Eigen::Vector3d g =
          2 * (alpha * (q.A * x - q.b) + (1 - alpha) * P * (x - to_eigen(ring.centroid)));
      const double gain =
          constrained_move(mesh, v, ring, H, g, o.min_gain * ring.mean_edge * ring.mean_edge, o, r);
      if (gain > 0) {
        priority[v.idx()] = gain;
        next[v.idx()] = 1;
        for (auto w : mesh.vv_range(v)) next[w.idx()] = 1;
      }
    }
    if (r.stopped) break;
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
  auto sqr_distance = [&](const Vec3& p) { return tree.closest_point(p).sqr_distance; };
  for (int pass = 0; pass < passes; ++pass) {
    size_t flipped = 0;
    for (auto e : mesh.edges()) {
      if (o.stop && (e.idx() & 1023) == 0 && o.stop->expired()) return flips + flipped;
      if (mesh.is_boundary(e) || !mesh.is_flip_ok(e)) continue;
      const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      // Faces (b, a, c) and (a, b, d), counter-clockwise.
      const Vec3 a = mesh.point(mesh.to_vertex_handle(h0)),
                 b = mesh.point(mesh.to_vertex_handle(h1));
      const Vec3 c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)));
      const Vec3 d = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h1)));
      const double now = sqr_distance(0.5 * (a + b));
      if (now == 0) continue;
      // A clear gain only (a factor 2 in squared distance), so that flips
      // never cycle within a pass and noise-level differences do nothing.
      // Bounded by what would count as a gain: the search stops early.
      if (!(tree.closest_point(0.5 * (c + d), 0.5 * now).sqr_distance < 0.5 * now)) continue;
      if (!flip_keeps_bound(a, b, c, d, o.bound)) continue;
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
  for (auto v : mesh.vertices()) {
    if (o.stop && (v.idx() & 1023) == 0 && o.stop->expired()) break;
    if (mesh.is_boundary(v) || mesh.valence(v) > 5) continue;
    const Vec3 x = mesh.point(v);
    // A vertex with a target of its own (a feature curve or corner) is
    // measured against it, not against the surface.
    Vec3 target;
    const bool targeted = o.feature_target && o.feature_target(v.idx(), x, &target);
    const ClosestPoint cp = tree.closest_point(x);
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
  Ring ring;
  ++r.passes;
  for (auto v : mesh.vertices()) {
    if (o.stop && (v.idx() & 1023) == 0 && o.stop->expired()) {
      r.stopped = true;
      break;
    }
    Vec3 target;
    if (o.feature_target && o.feature_target(v.idx(), mesh.point(v), &target)) continue;
    if (!gather_ring(mesh, v, ring)) continue;
    const Vec3& x = mesh.point(v);
    Vec3 t = ring.centroid - x;
    t -= (t | ring.normal) * ring.normal;
    const Eigen::Vector3d n = to_eigen(ring.normal);
    const Eigen::Matrix3d H =
        2 * (Eigen::Matrix3d::Identity() + o.smooth_normal_stiffness * n * n.transpose());
    const Eigen::Vector3d g = -2 * to_eigen(t);
    constrained_move(mesh, v, ring, H, g, o.min_gain * ring.mean_edge * ring.mean_edge, o, r);
  }
  if (report) *report += r;
}

std::ostream& operator<<(std::ostream& os, const DeformReport& r) {
  return os << "{moves " << r.moves << ", rejected " << r.rejected << ", evaluations "
            << r.evaluations << ", passes " << r.passes << (r.stopped ? ", stopped" : "") << "}";
}

}  // namespace nonobtuse
