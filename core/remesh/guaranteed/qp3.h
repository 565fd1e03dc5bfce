// A small exact quadratic program in three variables: the per-vertex step of
// the guaranteed method's deform-to-fit (seed 002), where the feasible region
// is a handful of half-spaces and the current position is always feasible.
#pragma once

#include <Eigen/Core>

#include <iosfwd>
#include <vector>

namespace nonobtuse {

struct HalfSpace {
  Eigen::Vector3d a{0, 0, 0};  // a . x <= b
  double b = 0;
};

// Every x at least as good as x0 for 0.5 x^T H x + g^T x lies in the
// ellipsoid (x - x*)^T H (x - x*) <= (x0 - x*)^T H (x0 - x*) around the
// unconstrained minimiser x*, hence in this ball around it (radius
// infinite when H is not numerically positive definite).
struct ImprovingBall {
  Eigen::Vector3d centre{0, 0, 0};  // x* = -H^-1 g
  double radius = 0;                // sqrt((x0 - x*)^T H (x0 - x*) / lambda_min(H))
};
ImprovingBall improving_ball(const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                             const Eigen::Vector3d& x0);

struct Qp3Options {
  int max_iterations = 200;   // active-set changes, >= 1; default 200
  double tolerance = 1e-12;   // relative to the problem's scale: zero step, multipliers, slack
  bool report_active = true;  // fill Qp3Result::active (a pass over the constraints); default on
  // improving_ball(H, g, x0) if the caller has it already; null: computed.
  const ImprovingBall* ball = nullptr;
};

struct Qp3Result {
  Eigen::Vector3d x{0, 0, 0};  // the minimiser (the start if not converged)
  double objective = 0;        // 0.5 x^T H x + g^T x at x
  int iterations = 0;
  bool converged = false;   // KKT conditions met within the tolerance
  std::vector<int> active;  // indices of the constraints active at x (<= 3)
};

// Minimises 0.5 x^T H x + g^T x subject to a_i . x <= b_i by the primal
// active-set method (Nocedal & Wright, Numerical Optimization, Alg. 16.3):
// each iterate stays feasible, so stopping early (iteration limit) still
// returns a feasible point no worse than x0. The working set has at most 3
// linearly independent constraints; each step solves its 6x6 KKT system
// exactly (full-pivot LU). Redundant or duplicated constraints are fine.
// Constraints that no point as good as x0 can reach are set aside first
// (every iterate is at least as good, so none of them could block a step).
// \pre H symmetric positive definite; x0 feasible (slack >= -tolerance).
// O(m + iterations * m'), m' the constraints kept.
Qp3Result solve_qp3(const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                    const std::vector<HalfSpace>& constraints, const Eigen::Vector3d& x0,
                    const Qp3Options& options = {});

std::ostream& operator<<(std::ostream& os, const Qp3Result& r);

}  // namespace nonobtuse
