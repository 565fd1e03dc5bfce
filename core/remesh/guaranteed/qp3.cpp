// Primal active-set QP in three variables (Nocedal & Wright, "Numerical
// Optimization", 2nd ed., Algorithm 16.3). Seed 002 (Li & Zhang) solves the
// same per-vertex QP with OOQP; three variables and a dozen half-spaces are
// far below what an interior-point package is for, and an active-set method
// keeps every iterate feasible, which is what guarantees the angle bound.
#include "remesh/guaranteed/qp3.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

namespace nonobtuse {

namespace {

// The step p of the equality-constrained subproblem (min 0.5 p^T H p +
// grad^T p, a_w . p = 0 over the working set) and its multipliers, as
// (p, lambda). Through the Schur complement A H^-1 A^T (k <= 3): ~5x cheaper
// than LU of the 6x6 KKT matrix, which remains the fallback when the
// complement is near singular (nearly dependent working constraints).
Eigen::Matrix<double, 6, 1> equality_step(const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hinv,
                                          const Eigen::Vector3d& grad, const HalfSpace* const* rows,
                                          int k) {
  Eigen::Matrix<double, 6, 1> sol = Eigen::Matrix<double, 6, 1>::Zero();
  const Eigen::Vector3d q = Hinv * grad;
  if (k == 0) {
    sol.head<3>() = -q;
    return sol;
  }
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int r = 0; r < k; ++r) A.row(r) = rows[r]->a.transpose();
  const Eigen::Matrix3d B = Hinv * A.transpose();
  Eigen::Matrix3d S = A * B;
  for (int r = k; r < 3; ++r) S(r, r) = 1;
  const Eigen::Vector3d rhs = -(A * q);
  const double det = S.determinant();
  if (std::abs(det) > 1e-6 * std::pow(S.norm(), 3)) {
    const Eigen::Vector3d mu = S.inverse() * rhs;
    sol.head<3>() = -(q + B * mu);
    for (int r = 0; r < k; ++r) sol[3 + r] = mu[r];
    return sol;
  }
  Eigen::Matrix<double, 6, 6> K = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  K.topLeftCorner<3, 3>() = H;
  b.head<3>() = -grad;
  for (int r = 0; r < 3; ++r) {
    if (r < k) {
      const Eigen::Vector3d& a = rows[r]->a;
      K.block<1, 3>(3 + r, 0) = a.transpose();
      K.block<3, 1>(0, 3 + r) = a;
    } else {
      K(3 + r, 3 + r) = 1;
    }
  }
  return K.fullPivLu().solve(b);
}

}  // namespace

ImprovingBall improving_ball(const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                             const Eigen::Vector3d& x0) {
  ImprovingBall ball;
  ball.centre = -(H.inverse() * g);
  const double c = std::max(0.0, (x0 - ball.centre).dot(H * (x0 - ball.centre)));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(H, Eigen::EigenvaluesOnly);
  const double lambda_min = eigen.eigenvalues()[0];
  ball.radius = lambda_min > 0 && std::isfinite(ball.centre.squaredNorm())
                    ? std::sqrt(c / lambda_min)
                    : std::numeric_limits<double>::infinity();
  return ball;
}

Qp3Result solve_qp3(const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                    const std::vector<HalfSpace>& constraints, const Eigen::Vector3d& x0,
                    const Qp3Options& options) {
  const int m = static_cast<int>(constraints.size());
  // Tolerances scale with the data so that millimetres and metres behave alike.
  const double scale_x = 1 + x0.norm();
  const double tol = options.tolerance;
  Eigen::Vector3d x = x0;
  Qp3Result result;
  const Eigen::Matrix3d Hinv = H.inverse();

  // Every iterate is at least as good as x0, so all of them lie in the
  // improving ball; a constraint the ball cannot reach never blocks a step.
  // Most of a ring's constraints are far from a small step: the rest are
  // kept (`kept`, as indices into `constraints`), with a margin for rounding.
  const ImprovingBall ball = options.ball ? *options.ball : improving_ball(H, g, x0);
  const Eigen::Vector3d& centre = ball.centre;
  const double reach = ball.radius * (1 + 1e-6) + 1e-9 * (centre.norm() + scale_x);
  constexpr int kInline = 128;
  int kept_inline[kInline];
  std::vector<int> kept_heap;
  int* kept = kept_inline;
  if (m > kInline) {
    kept_heap.resize(size_t(m));
    kept = kept_heap.data();
  }
  int n = 0;
  for (int i = 0; i < m; ++i) {
    const HalfSpace& h = constraints[i];
    const double gap = h.b - h.a.dot(centre);
    if (!(gap > reach * h.a.norm() + 1e-9 * std::abs(h.b))) kept[n++] = i;
  }
  // Working set: positions in `kept`.
  int working[3];
  int k = 0;
  char in_working_inline[kInline] = {};
  std::vector<char> in_working_heap;
  char* in_working = in_working_inline;
  if (n > kInline) {
    in_working_heap.assign(size_t(n), 0);
    in_working = in_working_heap.data();
  }

  // The working set starts empty: a constraint tight at x0 that the step
  // would violate blocks with a zero step and joins then, which keeps the
  // working set linearly independent.
  for (int it = 0; it < options.max_iterations; ++it) {
    result.iterations = it + 1;
    const HalfSpace* rows[3] = {};
    for (int r = 0; r < k; ++r) rows[r] = &constraints[size_t(kept[working[r]])];
    const Eigen::Matrix<double, 6, 1> sol = equality_step(H, Hinv, H * x + g, rows, k);
    const Eigen::Vector3d p = sol.head<3>();
    const double p_norm = p.norm();
    if (p_norm <= tol * 1e3 * scale_x) {
      // At the minimiser on the working set: drop the most negative multiplier.
      int drop = -1;
      double most_negative = -tol * 1e3 * (1 + g.norm() + (H * x).norm());
      for (int r = 0; r < k; ++r) {
        if (sol[3 + r] < most_negative) {
          most_negative = sol[3 + r];
          drop = r;
        }
      }
      if (drop < 0) {
        result.converged = true;
        break;
      }
      in_working[working[drop]] = 0;
      working[drop] = working[--k];
      continue;
    }
    // Longest feasible step along p, blocked by the first constraint it meets.
    double alpha = 1;
    int blocking = -1;
    for (int j = 0; j < n; ++j) {
      if (in_working[j]) continue;
      const HalfSpace& h = constraints[size_t(kept[j])];
      const double ap = h.a.dot(p);
      if (ap <= tol * h.a.norm() * p_norm) continue;
      const double slack = std::max(0.0, h.b - h.a.dot(x));
      const double step = slack / ap;
      if (step < alpha) {
        alpha = step;
        blocking = j;
      }
    }
    x += alpha * p;
    if (blocking >= 0) {
      // With three independent constraints working, p is zero in exact
      // arithmetic; nearly dependent ones (seen on deform-to-fit's regions)
      // leave a rounding-sized p that a fourth constraint blocks. x is still
      // feasible: stop there, unconverged, rather than grow the working set.
      if (k == 3) break;
      working[k++] = blocking;
      in_working[blocking] = 1;
    }
  }
  result.x = x;
  result.objective = 0.5 * x.dot(H * x) + g.dot(x);
  if (options.report_active) {
    for (int i = 0; i < m; ++i) {
      const double slack = constraints[i].b - constraints[i].a.dot(x);
      if (slack <= tol * 1e3 * (1 + std::abs(constraints[i].b) + constraints[i].a.norm() * scale_x))
        result.active.push_back(i);
    }
  }
  return result;
}

std::ostream& operator<<(std::ostream& os, const Qp3Result& r) {
  os << "qp3: x = (" << r.x[0] << ", " << r.x[1] << ", " << r.x[2] << "), objective " << r.objective
     << ", " << r.iterations << " iterations, " << (r.converged ? "converged" : "NOT converged")
     << ", " << r.active.size() << " active";
  return os;
}

}  // namespace nonobtuse
