// Linearised feasible regions for nonobtuse vertex moves.
//
// Li & Zhang, "Guaranteed nonobtuse meshes via constrained optimizations"
// (seed 002), Section 3: per one-ring edge, the planes U and V orthogonal to
// the edge through its ends, and the tangent plane R of the edge's Thales
// sphere towards v. The minimum-angle part uses the same idea: each set
// "angle >= θmin" or "angle <= β" is a cone (or its complement) around the
// edge, replaced by a convex polyhedral subset that contains v.
#include "remesh/guaranteed/feasible_region.h"

#include "remesh/guaranteed/eigen_convert.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace nonobtuse {
namespace {

// { x : u . (x - o) >= 0 } as a . x <= b, for a unit u.
HalfSpace front_of_unit(const Eigen::Vector3d& o, const Eigen::Vector3d& u) {
  return {-u, -u.dot(o)};
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// A unit vector orthogonal to `axis` pointing towards `towards` (any
// orthogonal direction if `towards` is on the axis).
Eigen::Vector3d radial(const Eigen::Vector3d& axis, const Eigen::Vector3d& towards) {
  Eigen::Vector3d r = towards - towards.dot(axis) * axis;
  if (r.norm() < 1e-12 * (1 + towards.norm())) r = axis.unitOrthogonal();
  return r.normalized();
}

// Constraints on the angle at apex `a` of triangle (a, other, v) as v moves,
// where the angle `alpha` is measured between (v - a) and the unit edge
// direction `axis`; sin and cos of θmin come precomputed (one per region).
void apex_constraints(const Eigen::Vector3d& a, const Eigen::Vector3d& axis,
                      const Eigen::Vector3d& v, double alpha, double min_rad, double sin_min,
                      double cos_min, double max_rad, std::vector<HalfSpace>& out) {
  const bool lower = min_rad > 0 && alpha >= min_rad;
  const bool upper = max_rad < M_PI / 2 - 1e-9 && alpha <= max_rad;
  if (!lower && !upper) return;
  const Eigen::Vector3d r = radial(axis, v - a);
  // Outside the cone of half-angle θmin: the tangent plane along the
  // generator at azimuth r; its normal is that generator turned by +90°
  // (cos(θ + 90°) = -sin θ, sin(θ + 90°) = cos θ), unit as axis ⟂ r.
  if (lower) out.push_back(front_of_unit(a, -sin_min * axis + cos_min * r));
  // Inside the cone of half-angle β < 90°: the inscribed square pyramid with
  // an edge at azimuth r (v lies on the diagonal towards that edge).
  if (upper) {
    const Eigen::Vector3d s = axis.cross(r);
    // The pyramid's edges at azimuths 0°, 90°, 180°, 270° from r: unit, with
    // cos β² between neighbours, so every face normal has the same length.
    const double c = std::cos(max_rad), sn = std::sin(max_rad);
    const Eigen::Vector3d edge[4] = {c * axis + sn * r, c * axis + sn * s, c * axis - sn * r,
                                     c * axis - sn * s};
    const double inv_norm = 1 / std::sqrt(std::max(1e-300, 1 - c * c * c * c));
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector3d n = inv_norm * edge[j].cross(edge[(j + 1) % 4]);
      if (n.dot(axis) < 0) n = -n;  // inward: the axis is inside
      out.push_back(front_of_unit(a, n));
    }
  }
}

}  // namespace

std::vector<HalfSpace> feasible_region(const Vec3& v_in, const std::vector<Vec3>& ring,
                                       const FeasibleRegionOptions& options) {
  std::vector<HalfSpace> out;
  feasible_region(v_in, ring, options, out);
  return out;
}

void feasible_region(const Vec3& v_in, const std::vector<Vec3>& ring,
                     const FeasibleRegionOptions& options, std::vector<HalfSpace>& out) {
  assert(ring.size() >= 2);
  assert(options.min_angle_deg >= 0 && options.min_angle_deg < 60);
  const double min_rad = options.min_angle_deg * M_PI / 180;
  const double sin_min = std::sin(min_rad), cos_min = std::cos(min_rad);
  const Eigen::Vector3d v = to_eigen(v_in);
  out.clear();
  const size_t k = ring.size();
  const size_t edges = options.closed_ring ? k : k - 1;
  out.reserve(edges * 13);
  for (size_t i = 0; i < edges; ++i) {
    const Eigen::Vector3d p = to_eigen(ring[i]), q = to_eigen(ring[(i + 1) % k]);
    const Eigen::Vector3d e = q - p;
    const double length = e.norm();
    const Eigen::Vector3d axis = e / length;
    // U and V: the angles at p and q stay <= 90°.
    out.push_back(front_of_unit(p, axis));
    out.push_back(front_of_unit(q, -axis));
    // R: outside the Thales sphere of e, towards v.
    const Eigen::Vector3d m = 0.5 * (p + q);
    const double to_v = (v - m).norm();
    const Eigen::Vector3d dir = to_v > 0 ? Eigen::Vector3d((v - m) / to_v) : radial(axis, v - m);
    out.push_back(front_of_unit(m + 0.5 * length * dir, dir));
    if (min_rad <= 0) continue;
    // θmin at p and q, and at v through the angles at p and q.
    const double alpha_p = angle_between(v - p, e), alpha_q = angle_between(v - q, -e);
    const double slack = std::max(0.0, (M_PI - min_rad) - alpha_p - alpha_q);
    const double beta_p = std::min(M_PI / 2, alpha_p + 0.5 * slack);
    const double beta_q = std::min(M_PI / 2, alpha_q + 0.5 * slack);
    apex_constraints(p, axis, v, alpha_p, min_rad, sin_min, cos_min, beta_p, out);
    apex_constraints(q, -axis, v, alpha_q, min_rad, sin_min, cos_min, beta_q, out);
  }
}

Eigen::Vector3d feasible_step(const Vec3& v, const std::vector<Vec3>& ring,
                              const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                              const FeasibleRegionOptions& options) {
  std::vector<HalfSpace> region;
  feasible_region(v, ring, options, region);
  const Eigen::Vector3d x = to_eigen(v);
  for (HalfSpace& h : region) h.b = std::max(0.0, h.b - h.a.dot(x));
  return solve_qp3(H, g, region, Eigen::Vector3d::Zero(), {.report_active = false}).x;
}

}  // namespace nonobtuse
