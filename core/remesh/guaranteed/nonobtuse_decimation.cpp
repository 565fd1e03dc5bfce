#include "remesh/guaranteed/nonobtuse_decimation.h"

#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <queue>

namespace nonobtuse {
namespace {

using HalfedgeHandle = TriMesh::HalfedgeHandle;
using VertexHandle = TriMesh::VertexHandle;

constexpr double kInfinite = std::numeric_limits<double>::infinity();

// Ring of `centre` in circulator order, rotated to start at `first`.
bool ring_from(const TriMesh& mesh, VertexHandle centre, VertexHandle first,
               std::vector<VertexHandle>& ring) {
  ring.clear();
  for (auto w : mesh.vv_range(centre)) ring.push_back(w);
  const auto it = std::find(ring.begin(), ring.end(), first);
  if (it == ring.end()) return false;
  std::rotate(ring.begin(), it, ring.end());
  return true;
}

struct Placement {
  double cost = kInfinite;
  Vec3 position{0, 0, 0};
};

class Decimator {
 public:
  Decimator(TriMesh& mesh, const SurfaceFit& fit, const DecimationOptions& o, DecimationReport& r)
      : mesh_(mesh), fit_(fit), o_(o), r_(r) {}

  // The merged ring after collapsing h's edge: with both rings in the same
  // circulator order, the ring of `to` from `from` on, then that of `from`
  // from `to` on without its first two and last entries (the shared ones).
  bool merged_ring(HalfedgeHandle h) {
    const VertexHandle from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
    if (!ring_from(mesh_, to, from, r_to_) || !ring_from(mesh_, from, to, r_from_)) return false;
    if (r_to_.size() < 3 || r_from_.size() < 3) return false;
    if (r_to_[1] != r_from_.back() || r_to_.back() != r_from_[1]) return false;
    merged_.assign(r_to_.begin() + 1, r_to_.end());
    merged_.insert(merged_.end(), r_from_.begin() + 2, r_from_.end() - 1);
    if (merged_.size() < 3) return false;
    points_.clear();
    for (VertexHandle w : merged_) points_.push_back(mesh_.point(w));
    return true;
  }

  Placement place(HalfedgeHandle h) {
    ++r_.evaluations;
    Placement best;
    const VertexHandle a = mesh_.from_vertex_handle(h), b = mesh_.to_vertex_handle(h);
    if (mesh_.is_boundary(a) || mesh_.is_boundary(b) || !mesh_.is_collapse_ok(h) ||
        !merged_ring(h)) {
      ++r_.infeasible;
      return best;
    }
    const Vec3 pa = mesh_.point(a), pb = mesh_.point(b);
    // The old fans' mean orientation, in the circulator's winding like the
    // new fan's: no new face may turn away from it.
    Vec3 normal(0, 0, 0);
    for (const auto* ring : {&r_to_, &r_from_}) {
      const Vec3 c = ring == &r_to_ ? pb : pa;
      for (size_t i = 0; i < ring->size(); ++i)
        normal +=
            (mesh_.point((*ring)[i]) - c) % (mesh_.point((*ring)[(i + 1) % ring->size()]) - c);
    }
    auto faces_agree = [&](const Vec3& w) {
      const size_t k = points_.size();
      for (size_t i = 0; i < k; ++i) {
        const Vec3 n = (points_[i] - w) % (points_[(i + 1) % k] - w);
        if ((n | normal) <= 0.5 * n.norm() * normal.norm()) return false;
      }
      return true;
    };
    Vec3 centroid(0, 0, 0);
    for (const Vec3& p : points_) centroid += p;
    centroid /= double(points_.size());
    // The merged ring's centroid lifted to the old surface's height (the
    // edge midpoint's offset along the mean normal) is where the new fan is
    // most regular; the edge's midpoint and ends are the fallbacks.
    const Vec3 mid = 0.5 * (pa + pb);
    const Vec3 unit_normal = normal.norm() > 0 ? Vec3(normal / normal.norm()) : Vec3(0, 0, 0);
    const Vec3 lifted = centroid + ((mid - centroid) | unit_normal) * unit_normal;
    Vec3 start(0, 0, 0);
    bool found = false;
    for (const Vec3& s : {lifted, centroid, mid, pb, pa, Vec3(0.5 * (lifted + pb)),
                          Vec3(0.5 * (lifted + pa)), Vec3(0.25 * lifted + 0.75 * pb)}) {
      start = round_to_float(s);
      if (fan_in_bound(start, points_, true, o_.bound) && faces_agree(start)) {
        found = true;
        break;
      }
    }
    if (!found) {
      ++r_.infeasible;
      return best;
    }
    Quadric q = fit_.quadric_near(pa);
    q += fit_.quadric_near(pb);
    q.A *= 0.5;
    q.b *= 0.5;
    q.c *= 0.5;
    const Eigen::Vector3d x = to_eigen(start);
    const double alpha = o_.alpha;
    const Eigen::Matrix3d H = 2 * (alpha * q.A + (1 - alpha) * Eigen::Matrix3d::Identity());
    const Eigen::Vector3d g =
        2 * (alpha * (q.A * x - q.b) + (1 - alpha) * (x - to_eigen(centroid)));
    const Eigen::Vector3d d =
        feasible_step(start, points_, H, g, {.min_angle_deg = o_.bound.min_angle_deg});
    for (double t : {1.0, 0.5, 0.25, 0.0}) {
      const Vec3 w = t > 0 ? round_to_float(start + to_vec3(t * d)) : start;
      if (t == 0 || (fan_in_bound(w, points_, true, o_.bound) && faces_agree(w))) {
        best.position = w;
        best.cost = q(to_eigen(w));
        return best;
      }
    }
    return best;
  }

  // Collapses each vertex along its cheapest in-bound edge; returns the
  // vertices kept. Without garbage collection: indices stay valid.
  // With `closer`, only placements at most half v's distance from the input
  // count.
  std::vector<uint32_t> remove(const std::vector<VertexHandle>& vertices, size_t max_valence,
                               bool closer) {
    std::vector<uint32_t> kept;
    for (VertexHandle v : vertices) {
      if (mesh_.status(v).deleted() || mesh_.is_boundary(v) || mesh_.valence(v) > max_valence)
        continue;
      const double limit2 =
          closer ? 0.25 * fit_.tree().closest_point(mesh_.point(v)).sqr_distance : kInfinite;
      Placement best;
      HalfedgeHandle best_h;
      for (auto h : mesh_.voh_range(v)) {
        const Placement p = place(h);
        if (!(p.cost < best.cost)) continue;
        if (closer && !fit_.tree().any_within(p.position, limit2)) continue;
        best = p, best_h = h;
      }
      if (!best_h.is_valid()) continue;
      const VertexHandle w = mesh_.to_vertex_handle(best_h);
      mesh_.collapse(best_h);
      mesh_.set_point(w, best.position);
      ++r_.collapses;
      kept.push_back(uint32_t(w.idx()));
    }
    return kept;
  }

  void run() {
    r_.faces_before = mesh_.n_faces();
    size_t faces = mesh_.n_faces();
    if (faces <= o_.target_faces) {
      r_.reached_target = true;
      r_.faces_after = faces;
      return;
    }
    queued_.assign(mesh_.n_edges(), kInfinite);
    for (auto e : mesh_.edges()) {
      if (o_.stop && (e.idx() & 1023) == 0 && o_.stop->expired()) {
        r_.stopped = true;
        r_.faces_after = faces;
        return;
      }
      push(e.halfedge(0));
    }
    size_t since_check = 0;
    while (faces > o_.target_faces && !heap_.empty()) {
      const Entry top = heap_.top();
      heap_.pop();
      const auto e = mesh_.edge_handle(top.halfedge);
      if (mesh_.status(e).deleted() || top.cost != queued_[e.idx()]) continue;
      queued_[e.idx()] = kInfinite;
      // The neighbourhood may have changed since the cost was computed.
      HalfedgeHandle h = top.halfedge;
      Placement p = place(h);
      if (!(p.cost < kInfinite)) {
        h = mesh_.opposite_halfedge_handle(h);
        p = place(h);
      }
      if (!(p.cost < kInfinite)) continue;
      if (!heap_.empty() && p.cost > heap_.top().cost * (1 + 1e-9) + 1e-300) {
        queued_[e.idx()] = p.cost;
        heap_.push({p.cost, h});
        continue;
      }
      const VertexHandle kept = mesh_.to_vertex_handle(h);
      mesh_.collapse(h);
      mesh_.set_point(kept, p.position);
      faces -= 2;
      ++r_.collapses;
      for (auto out : mesh_.voh_range(kept)) push(out);
      if (++since_check == 256) {
        since_check = 0;
        if (o_.stop && o_.stop->expired()) {
          r_.stopped = true;
          break;
        }
      }
    }
    r_.reached_target = faces <= o_.target_faces;
    mesh_.garbage_collection();
    r_.faces_after = mesh_.n_faces();
  }

 private:
  struct Entry {
    double cost;
    HalfedgeHandle halfedge;
    bool operator<(const Entry& o) const {  // min-heap on cost, ties by handle
      if (cost != o.cost) return cost > o.cost;
      return halfedge.idx() > o.halfedge.idx();
    }
  };

  void push(HalfedgeHandle h) {
    Placement p = place(h);
    if (!(p.cost < kInfinite)) {
      h = mesh_.opposite_halfedge_handle(h);
      p = place(h);
    }
    if (!(p.cost < kInfinite)) return;
    queued_[mesh_.edge_handle(h).idx()] = p.cost;
    heap_.push({p.cost, h});
  }

  TriMesh& mesh_;
  const SurfaceFit& fit_;
  const DecimationOptions& o_;
  DecimationReport& r_;
  std::priority_queue<Entry> heap_;
  std::vector<double> queued_;
  std::vector<VertexHandle> r_to_, r_from_, merged_;
  std::vector<Vec3> points_;
};

}  // namespace

void decimate_nonobtuse(TriMesh& mesh, const SurfaceFit& fit, const DecimationOptions& o,
                        DecimationReport* report) {
  DecimationReport local;
  DecimationReport& r = report ? *report : local;
  r = {};
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  mesh.request_halfedge_status();
  Decimator(mesh, fit, o, r).run();
}

std::vector<uint32_t> collapse_cones(TriMesh& mesh, const SurfaceFit& fit,
                                     const DecimationOptions& o, double min_distance,
                                     DecimationReport* report, size_t max_valence) {
  DecimationReport local;
  DecimationReport& r = report ? *report : local;
  r = {};
  r.faces_before = mesh.n_faces();
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  mesh.request_halfedge_status();
  std::vector<VertexHandle> cones;
  for (auto v : mesh.vertices()) {
    if (mesh.is_boundary(v) || mesh.valence(v) > max_valence) continue;
    if (!fit.tree().any_within(mesh.point(v), min_distance * min_distance)) cones.push_back(v);
  }
  const std::vector<uint32_t> kept =
      Decimator(mesh, fit, o, r).remove(cones, max_valence, max_valence > 4);
  r.faces_after = r.faces_before - 2 * r.collapses;
  return kept;
}

std::ostream& operator<<(std::ostream& os, const DecimationReport& r) {
  return os << "{collapses " << r.collapses << ", evaluations " << r.evaluations << ", infeasible "
            << r.infeasible << ", faces " << r.faces_before << " -> " << r.faces_after
            << (r.reached_target ? "" : ", target not reached") << (r.stopped ? ", stopped" : "")
            << "}";
}

}  // namespace nonobtuse
