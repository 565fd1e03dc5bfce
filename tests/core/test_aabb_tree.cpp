// AabbTree and closest_point_on_triangle: known answers per Voronoi region,
// degenerate triangles, and the tree against brute force on real meshes.
#include "geometry/aabb_tree.h"

#include "fixtures.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace nonobtuse {
namespace {

using namespace test;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Brute force over every triangle with the free function.
ClosestPoint brute_force(const TriangleMesh& m, const Vec3& q) {
  ClosestPoint best;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const Triangle& t = m.triangles[i];
    Vec3 bary;
    const Vec3 p = closest_point_on_triangle(q, m.positions[t[0]], m.positions[t[1]],
                                             m.positions[t[2]], &bary);
    const double d2 = (q - p).sqrnorm();
    if (d2 < best.sqr_distance) best = {p, static_cast<uint32_t>(i), d2, bary};
  }
  return best;
}

Vec3 segment_closest(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  const double t = len2 > 0 ? std::clamp(((p - a) | ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

void expect_barycentric_consistent(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                   const Vec3& bary, double tol) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(bary[k], -1e-12);
    EXPECT_LE(bary[k], 1 + 1e-12);
  }
  EXPECT_NEAR(bary[0] + bary[1] + bary[2], 1.0, 1e-12);
  EXPECT_LE((bary[0] * a + bary[1] * b + bary[2] * c - p).norm(), tol);
}

TEST(AabbTreeTriangle, EachVoronoiRegion) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  struct Case {
    Vec3 p, expected, bary;
  };
  const Case cases[] = {
      {{-1, -1, 3}, a, {1, 0, 0}},                        // corner a
      {{3, -1, -2}, b, {0, 1, 0}},                        // corner b
      {{-1, 3, 1}, c, {0, 0, 1}},                         // corner c
      {{1, -1, 0.5}, {1, 0, 0}, {0.5, 0.5, 0}},           // edge ab
      {{-2, 1.5, 0}, {0, 1.5, 0}, {0.25, 0, 0.75}},       // edge ca
      {{2, 2, -1}, {1, 1, 0}, {0, 0.5, 0.5}},             // edge bc
      {{0.5, 0.5, 4}, {0.5, 0.5, 0}, {0.5, 0.25, 0.25}},  // face
  };
  for (const Case& k : cases) {
    Vec3 bary;
    const Vec3 q = closest_point_on_triangle(k.p, a, b, c, &bary);
    EXPECT_LE((q - k.expected).norm(), 1e-15) << k.p;
    EXPECT_LE((bary - k.bary).norm(), 1e-15) << k.p;
  }
}

TEST(AabbTreeTriangle, DegenerateTrianglesGiveFiniteExactAnswers) {
  const Vec3 o(0.3, -0.2, 0.1), u(1, 0.5, -0.25);
  const std::vector<std::array<Vec3, 3>> degenerate = {
      {o, o, o},                        // a point
      {o, o, o + u},                    // a == b
      {o, o + u, o},                    // a == c
      {o + u, o, o},                    // b == c
      {o, o + u, o + 2 * u},            // collinear, c beyond b
      {o + u, o, o + 2 * u},            // collinear, a in the middle
      {o, o + 2 * u, o + u},            // collinear, c in the middle
      {o, o + u, o + u * (1 + 1e-12)},  // collinear up to rounding
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-3, 3);
  for (const auto& tri : degenerate) {
    for (int i = 0; i < 200; ++i) {
      const Vec3 p(coord(rng), coord(rng), coord(rng));
      Vec3 bary;
      const Vec3 q = closest_point_on_triangle(p, tri[0], tri[1], tri[2], &bary);
      ASSERT_TRUE(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]));
      double expected = kInf;
      for (int e = 0; e < 3; ++e)
        expected = std::min(expected, (p - segment_closest(p, tri[e], tri[(e + 1) % 3])).norm());
      EXPECT_NEAR((p - q).norm(), expected, 1e-12);
      expect_barycentric_consistent(q, tri[0], tri[1], tri[2], bary, 1e-12);
    }
  }
}

TEST(AabbTreeTriangle, ThinTriangleStaysExact) {
  // A needle of height 1e-6 over a length of 1: far from degenerate for the
  // threshold, so a point straight above its middle must get the plane distance.
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0.5, 1e-6, 0);
  const Vec3 p(0.5, 0.5e-6, 0.25);
  const Vec3 q = closest_point_on_triangle(p, a, b, c);
  EXPECT_NEAR((p - q).norm(), 0.25, 1e-15);
  EXPECT_NEAR(q[2], 0.0, 1e-15);
}

// Past 65536 triangles two threads build the root's subtrees at once: the same tree, so every
// query answers with the same triangle at the same distance, labelled or not.
TEST(AabbTree, TwoThreadsBuildTheTreeOfOne) {
  const TriangleMesh sphere = test::icosphere(6);  // 81,920 faces
  ASSERT_GT(sphere.triangles.size(), 65536u);
  std::vector<uint32_t> labels(sphere.triangles.size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<uint32_t>(i % 7);
  const AabbTree one(sphere), two(sphere, Parallelism{.threads = 2});
  const AabbTree one_labelled(sphere, labels), two_labelled(sphere, labels, {.threads = 2});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 20000; ++i) {
    const Vec3 q(u(rng), u(rng), u(rng));
    const ClosestPoint a = one.closest_point(q), b = two.closest_point(q);
    ASSERT_EQ(a.triangle, b.triangle) << i;
    ASSERT_EQ(a.sqr_distance, b.sqr_distance) << i;
    const uint32_t label = static_cast<uint32_t>(i % 7);
    const ClosestPoint c = one_labelled.closest_point_labelled(q, label),
                       d = two_labelled.closest_point_labelled(q, label);
    ASSERT_EQ(c.triangle, d.triangle) << i;
    ASSERT_EQ(c.sqr_distance, d.sqr_distance) << i;
  }
}

TEST(AabbTree, EmptyTree) {
  const AabbTree empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.size(), 0u);
  const AabbTree from_empty{TriangleMesh{}};
  EXPECT_TRUE(from_empty.empty());
  EXPECT_EQ(from_empty.closest_point(Vec3(0, 0, 0), 1.0).sqr_distance, kInf);
}

TEST(AabbTree, SingleTriangle) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const AabbTree tree(m);
  EXPECT_EQ(tree.size(), 1u);
  const ClosestPoint cp = tree.closest_point(Vec3(0.25, 0.25, 2));
  EXPECT_DOUBLE_EQ(cp.sqr_distance, 4.0);
  EXPECT_EQ(cp.triangle, 0u);
  EXPECT_LE((cp.point - Vec3(0.25, 0.25, 0)).norm(), 1e-15);
  EXPECT_LE((cp.barycentric - Vec3(0.5, 0.25, 0.25)).norm(), 1e-15);
}

void expect_matches_brute_force(const TriangleMesh& mesh, int queries, uint64_t seed) {
  const AabbTree tree(mesh);
  ASSERT_EQ(tree.size(), mesh.triangles.size());
  Vec3 lo = mesh.positions[0], hi = lo;
  for (const Vec3& p : mesh.positions) {
    lo.minimize(p);
    hi.maximize(p);
  }
  const double diag = (hi - lo).norm();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, 0.01 * diag);
  for (int i = 0; i < queries; ++i) {
    Vec3 q;
    if (i % 2 == 0) {
      // Anywhere in a box 40% larger than the mesh's.
      for (int k = 0; k < 3; ++k)
        q[k] = lo[k] - 0.2 * (hi[k] - lo[k]) + 1.4 * (hi[k] - lo[k]) * unit(rng);
    } else {
      // Near the surface, where many triangles compete.
      const Vec3& v = mesh.positions[mesh.triangles[rng() % mesh.triangles.size()][rng() % 3]];
      q = v + Vec3(noise(rng), noise(rng), noise(rng));
    }
    const ClosestPoint expected = brute_force(mesh, q);
    const ClosestPoint got = tree.closest_point(q);
    ASSERT_LE(std::abs(got.sqr_distance - expected.sqr_distance),
              1e-12 * (expected.sqr_distance + diag * diag * 1e-12))
        << "query " << i << " at " << q;
    ASSERT_LT(got.triangle, mesh.triangles.size());
    const Triangle& t = mesh.triangles[got.triangle];
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    EXPECT_NEAR((q - got.point).sqrnorm(), got.sqr_distance, 1e-12 * (got.sqr_distance + 1e-20));
    expect_barycentric_consistent(got.point, a, b, c, got.barycentric, 1e-9 * diag);
    // A bound just above the answer finds it too; one just below finds nothing.
    const ClosestPoint above = tree.closest_point(q, expected.sqr_distance * (1 + 1e-9) + 1e-300);
    EXPECT_NEAR(above.sqr_distance, got.sqr_distance, 1e-12 * (got.sqr_distance + 1e-20));
    if (expected.sqr_distance > 0) {
      EXPECT_EQ(tree.closest_point(q, expected.sqr_distance * (1 - 1e-9)).sqr_distance, kInf);
    }
  }
}

TEST(AabbTree, MatchesBruteForceOnSharedMeshes) {
  int tested = 0;
  for (const char* name : {"spot", "fandisk", "rocker-arm"}) {
    const std::optional<TriangleMesh> mesh = shared_obj_if_present(name);
    if (!mesh) continue;
    SCOPED_TRACE(name);
    expect_matches_brute_force(*mesh, 400, 42);
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no shared meshes at " << test::shared_mesh("");
}

TEST(AabbTree, MatchesBruteForceOnIcosphere) {
  expect_matches_brute_force(icosphere(4), 1000, 3);
}

TEST(AabbTree, CoincidentAndDegenerateTriangles) {
  // Many copies of the same triangles (identical centroids) plus zero-area ones:
  // the median split must still terminate and queries must stay exact.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}};
  for (int i = 0; i < 500; ++i) {
    m.triangles.push_back({0, 1, 2});
    m.triangles.push_back({3, 4, 5});  // collinear
    m.triangles.push_back({3, 3, 3});  // a point
  }
  expect_matches_brute_force(m, 300, 11);
}

TEST(AabbTree, BoundedQueryReturnsInfinityWhenNothingIsWithinTheBound) {
  const TriangleMesh sphere = icosphere(3);
  const AabbTree tree(sphere);
  const Vec3 q(3, 0, 0);  // about 2 from the unit sphere
  const ClosestPoint unbounded = tree.closest_point(q);
  EXPECT_NEAR(std::sqrt(unbounded.sqr_distance), 2.0, 1e-2);
  const ClosestPoint none = tree.closest_point(q, 1.0);
  EXPECT_EQ(none.sqr_distance, kInf);
  EXPECT_EQ(tree.closest_point(q, 0.0).sqr_distance, kInf);
  const ClosestPoint found = tree.closest_point(q, 4.5);
  EXPECT_EQ(found.sqr_distance, unbounded.sqr_distance);
  EXPECT_EQ(found.triangle, unbounded.triangle);
}

TEST(AabbTree, AnyWithinAgreesWithTheClosestPoint) {
  const TriangleMesh sphere = icosphere(4);
  const AabbTree tree(sphere);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-1.5, 1.5), radius(0, 0.5);
  int inside = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 q(coord(rng), coord(rng), coord(rng));
    const double r2 = std::pow(radius(rng), 2);
    const double d2 = tree.closest_point(q).sqr_distance;
    ASSERT_EQ(tree.any_within(q, r2), d2 <= r2) << "query " << i;
    // At exactly the distance: within.
    ASSERT_TRUE(tree.any_within(q, d2)) << "query " << i;
    inside += d2 <= r2;
  }
  EXPECT_GT(inside, 400);  // both answers occur
  EXPECT_LT(inside, 3600);
  EXPECT_FALSE(AabbTree().any_within(Vec3(0, 0, 0), 1e300));
}

// Labels by octant and by a random draw (many small mixed subtrees), and more labels than the
// nodes can name (>= 0xffff): a labelled query gives the distance of the closest triangle of
// that label by brute force, and any_other_label_within agrees with the others' closest one.
TEST(AabbTree, LabelledQueriesMatchBruteForcePerLabel) {
  const TriangleMesh sphere = icosphere(3);
  std::mt19937_64 rng(5);
  std::vector<std::vector<uint32_t>> labellings(3, std::vector<uint32_t>(sphere.triangles.size()));
  for (size_t t = 0; t < sphere.triangles.size(); ++t) {
    const Triangle& tri = sphere.triangles[t];
    const Vec3 c = sphere.positions[tri[0]] + sphere.positions[tri[1]] + sphere.positions[tri[2]];
    labellings[0][t] = (c[0] > 0) + 2 * (c[1] > 0) + 4 * (c[2] > 0);
    labellings[1][t] = static_cast<uint32_t>(rng() % 5);
    labellings[2][t] = 0xfffe + static_cast<uint32_t>(rng() % 3);  // 0xfffe, 0xffff, 0x10000
  }
  std::uniform_real_distribution<double> coord(-1.5, 1.5);
  for (const std::vector<uint32_t>& labels : labellings) {
    const AabbTree tree(sphere, labels);
    const AabbTree plain(sphere);
    std::vector<uint32_t> names(labels);
    std::sort(names.begin(), names.end());
    names.erase(std::unique(names.begin(), names.end()), names.end());
    for (int i = 0; i < 300; ++i) {
      const Vec3 q(coord(rng), coord(rng), coord(rng));
      // Unlabelled queries are those of the tree without labels.
      const ClosestPoint all = tree.closest_point(q);
      ASSERT_EQ(all.triangle, plain.closest_point(q).triangle);
      for (uint32_t label : names) {
        double own = kInf, others = kInf;
        for (size_t t = 0; t < sphere.triangles.size(); ++t) {
          const Triangle& tri = sphere.triangles[t];
          const Vec3 p = closest_point_on_triangle(
              q, sphere.positions[tri[0]], sphere.positions[tri[1]], sphere.positions[tri[2]]);
          double& d2 = labels[t] == label ? own : others;
          d2 = std::min(d2, (q - p).sqrnorm());
        }
        const ClosestPoint cp = tree.closest_point_labelled(q, label);
        ASSERT_EQ(labels[cp.triangle], label) << "query " << i;
        ASSERT_NEAR(cp.sqr_distance, own, 1e-12) << "query " << i;
        // A bound below the label's distance finds nothing, one above finds the same.
        EXPECT_EQ(tree.closest_point_labelled(q, label, own * (1 - 1e-6)).sqr_distance, kInf);
        EXPECT_EQ(tree.closest_point_labelled(q, label, own * (1 + 1e-6)).triangle, cp.triangle);
        EXPECT_EQ(tree.any_other_label_within(q, label, others * (1 + 1e-9)), others < kInf);
        EXPECT_FALSE(tree.any_other_label_within(q, label, others * (1 - 1e-6)));
      }
    }
  }
}

TEST(AabbTree, ConstQueriesFromSeveralThreads) {
  const TriangleMesh sphere = icosphere(4);
  const AabbTree tree(sphere);
  std::vector<Vec3> queries;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(-1.5, 1.5);
  for (int i = 0; i < 4000; ++i) queries.emplace_back(coord(rng), coord(rng), coord(rng));
  std::vector<double> serial;
  for (const Vec3& q : queries) serial.push_back(tree.closest_point(q).sqr_distance);
  std::vector<std::vector<double>> parallel(4);
  std::vector<std::thread> threads;
  for (auto& out : parallel) {
    threads.emplace_back([&tree, &queries, &out] {
      for (const Vec3& q : queries) out.push_back(tree.closest_point(q).sqr_distance);
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& out : parallel) EXPECT_EQ(out, serial);
}

TEST(AabbTree, TreeOutlivesItsMesh) {
  AabbTree tree;
  {
    const TriangleMesh sphere = icosphere(2);
    tree = AabbTree(sphere);
  }
  EXPECT_EQ(tree.size(), 320u);
  EXPECT_NEAR(std::sqrt(tree.closest_point(Vec3(0, 0, 0)).sqr_distance), 1.0, 0.05);
}

}  // namespace
}  // namespace nonobtuse
