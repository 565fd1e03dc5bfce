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

// A unit vector orthogonal to `axis` pointing towards `towards` (any
// orthogonal direction if `towards` is on the axis).
Eigen::Vector3d radial(const Eigen::Vector3d& axis, const Eigen::Vector3d& towards) {
  Eigen::Vector3d r = towards - towards.dot(axis) * axis;
  if (r.norm() < 1e-12 * (1 + towards.norm())) r = axis.unitOrthogonal();
  return r.normalized();
}

// An angle in [0, π] as its cosine and sine: the region needs no angle
// itself, only comparisons, sums and the cosines and sines of sums, which
// the addition formulas give without a transcendental call.
struct Turn {
  double c = 1, s = 0;
  static Turn between(const Eigen::Vector3d& u, const Eigen::Vector3d& unit_axis) {
    const double c = std::clamp(u.dot(unit_axis) / u.norm(), -1.0, 1.0);
    return {c, std::sqrt(std::max(0.0, 1 - c * c))};
  }
  Turn operator+(const Turn& o) const { return {c * o.c - s * o.s, s * o.c + c * o.s}; }
  Turn operator-(const Turn& o) const { return {c * o.c + s * o.s, s * o.c - c * o.s}; }
};

// Constraints on the angle at apex `a` of triangle (a, other, v) as v
// moves, measured between (v - a) and the unit edge direction `axis`: at
// least θmin (`lower`) and at most β < 90° (`upper`).
void apex_constraints(const Eigen::Vector3d& a, const Eigen::Vector3d& axis,
                      const Eigen::Vector3d& v, const Turn& min_angle, bool lower, const Turn& beta,
                      bool upper, std::vector<HalfSpace>& out) {
  if (!lower && !upper) return;
  const Eigen::Vector3d r = radial(axis, v - a);
  // Outside the cone of half-angle θmin: the tangent plane along the
  // generator at azimuth r; its normal is that generator turned by +90°
  // (cos(θ + 90°) = -sin θ, sin(θ + 90°) = cos θ), unit as axis ⟂ r.
  if (lower) out.push_back(front_of_unit(a, -min_angle.s * axis + min_angle.c * r));
  // Inside the cone of half-angle β: the inscribed square pyramid with an
  // edge at azimuth r (v lies on the diagonal towards that edge).
  if (upper) {
    const Eigen::Vector3d s = axis.cross(r);
    // The pyramid's edges at azimuths 0°, 90°, 180°, 270° from r: unit, with
    // cos β² between neighbours, so every face normal has the same length.
    const double c = beta.c, sn = beta.s;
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
  const Turn min_angle{std::cos(min_rad), std::sin(min_rad)};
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
    const Eigen::Vector3d m = 0.5 * (p + q);
    const double to_v = (v - m).norm();
    // How far v is from this edge's planes: U and V (the angles at p and q
    // stay <= 90°) and R (outside the Thales sphere of e, towards v).
    double nearest = std::min({(v - p).dot(axis), (q - v).dot(axis), to_v - 0.5 * length});
    // θmin at p and q, and at v through the angles at p and q: they stay
    // below β_p + β_q = π - θmin, the slack π - θmin - α_p - α_q (the angle
    // at v less θmin) split evenly, β <= 90° (no constraint at 90°).
    Turn alpha_p, alpha_q, beta_p, beta_q;
    bool lower_p = false, lower_q = false, upper_p = false, upper_q = false;
    if (min_rad > 0) {
      alpha_p = Turn::between(v - p, axis);
      alpha_q = Turn::between(v - q, -axis);
      const Turn sum = alpha_p + alpha_q;  // in [0, π]: π less the angle at v
      // cos of the slack: cos(π - θmin - σ) = -cos(θmin + σ), slack in [0, π].
      const double cos_slack = sum.c > -min_angle.c ? -(min_angle + sum).c : 1.0;
      const Turn half{std::sqrt(std::max(0.0, 0.5 * (1 + cos_slack))),
                      std::sqrt(std::max(0.0, 0.5 * (1 - cos_slack)))};
      beta_p = alpha_p + half;
      beta_q = alpha_q + half;
      // α >= θmin: sin(α - θmin) >= 0, as α - θmin lies in [-θmin, π - θmin].
      const double below_p = (alpha_p - min_angle).s, below_q = (alpha_q - min_angle).s;
      lower_p = below_p >= 0;
      lower_q = below_q >= 0;
      upper_p = beta_p.c > 1e-9;
      upper_q = beta_q.c > 1e-9;
      // The cone's tangent plane lies |v - a| sin(α - θmin) from v; the
      // pyramid's nearest faces |v - a| sin(β - α) / sqrt(1 + cos² β).
      const double dp = (v - p).norm(), dq = (v - q).norm();
      if (lower_p) nearest = std::min(nearest, dp * below_p);
      if (lower_q) nearest = std::min(nearest, dq * below_q);
      if (upper_p) nearest = std::min(nearest, dp * half.s / std::sqrt(1 + beta_p.c * beta_p.c));
      if (upper_q) nearest = std::min(nearest, dq * half.s / std::sqrt(1 + beta_q.c * beta_q.c));
    }
    // Beyond the reach (with a margin for the rounding of these distances)
    // none of them can matter.
    if (nearest > options.reach * (1 + 1e-6) + 1e-9 * (length + to_v)) continue;
    out.push_back(front_of_unit(p, axis));
    out.push_back(front_of_unit(q, -axis));
    const Eigen::Vector3d dir = to_v > 0 ? Eigen::Vector3d((v - m) / to_v) : radial(axis, v - m);
    out.push_back(front_of_unit(m + 0.5 * length * dir, dir));
    if (min_rad <= 0) continue;
    apex_constraints(p, axis, v, min_angle, lower_p, beta_p, upper_p, out);
    apex_constraints(q, -axis, v, min_angle, lower_q, beta_q, upper_q, out);
  }
}

Eigen::Vector3d feasible_step(const Vec3& v, const std::vector<Vec3>& ring,
                              const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                              const FeasibleRegionOptions& options) {
  // Every QP iterate is at least as good as d = 0, so it lies in the
  // improving ball (see solve_qp3): planes farther from v than the ball
  // reaches are left out of the region.
  const ImprovingBall ball = improving_ball(H, g, Eigen::Vector3d::Zero());
  FeasibleRegionOptions near = options;
  near.reach = std::min(options.reach, ball.centre.norm() + ball.radius);
  std::vector<HalfSpace> region;
  feasible_region(v, ring, near, region);
  const Eigen::Vector3d x = to_eigen(v);
  for (HalfSpace& h : region) h.b = std::max(0.0, h.b - h.a.dot(x));
  return solve_qp3(H, g, region, Eigen::Vector3d::Zero(), {.report_active = false, .ball = &ball})
      .x;
}

}  // namespace nonobtuse
