// The three-variable active-set QP against brute force (every working set of
// up to three constraints) on random problems, plus known answers.
#include "remesh/guaranteed/qp3.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <limits>
#include <random>

namespace nonobtuse {
namespace {

// Minimum over all subsets S (|S| <= 3, independent) of the equality QP with
// S tight, among the solutions feasible for all constraints: the convex
// problem's optimum is one of them.
double brute_force(const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                   const std::vector<HalfSpace>& c, Eigen::Vector3d* best_x) {
  const int m = static_cast<int>(c.size());
  double best = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << m); ++mask) {
    const int k = __builtin_popcount(mask);
    if (k > 3) continue;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 + k, 3 + k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 + k);
    K.topLeftCorner(3, 3) = H;
    rhs.head(3) = -g;
    int r = 0;
    for (int i = 0; i < m; ++i) {
      if (!(mask >> i & 1)) continue;
      K.block(3 + r, 0, 1, 3) = c[i].a.transpose();
      K.block(0, 3 + r, 3, 1) = c[i].a;
      rhs[3 + r] = c[i].b;
      ++r;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < 3 + k) continue;
    const Eigen::Vector3d x = lu.solve(rhs).head(3);
    bool feasible = true;
    for (const HalfSpace& h : c) feasible = feasible && h.a.dot(x) <= h.b + 1e-9;
    if (!feasible) continue;
    const double f = 0.5 * x.dot(H * x) + g.dot(x);
    if (f < best) {
      best = f;
      *best_x = x;
    }
  }
  return best;
}

TEST(GuaranteedQp3, UnconstrainedAndOneConstraint) {
  const Eigen::Matrix3d H = Eigen::Vector3d(1, 2, 4).asDiagonal();
  const Eigen::Vector3d g(-1, -2, -4);  // minimiser (1, 1, 1)
  Qp3Result r = solve_qp3(H, g, {}, Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR((r.x - Eigen::Vector3d(1, 1, 1)).norm(), 0, 1e-12);
  // x <= 0.5: the minimiser moves onto the plane.
  r = solve_qp3(H, g, {{Eigen::Vector3d(1, 0, 0), 0.5}}, Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR((r.x - Eigen::Vector3d(0.5, 1, 1)).norm(), 0, 1e-12);
  ASSERT_EQ(r.active.size(), 1u);
  // A corner: x <= 0, y <= 0, z <= 0 from a start on it.
  r = solve_qp3(
      H, g,
      {{Eigen::Vector3d(1, 0, 0), 0}, {Eigen::Vector3d(0, 1, 0), 0}, {Eigen::Vector3d(0, 0, 1), 0}},
      Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x.norm(), 0, 1e-15);
  EXPECT_EQ(r.active.size(), 3u);
}

TEST(GuaranteedQp3, MatchesBruteForceOnRandomProblems) {
  std::mt19937 rng(12345);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> slack(0, 1);
  std::uniform_int_distribution<int> count(0, 9);
  int worse = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = n(rng);
    const Eigen::Matrix3d H = M.transpose() * M + 0.05 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d g(n(rng), n(rng), n(rng));
    const Eigen::Vector3d x0(n(rng), n(rng), n(rng));
    std::vector<HalfSpace> c;
    const int m = count(rng);
    for (int i = 0; i < m; ++i) {
      HalfSpace h;
      h.a = Eigen::Vector3d(n(rng), n(rng), n(rng));
      // Some constraints tight at the start, as the feasible region's planes
      // through the current vertex are in deform-to-fit.
      h.b = h.a.dot(x0) + (i % 3 == 0 ? 0.0 : slack(rng));
      c.push_back(h);
    }
    if (trial % 10 == 0 && m > 0) c.push_back(c.front());  // duplicated constraint
    const Qp3Result r = solve_qp3(H, g, c, x0);
    ASSERT_TRUE(r.converged) << "trial " << trial << ": " << r;
    for (const HalfSpace& h : c) EXPECT_LE(h.a.dot(r.x), h.b + 1e-9) << "trial " << trial;
    Eigen::Vector3d bx;
    const double best = brute_force(H, g, c, &bx);
    EXPECT_NEAR(r.objective, best, 1e-8 * (1 + std::abs(best))) << "trial " << trial;
    worse += r.objective > best + 1e-8 * (1 + std::abs(best));
    EXPECT_LE(r.objective, 0.5 * x0.dot(H * x0) + g.dot(x0) + 1e-12);
  }
  EXPECT_EQ(worse, 0);
}

TEST(GuaranteedQp3, IterationLimitStillFeasible) {
  const Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d g(-10, -10, -10);
  std::vector<HalfSpace> c;
  for (int i = 0; i < 6; ++i) {
    const double t = i * 0.9;
    c.push_back({Eigen::Vector3d(std::cos(t), std::sin(t), 0.3), 1});
  }
  const Qp3Result r = solve_qp3(H, g, c, Eigen::Vector3d::Zero(), {.max_iterations = 1});
  for (const HalfSpace& h : c) EXPECT_LE(h.a.dot(r.x), h.b + 1e-12);
  EXPECT_LE(r.objective, 0);
}

}  // namespace
}  // namespace nonobtuse
