#include "remesh/guaranteed/boundary_fit.h"

#include "mesh/vertex_faces.h"
#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace nonobtuse {
namespace {

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

// Steps a corner's turn is measured over at most, each way.
constexpr int kCornerWalk = 64;

}  // namespace

bool open_fan(const TriMesh& mesh, TriMesh::VertexHandle v, std::vector<Vec3>& ring) {
  ring.clear();
  if (!mesh.is_boundary(mesh.halfedge_handle(v))) return false;
  size_t faces = 0;
  for (auto f : mesh.vf_range(v)) faces += f.is_valid() ? 1 : 0;
  for (auto w : mesh.vv_range(v)) ring.push_back(mesh.point(w));
  return ring.size() >= 2 && ring.size() == faces + 1;
}

std::vector<Vec3> boundary_corners(const TriangleMesh& input, const BoundaryCurves& curves,
                                   double scale, double min_turn_deg) {
  std::unordered_map<uint32_t, std::vector<uint32_t>> next;
  for (uint64_t e : curves.edge_keys()) {
    const uint32_t a = uint32_t(e >> 32), b = uint32_t(e & 0xffffffffu);
    next[a].push_back(b);
    next[b].push_back(a);
  }
  // The point `scale` along the curve from v through its neighbour `first`.
  const auto walk = [&](uint32_t v, uint32_t first, std::vector<uint32_t>* passed) {
    uint32_t prev = v, at = first;
    double length = (input.positions[first] - input.positions[v]).norm();
    for (int step = 0; step < kCornerWalk && length < scale; ++step) {
      const auto& n = next[at];
      if (n.size() != 2) break;
      const uint32_t to = n[0] == prev ? n[1] : n[0];
      if (to == v) break;
      if (passed) passed->push_back(at);
      length += (input.positions[to] - input.positions[at]).norm();
      prev = at;
      at = to;
    }
    if (passed) passed->push_back(at);
    return at;
  };
  std::unordered_map<uint32_t, double> turn;
  for (const auto& [v, n] : next) {
    // Where curves meet (a repaired input's cut edges and split vertices)
    // the output rarely has a boundary at all: no corner.
    if (n.size() != 2) continue;
    const Vec3 x = input.positions[v];
    const Vec3 a = input.positions[walk(v, n[0], nullptr)] - x;
    const Vec3 b = input.positions[walk(v, n[1], nullptr)] - x;
    turn[v] = 180 - angle_between(a, b) * 180 / M_PI;
  }
  std::vector<Vec3> corners;
  std::vector<uint32_t> reach;
  for (const auto& [v, t] : turn) {
    if (!(t > min_turn_deg)) continue;
    bool sharpest = true;
    const auto& n = next[v];
    reach.clear();
    walk(v, n[0], &reach);
    walk(v, n[1], &reach);
    for (uint32_t u : reach) {
      const auto it = turn.find(u);
      if (it == turn.end()) continue;
      sharpest = sharpest && (it->second < t || (it->second == t && v < u));
    }
    if (sharpest) corners.push_back(input.positions[v]);
  }
  std::sort(corners.begin(), corners.end(), [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return corners;
}

CornerTargets match_corners(const TriMesh& mesh, const std::vector<Vec3>& corners, double radius) {
  CornerTargets targets;
  if (corners.empty()) return targets;
  std::vector<TriMesh::VertexHandle> boundary;
  for (auto v : mesh.vertices())
    if (mesh.is_boundary(v)) boundary.push_back(v);
  std::unordered_map<uint32_t, double> nearest;
  for (const Vec3& c : corners) {
    double best = radius * radius;
    int chosen = -1;
    for (auto v : boundary) {
      const double d = (mesh.point(v) - c).sqrnorm();
      if (d < best) best = d, chosen = v.idx();
    }
    if (chosen < 0) continue;
    const auto [it, added] = nearest.try_emplace(uint32_t(chosen), best);
    if (!added && !(best < it->second)) continue;
    it->second = best;
    targets[uint32_t(chosen)] = c;
  }
  return targets;
}

size_t fit_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                    std::vector<uint32_t>* touched, const CornerTargets* corners) {
  size_t moves = 0;
  std::vector<Vec3> ring;
  const FeasibleRegionOptions region{.min_angle_deg = bound.min_angle_deg, .closed_ring = false};
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v) || !open_fan(mesh, v, ring)) continue;
    const Vec3 from = mesh.point(v);
    const auto corner =
        corners ? corners->find(uint32_t(v.idx())) : CornerTargets::const_iterator();
    const Vec3 target =
        corners && corner != corners->end() ? corner->second : curves.closest_point(from);
    if (target == from) continue;
    // min |d - (target - from)|^2 in the region: H = 2 I, g = -2 (target - from).
    const Eigen::Vector3d d = feasible_step(from, ring, 2 * Eigen::Matrix3d::Identity(),
                                            -2 * to_eigen(target - from), region);
    for (double t : {1.0, 0.5, 0.25}) {
      const Vec3 to = round_to_float(from + t * to_vec3(d));
      if (to == from || !((to - target).sqrnorm() < (from - target).sqrnorm())) break;
      if (!fan_move_ok(from, to, ring, false, bound)) continue;
      mesh.set_point(v, to);
      ++moves;
      if (touched) {
        touched->push_back(uint32_t(v.idx()));
        for (auto w : mesh.vv_range(v)) touched->push_back(uint32_t(w.idx()));
      }
      break;
    }
  }
  return moves;
}

size_t trim_protruding(TriangleMesh& mesh, const AabbTree& input_tree, double min_distance) {
  const VertexFaces vf = vertex_faces(mesh);
  std::unordered_map<uint64_t, uint32_t> edge_faces;
  for (const Triangle& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) ++edge_faces[edge_key(t[i], t[(i + 1) % 3])];
  std::vector<uint8_t> boundary(mesh.positions.size(), 0), locked(mesh.positions.size(), 0);
  for (const auto& [key, count] : edge_faces) {
    if (count == 1) boundary[key >> 32] = boundary[key & 0xffffffffu] = 1;
  }
  std::vector<uint8_t> drop(mesh.triangles.size(), 0);
  size_t dropped = 0;
  const double min2 = min_distance * min_distance;
  for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const uint32_t first = vf.first[v], n = vf.first[v + 1] - first;
    if (!boundary[v] || locked[v] || n == 0 || n > 3) continue;
    if (input_tree.any_within(mesh.positions[v], min2)) continue;
    // Interior neighbours must be interior vertices (else they would pinch);
    // boundary neighbours must keep a face of their own.
    bool ok = true;
    for (uint32_t i = 0; i < n && ok; ++i) {
      for (uint32_t u : mesh.triangles[vf.faces[first + i]]) {
        if (u == v) continue;
        ok = ok && !locked[u];
        if (edge_faces[edge_key(u, v)] == 2) {
          ok = ok && !boundary[u];
        } else {
          ok = ok && vf.first[u + 1] - vf.first[u] > 1;
        }
      }
    }
    if (!ok) continue;
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t f = vf.faces[first + i];
      drop[f] = 1;
      ++dropped;
      for (uint32_t u : mesh.triangles[f]) locked[u] = 1;
    }
  }
  if (dropped == 0) return 0;
  size_t kept = 0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    if (!drop[f]) mesh.triangles[kept++] = mesh.triangles[f];
  mesh.triangles.resize(kept);
  return dropped;
}

bool on_mesh_boundary(const TriMesh& mesh, const TriangleMesh& out, const ClosestPoint& cp) {
  const Triangle& t = out.triangles[cp.triangle];
  const TrianglePart part = triangle_part(cp.barycentric);
  const auto vertex = [&](int k) { return TriMesh::VertexHandle(int(t[k])); };
  if (part.kind == TrianglePart::kCorner) return mesh.is_boundary(vertex(part.a));
  if (part.kind != TrianglePart::kEdge) return false;
  const auto h = mesh.find_halfedge(vertex(part.a), vertex(part.b));
  return h.is_valid() && mesh.is_boundary(mesh.edge_handle(h));
}

void measure_boundary(const TriMesh& mesh, const BoundaryCurves& curves, OpenSurfaceReport& r) {
  r.boundary_vertices = 0;
  r.boundary_max_distance = r.boundary_mean_distance = 0;
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v)) continue;
    const double d = curves.distance(mesh.point(v));
    ++r.boundary_vertices;
    r.boundary_max_distance = std::max(r.boundary_max_distance, d);
    r.boundary_mean_distance += d;
  }
  if (r.boundary_vertices > 0) r.boundary_mean_distance /= double(r.boundary_vertices);
}

}  // namespace nonobtuse
