#include "remesh/guaranteed/boundary_fit.h"

#include "remesh/guaranteed/eigen_convert.h"
#include "remesh/guaranteed/feasible_region.h"

#include <cmath>

namespace nonobtuse {
namespace {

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
