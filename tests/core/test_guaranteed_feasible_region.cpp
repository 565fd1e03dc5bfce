// The linearised feasible region: contains the vertex, and no move inside it
// takes any triangle of the one-ring outside [30°, 90°]; the QP moves within it.
#include "remesh/guaranteed/feasible_region.h"

#include "quality/mesh_quality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace nonobtuse {
namespace {

bool inside(const std::vector<HalfSpace>& region, const Vec3& x, double tol = 0) {
  for (const HalfSpace& h : region)
    if (h.a.dot(Eigen::Vector3d(x[0], x[1], x[2])) > h.b + tol) return false;
  return true;
}

// Worst angles over the triangles (x, ring[i], ring[i+1]).
TriangleAngles ring_angles(const Vec3& x, const std::vector<Vec3>& ring) {
  TriangleAngles worst{180, 0};
  for (size_t i = 0; i < ring.size(); ++i) {
    const TriangleAngles a = triangle_angles(x, ring[i], ring[(i + 1) % ring.size()]);
    worst.min_deg = std::min(worst.min_deg, a.min_deg);
    worst.max_deg = std::max(worst.max_deg, a.max_deg);
  }
  return worst;
}

// A random valence-4..7 one-ring whose triangles are all in [30°, 90°]:
// a jittered regular ring around a jittered centre, redrawn until in bound.
void random_ring(std::mt19937& rng, Vec3& v, std::vector<Vec3>& ring) {
  std::uniform_int_distribution<int> valence(4, 7);
  std::normal_distribution<double> jitter(0, 0.12);
  for (;;) {
    const int k = valence(rng);
    ring.clear();
    // Valence 4 and 5 as pyramids, the others near-flat.
    const double height = k < 6 ? 0.5 : 0.0;
    for (int i = 0; i < k; ++i) {
      const double t = 2 * M_PI * i / k;
      ring.push_back(Vec3(std::cos(t) + jitter(rng), std::sin(t) + jitter(rng), jitter(rng)));
    }
    v = Vec3(jitter(rng), jitter(rng), height + jitter(rng));
    const TriangleAngles a = ring_angles(v, ring);
    if (a.min_deg >= 30 && a.max_deg <= 90) return;
  }
}

TEST(GuaranteedFeasibleRegion, MovesInsideKeepTheBound) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  size_t accepted = 0, tried = 0, out_of_bound = 0;
  for (int ring_no = 0; ring_no < 300; ++ring_no) {
    Vec3 v;
    std::vector<Vec3> ring;
    random_ring(rng, v, ring);
    const std::vector<HalfSpace> region = feasible_region(v, ring);
    ASSERT_TRUE(inside(region, v, 1e-12)) << "ring " << ring_no << ": v outside its own region";
    for (double radius : {0.5, 0.2, 0.05}) {
      for (int s = 0; s < 200; ++s) {
        const Vec3 x = v + radius * Vec3(u(rng), u(rng), u(rng));
        ++tried;
        const TriangleAngles any = ring_angles(x, ring);
        out_of_bound += any.min_deg < 30 || any.max_deg > 90;
        if (!inside(region, x)) continue;
        ++accepted;
        const TriangleAngles a = ring_angles(x, ring);
        ASSERT_GE(a.min_deg, 30 - 1e-9) << "ring " << ring_no;
        ASSERT_LE(a.max_deg, 90 + 1e-9) << "ring " << ring_no;
      }
    }
  }
  std::cout << "feasible region: " << accepted << " of " << tried << " random moves inside, "
            << out_of_bound << " would leave the bound\n";
  EXPECT_GT(accepted, tried / 50);      // the region is not just the point itself
  EXPECT_GT(out_of_bound, tried / 20);  // and the moves do test it
}

TEST(GuaranteedFeasibleRegion, NinetyDegreeOnlyIsLarger) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  size_t with_min = 0, without_min = 0;
  for (int ring_no = 0; ring_no < 100; ++ring_no) {
    Vec3 v;
    std::vector<Vec3> ring;
    random_ring(rng, v, ring);
    const auto both = feasible_region(v, ring);
    const auto ninety = feasible_region(v, ring, {.min_angle_deg = 0});
    for (int s = 0; s < 300; ++s) {
      const Vec3 x = v + 0.2 * Vec3(u(rng), u(rng), u(rng));
      with_min += inside(both, x);
      if (inside(ninety, x)) {
        ++without_min;
        EXPECT_LE(ring_angles(x, ring).max_deg, 90 + 1e-9);
      }
    }
  }
  EXPECT_GE(without_min, with_min);
}

// The deform-to-fit step: the QP towards a far target lands inside the
// region, hence in bound, and is no farther from the target than v.
TEST(GuaranteedFeasibleRegion, QpStepStaysInBound) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int ring_no = 0; ring_no < 300; ++ring_no) {
    Vec3 v;
    std::vector<Vec3> ring;
    random_ring(rng, v, ring);
    const std::vector<HalfSpace> region = feasible_region(v, ring);
    const Vec3 target = v + Vec3(u(rng), u(rng), u(rng));
    // min |x - target|^2 = 0.5 x^T (2I) x - 2 target . x + const
    const Eigen::Matrix3d H = 2 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d g = -2 * Eigen::Vector3d(target[0], target[1], target[2]);
    const Qp3Result r = solve_qp3(H, g, region, Eigen::Vector3d(v[0], v[1], v[2]));
    ASSERT_TRUE(r.converged) << r;
    const Vec3 x(r.x[0], r.x[1], r.x[2]);
    const TriangleAngles a = ring_angles(x, ring);
    EXPECT_GE(a.min_deg, 30 - 1e-7) << "ring " << ring_no;
    EXPECT_LE(a.max_deg, 90 + 1e-7) << "ring " << ring_no;
    EXPECT_LE((x - target).norm(), (v - target).norm() + 1e-12);
  }
}

// A region limited to a reach keeps every half-space of the full region
// whose plane comes within that reach of v (the ring edges it leaves out
// have all their planes beyond it), and feasible_step, which limits the
// region to what its QP can reach, takes the same step as the full region.
TEST(GuaranteedFeasibleRegion, ReachKeepsEveryPlaneWithinIt) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> reach_of(0.001, 0.5);
  size_t left_out = 0, planes = 0;
  for (int ring_no = 0; ring_no < 300; ++ring_no) {
    Vec3 v;
    std::vector<Vec3> ring;
    random_ring(rng, v, ring);
    const Eigen::Vector3d x(v[0], v[1], v[2]);
    const std::vector<HalfSpace> full = feasible_region(v, ring);
    const double reach = reach_of(rng);
    const std::vector<HalfSpace> near = feasible_region(v, ring, {.reach = reach});
    for (const HalfSpace& h : full) {
      ++planes;
      const bool kept = std::any_of(near.begin(), near.end(),
                                    [&](const HalfSpace& n) { return n.a == h.a && n.b == h.b; });
      left_out += !kept;
      if (h.b - h.a.dot(x) <= reach) {
        EXPECT_TRUE(kept) << "ring " << ring_no << ": a plane " << h.b - h.a.dot(x)
                          << " from v left out at reach " << reach;
      }
    }
    // A step towards a random target, as deform-to-fit's.
    const Vec3 target = v + 0.3 * Vec3(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d H = 2 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d g =
        -2 * Eigen::Vector3d(target[0] - v[0], target[1] - v[1], target[2] - v[2]);
    std::vector<HalfSpace> shifted = full;
    for (HalfSpace& h : shifted) h.b = std::max(0.0, h.b - h.a.dot(x));
    const Eigen::Vector3d expected = solve_qp3(H, g, shifted, Eigen::Vector3d::Zero()).x;
    EXPECT_LE((feasible_step(v, ring, H, g) - expected).norm(), 1e-12) << "ring " << ring_no;
  }
  EXPECT_GT(left_out, planes / 4) << "the reach leaves planes out";
}

}  // namespace
}  // namespace nonobtuse
