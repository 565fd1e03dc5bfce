#include "remesh/guaranteed/boundary_fit.h"

#include "mesh/vertex_faces.h"
#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <cmath>
#include <unordered_map>

namespace nonobtuse {
namespace {

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

// The neighbours of boundary vertex v from one boundary neighbour to the
// other, consecutive ones sharing a face: the open fan fan_move_ok checks.
// False where v's fan is not one open run (v interior, or pinched).
bool open_fan(const TriMesh& mesh, TriMesh::VertexHandle v, std::vector<Vec3>& ring) {
  ring.clear();
  if (!mesh.is_boundary(mesh.halfedge_handle(v))) return false;
  size_t faces = 0;
  for (auto f : mesh.vf_range(v)) faces += f.is_valid() ? 1 : 0;
  for (auto w : mesh.vv_range(v)) ring.push_back(mesh.point(w));
  return ring.size() >= 2 && ring.size() == faces + 1;
}

}  // namespace

size_t fit_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                    std::vector<uint32_t>* touched) {
  size_t moves = 0;
  std::vector<Vec3> ring;
  const FeasibleRegionOptions region{.min_angle_deg = bound.min_angle_deg, .closed_ring = false};
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v) || !open_fan(mesh, v, ring)) continue;
    const Vec3 from = mesh.point(v);
    const Vec3 target = curves.closest_point(from);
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
    double d2 = 0;
    curves.closest_point(mesh.point(v), &d2);
    const double d = std::sqrt(d2);
    ++r.boundary_vertices;
    r.boundary_max_distance = std::max(r.boundary_max_distance, d);
    r.boundary_mean_distance += d;
  }
  if (r.boundary_vertices > 0) r.boundary_mean_distance /= double(r.boundary_vertices);
}

}  // namespace nonobtuse
