#include "remesh/guaranteed/boundary_growth.h"

#include "remesh/guaranteed/ring_check.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace nonobtuse {
namespace {

double segment_distance(const Vec3& q, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(((q - a) | ab) / l2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

// A boundary loop this short stays as it is: a collapse would leave it a
// sliver or close it.
constexpr int kMinLoopEdges = 5;

bool loop_longer_than(const TriMesh& mesh, TriMesh::HalfedgeHandle boundary, int edges) {
  auto h = boundary;
  for (int i = 0; i < edges; ++i) {
    h = mesh.next_halfedge_handle(h);
    if (h == boundary) return false;
  }
  return true;
}

class BoundaryCollapse {
 public:
  BoundaryCollapse(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound)
      : mesh_(mesh), curves_(curves), bound_(bound) {}

  double distance(const Vec3& p) const { return curves_.distance(p); }

  // The best in-bound merge of boundary vertex v into a boundary neighbour,
  // or an invalid handle; `w` receives the merged position.
  TriMesh::HalfedgeHandle best(TriMesh::VertexHandle v, Vec3& w) {
    TriMesh::HalfedgeHandle out;
    for (auto h : mesh_.voh_range(v))
      if (mesh_.is_boundary(h)) out = h;
    if (!out.is_valid() || !loop_longer_than(mesh_, out, kMinLoopEdges))
      return TriMesh::HalfedgeHandle();
    const auto in = mesh_.prev_halfedge_handle(out);
    const auto n = mesh_.to_vertex_handle(out), p = mesh_.from_vertex_handle(in);
    const auto after_n = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(out));
    const auto before_p = mesh_.from_vertex_handle(mesh_.prev_halfedge_handle(in));
    TriMesh::HalfedgeHandle chosen;
    double best_error = 0;
    // Into n along `out`, or into p along the halfedge v -> p.
    const struct {
      TriMesh::HalfedgeHandle h;
      TriMesh::VertexHandle u, beyond_u, beyond_v;
    } options[2] = {{out, n, after_n, p}, {mesh_.opposite_halfedge_handle(in), p, before_p, n}};
    const Vec3 pv = mesh_.point(v);
    for (const auto& o : options) {
      if (o.beyond_u == v || o.beyond_v == o.u || !mesh_.is_collapse_ok(o.h)) continue;
      const Vec3 pu = mesh_.point(o.u), a = mesh_.point(o.beyond_v), b = mesh_.point(o.beyond_u);
      const double before = std::max({distance(pv), distance(pu), distance(0.5 * (a + pv)),
                                      distance(0.5 * (pv + pu)), distance(0.5 * (pu + b))});
      const Vec3 cv = curves_.closest_point(pv), cu = curves_.closest_point(pu);
      if (faces_after(v, o.u) != 1) continue;
      const Vec3 mid = 0.5 * (pv + pu);
      for (const Vec3& c : {pu, cu, curves_.closest_point(mid), cv, mid}) {
        const Vec3 x = round_to_float(c);
        const double error =
            std::max({distance(x), distance(0.5 * (a + x)), distance(0.5 * (x + b)),
                      std::min(segment_distance(cv, a, x), segment_distance(cv, x, b)),
                      std::min(segment_distance(cu, a, x), segment_distance(cu, x, b))});
        if (!(error < kGain * before) || (chosen.is_valid() && !(error < best_error))) continue;
        if (!merged_in_bound(x)) continue;
        chosen = o.h;
        best_error = error;
        w = x;
      }
    }
    return chosen;
  }

  // A merge must take the boundary's error down by a tenth at least: no
  // churn of moves that trade one vertex's error for its neighbour's.
  static constexpr double kGain = 0.9;

  // The faces of v and u but those they share, as corner positions with v
  // and u marked, into old_/slot_; returns how many they share.
  int faces_after(TriMesh::VertexHandle v, TriMesh::VertexHandle u) {
    old_.clear();
    slot_.clear();
    int shared = 0;
    for (auto centre : {v, u}) {
      for (auto f : mesh_.vf_range(centre)) {
        std::array<Vec3, 3> corners;
        std::array<bool, 3> merged{};
        int k = 0;
        bool has_v = false, has_u = false;
        for (auto x : mesh_.fv_range(f)) {
          corners[size_t(k)] = mesh_.point(x);
          merged[size_t(k)] = x == v || x == u;
          has_v = has_v || x == v;
          has_u = has_u || x == u;
          ++k;
        }
        if (has_v && has_u) {
          shared += centre == v;
          continue;
        }
        old_.push_back(corners);
        slot_.push_back(merged);
      }
    }
    return shared;
  }

  bool merged_in_bound(const Vec3& w) const {  // after faces_after
    for (size_t i = 0; i < old_.size(); ++i) {
      std::array<Vec3, 3> now = old_[i];
      for (int k = 0; k < 3; ++k)
        if (slot_[i][size_t(k)]) now[size_t(k)] = w;
      if (!triangle_change_ok(old_[i][0], old_[i][1], old_[i][2], now[0], now[1], now[2], bound_))
        return false;
    }
    return true;
  }

 private:
  TriMesh& mesh_;
  const BoundaryCurves& curves_;
  const RingCheckOptions& bound_;
  std::vector<std::array<Vec3, 3>> old_;
  std::vector<std::array<bool, 3>> slot_;
};

// The sum of v's face angles at v: below 360° where v's fan has room for
// another triangle without folding over itself.
double fan_angle_sum(const TriMesh& mesh, TriMesh::VertexHandle v) {
  double sum = 0;
  const Vec3 x = mesh.point(v);
  for (auto h : mesh.voh_range(v)) {
    if (mesh.is_boundary(h)) continue;
    const Vec3 a = mesh.point(mesh.to_vertex_handle(h)) - x;
    const Vec3 b = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))) - x;
    sum += angle_between(a, b);
  }
  return sum * 180 / M_PI;
}

double angle_deg(const Vec3& at, const Vec3& p, const Vec3& q) {
  return angle_between(p - at, q - at) * 180 / M_PI;
}

// Whether normals n and m (any lengths) are less than 60° apart.
bool within_60_deg(const Vec3& n, const Vec3& m) {
  return (n | m) > std::cos(M_PI / 3) * n.norm() * m.norm();
}

bool normals_agree(const Vec3& a, const Vec3& b, const Vec3& c, const TriMesh& mesh,
                   TriMesh::FaceHandle f) {
  std::array<Vec3, 3> p;
  int k = 0;
  for (auto x : mesh.fv_range(f)) p[size_t(k++)] = mesh.point(x);
  return within_60_deg((b - a) % (c - a), (p[1] - p[0]) % (p[2] - p[0]));
}

// Every triangle of the closed fan around `centre` within 60° of `normal`.
bool fan_faces_agree(const Vec3& centre, const std::vector<Vec3>& ring, const Vec3& normal) {
  for (size_t i = 0; i < ring.size(); ++i)
    if (!within_60_deg((ring[i] - centre) % (ring[(i + 1) % ring.size()] - centre), normal))
      return false;
  return true;
}

// New triangles leave each fan this far short of a full turn, so that the
// boundary cannot fold over the mesh; a closed notch may reach the turn.
constexpr double kEarRoomDeg = 20;
constexpr double kNotchOvershootDeg = 5;
constexpr int kNotchDirections = 8;

// An ear's apex goes to a missed corner within this many times the grow
// distance (a quarter cell: two cells) of its edge's midpoint.
constexpr double kCornerEarReach = 8;

}  // namespace

size_t collapse_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                         double min_distance, std::vector<uint32_t>* touched) {
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  mesh.request_halfedge_status();
  BoundaryCollapse merge(mesh, curves, bound);
  // Farthest first: a merge changes its neighbours' errors.
  std::vector<std::pair<double, int>> order;
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v)) continue;
    const double d = merge.distance(mesh.point(v));
    if (d > min_distance) order.push_back({-d, v.idx()});
  }
  std::sort(order.begin(), order.end());
  size_t collapses = 0;
  for (const auto& [d, index] : order) {
    const TriMesh::VertexHandle v(index);
    if (mesh.status(v).deleted() || !mesh.is_boundary(v)) continue;
    Vec3 w;
    const auto h = merge.best(v, w);
    if (!h.is_valid()) continue;
    const auto kept = mesh.to_vertex_handle(h);
    mesh.collapse(h);
    mesh.set_point(kept, w);
    ++collapses;
    if (touched) {
      touched->push_back(uint32_t(kept.idx()));
      for (auto x : mesh.vv_range(kept)) touched->push_back(uint32_t(x.idx()));
    }
  }
  return collapses;
}

size_t extend_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                       double min_distance, std::vector<uint32_t>* touched,
                       const std::vector<Vec3>& corners, const CornerTargets* pinned) {
  const auto touch = [&](TriMesh::VertexHandle v) {
    if (!touched) return;
    touched->push_back(uint32_t(v.idx()));
    for (auto w : mesh.vv_range(v)) touched->push_back(uint32_t(w.idx()));
  };
  size_t added = 0;
  std::vector<Vec3> ring, end_ring;
  // Notches: boundary vertex b between p and n, closed by (p, b, n).
  for (auto b : mesh.vertices()) {
    if (!mesh.is_boundary(b)) continue;
    TriMesh::HalfedgeHandle out;
    for (auto h : mesh.voh_range(b))
      if (mesh.is_boundary(h)) out = h;
    if (!out.is_valid() || !loop_longer_than(mesh, out, kMinLoopEdges)) continue;
    const auto in = mesh.prev_halfedge_handle(out);
    const auto p = mesh.from_vertex_handle(in), n = mesh.to_vertex_handle(out);
    const Vec3 pb = mesh.point(b), pp = mesh.point(p), pn = mesh.point(n);
    const Vec3 cb = curves.closest_point(pb);
    const double before = (cb - pb).norm();
    if (!(before > min_distance) || mesh.find_halfedge(n, p).is_valid()) continue;
    const double after = std::max(segment_distance(cb, pp, pn), curves.distance(0.5 * (pp + pn)));
    if (!(after < 0.9 * before)) continue;
    if (fan_angle_sum(mesh, b) + angle_deg(pb, pp, pn) > 360 + kNotchOvershootDeg ||
        fan_angle_sum(mesh, p) + angle_deg(pp, pb, pn) > 360 - kEarRoomDeg ||
        fan_angle_sum(mesh, n) + angle_deg(pn, pp, pb) > 360 - kEarRoomDeg)
      continue;
    // Closed, b is an interior vertex: it may move to where its whole fan,
    // the new triangle included, is in bound.
    if (!open_fan(mesh, b, ring)) continue;
    Vec3 normal(0, 0, 0);
    for (size_t i = 0; i + 1 < ring.size(); ++i) normal += (ring[i] - pb) % (ring[i + 1] - pb);
    Vec3 centroid(0, 0, 0);
    for (const Vec3& q : ring) centroid += q;
    centroid /= double(ring.size());
    // Nearest first: b itself, then rings of points around it in the fan's
    // plane, and the way to the ring's centroid.
    std::vector<Vec3> tries = {pb, Vec3(0.75 * pb + 0.25 * centroid), Vec3(0.5 * (pb + centroid)),
                               centroid};
    const double span = (pn - pp).norm();
    const Vec3 e1 = (pn - pp) / span, e2 = (normal % e1).normalized();
    for (double radius : {0.15, 0.3, 0.45})
      for (int k = 0; k < kNotchDirections; ++k) {
        const double a = 2 * M_PI * k / kNotchDirections;
        tries.push_back(pb + radius * span * (std::cos(a) * e1 + std::sin(a) * e2));
      }
    std::stable_sort(tries.begin() + 1, tries.end(), [&](const Vec3& x, const Vec3& y) {
      return (x - pb).sqrnorm() < (y - pb).sqrnorm();
    });
    const auto place_b = [&](const std::vector<Vec3>& around, Vec3& to) {
      for (const Vec3& y : tries) {
        to = round_to_float(y);
        if (fan_in_bound(to, around, true, bound) && fan_faces_agree(to, around, normal))
          return true;
      }
      return false;
    };
    Vec3 to = pb;
    bool placed = place_b(ring, to);
    // Else the gap's ends slide along the curve (an ear's apex right over b
    // leaves a right angle there), each if its own fan allows.
    std::array<Vec3, 2> slid_to = {pp, pn};
    const std::array<TriMesh::VertexHandle, 2> ends = {p, n};
    const std::array<size_t, 2> at = {ring.front() == pp ? size_t(0) : ring.size() - 1,
                                      ring.front() == pn ? size_t(0) : ring.size() - 1};
    std::array<std::vector<Vec3>, 2> candidates;
    for (int e = 0; e < 2 && !placed; ++e) {
      const Vec3 from = mesh.point(ends[size_t(e)]);
      candidates[size_t(e)] = {from};
      if (ring[at[size_t(e)]] != from ||
          (pinned && pinned->count(uint32_t(ends[size_t(e)].idx()))) ||
          !open_fan(mesh, ends[size_t(e)], end_ring))
        continue;
      for (double shift : {0.1, -0.1, 0.2, -0.2, 0.3, -0.3}) {
        const Vec3 q = round_to_float(curves.closest_point(from + shift * span * e1));
        if (q != from && fan_move_ok(from, q, end_ring, false, bound))
          candidates[size_t(e)].push_back(q);
      }
    }
    for (size_t i = 0; i < candidates[0].size() && !placed; ++i) {
      for (size_t j = 0; j < candidates[1].size() && !placed; ++j) {
        if (i == 0 && j == 0) continue;
        std::vector<Vec3> around = ring;
        around[at[0]] = candidates[0][i];
        around[at[1]] = candidates[1][j];
        if (!place_b(around, to)) continue;
        placed = true;
        slid_to = {candidates[0][i], candidates[1][j]};
      }
    }
    if (!placed || !mesh.add_face(p, b, n).is_valid()) continue;
    mesh.set_point(b, to);
    mesh.set_point(p, slid_to[0]);
    mesh.set_point(n, slid_to[1]);
    ++added;
    touch(b);
  }
  // Ears: apex m beyond boundary edge (a, b), towards the curve.
  std::vector<TriMesh::HalfedgeHandle> edges;
  for (auto h : mesh.halfedges())
    if (mesh.is_boundary(h)) edges.push_back(h);
  for (const auto h : edges) {
    if (!mesh.is_boundary(h) || !loop_longer_than(mesh, h, kMinLoopEdges)) continue;
    const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
    const Vec3 pa = mesh.point(a), pb = mesh.point(b), mid = 0.5 * (pa + pb);
    Vec3 c = curves.closest_point(mid);
    double before = (c - mid).norm();
    bool to_corner = false;
    for (const Vec3& k : corners) {
      const double d = segment_distance(k, pa, pb);
      if (d > min_distance && (k - mid).norm() < kCornerEarReach * min_distance &&
          (!to_corner || d > before)) {
        c = k;
        before = d;
        to_corner = true;
      }
    }
    if (!(before > min_distance)) continue;
    const auto inner = mesh.face_handle(mesh.opposite_halfedge_handle(h));
    const double room_a = 360 - kEarRoomDeg - fan_angle_sum(mesh, a);
    const double room_b = 360 - kEarRoomDeg - fan_angle_sum(mesh, b);
    // Towards a corner, the apex stops a little short of it: on the corner
    // with its neighbours on the two sides, it would have a right angle.
    for (double t :
         to_corner ? std::array<double, 3>{1.0, 0.9, 0.8} : std::array<double, 3>{1.0, 0.75, 0.5}) {
      const Vec3 m = round_to_float(mid + t * (c - mid));
      const double after = std::min(segment_distance(c, pa, m), segment_distance(c, m, pb));
      if (!(after < 0.9 * before) || !fan_in_bound(m, {pa, pb}, false, bound)) continue;
      if (!normals_agree(pa, pb, m, mesh, inner) || angle_deg(pa, pb, m) > room_a ||
          angle_deg(pb, m, pa) > room_b)
        continue;
      const auto v = mesh.add_vertex(m);
      if (!mesh.add_face(a, b, v).is_valid()) {
        mesh.delete_vertex(v);
        break;
      }
      ++added;
      touch(a);
      touch(b);
      break;
    }
  }
  return added;
}

}  // namespace nonobtuse
