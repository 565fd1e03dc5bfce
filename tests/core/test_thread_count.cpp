// Issue 19: a method's output does not depend on how many threads it runs on. The guaranteed
// method's fit, flips, thin-part and miss searches run in parallel; each must give the bytes
// one thread gives, on closed shared meshes (spot, fandisk: creases and corners snapped) and on
// open input (the boundary's fit, merges and growth). isotropic's relaxation (also local's
// initialisation) runs its sweep in levels: the same bytes too.
#include "fixtures.h"
#include "quality/mesh_quality.h"
#include "remesh/remesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

struct Run {
  TriangleMesh out;
  GuaranteedReport report;
};

Run guaranteed_on(const TriangleMesh& in, double L, unsigned threads) {
  RemeshOptions options{.method = RemeshMethod::kGuaranteed, .target_edge_length = L};
  options.parallelism.threads = threads;
  MethodReport method;
  Run run;
  run.out = remesh(in, options, {}, &method);
  run.report = std::get<GuaranteedReport>(method.details);
  return run;
}

bool same_bytes(const TriangleMesh& a, const TriangleMesh& b) {
  return a.positions.size() == b.positions.size() && a.triangles.size() == b.triangles.size() &&
         std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)) ==
             0 &&
         std::memcmp(a.triangles.data(), b.triangles.data(),
                     a.triangles.size() * sizeof(Triangle)) == 0;
}

void expect_same_on_one_and_two_threads(const TriangleMesh& in, double L, const std::string& what) {
  const Run one = guaranteed_on(in, L, 1), two = guaranteed_on(in, L, 2);
  ASSERT_GT(one.out.triangles.size(), 0u) << what;
  EXPECT_TRUE(same_bytes(one.out, two.out)) << what;
  // The sweeps' own counts too: the same moves were made, not just the same result.
  EXPECT_EQ(one.report.fit.moves, two.report.fit.moves) << what;
  EXPECT_EQ(one.report.fit.evaluations, two.report.fit.evaluations) << what;
  EXPECT_EQ(one.report.fit.rejected, two.report.fit.rejected) << what;
  EXPECT_EQ(one.report.flips, two.report.flips) << what;
  EXPECT_EQ(one.report.valence_flips, two.report.valence_flips) << what;
  EXPECT_EQ(one.report.missed_pulls, two.report.missed_pulls) << what;
  EXPECT_GT(one.report.fit.moves, 0u) << what;
  const MeshQuality q = measure_quality(two.out, {});
  EXPECT_EQ(q.triangles_outside_bound, 0u) << what;
}

TEST(ThreadCount, GuaranteedGivesTheSameBytesOnOneAndTwoThreadsOnSharedMeshes) {
  for (const char* name : {"spot", "fandisk"}) {
    const TriangleMesh in = test::read_shared_obj(name);
    expect_same_on_one_and_two_threads(in, test::peer_length(measure_quality(in)), name);
  }
}

TEST(ThreadCount, GuaranteedGivesTheSameBytesOnOneAndTwoThreadsOnAnOpenSheet) {
  const TriangleMesh relief = test::grid(
      40,
      [](int i, int j) {
        const double x = i / 40.0, y = j / 40.0;
        return Vec3(x, y, 0.08 * std::sin(6 * x) * std::cos(5 * y));
      },
      [](int i, int j) { return (i + j) % 2 == 0; });
  expect_same_on_one_and_two_threads(relief, 0.04, "relief");
}

TEST(ThreadCount, IsotropicAndLocalGiveTheSameBytesOnOneAndTwoThreads) {
  for (const char* name : {"cheburashka", "spot"}) {
    const TriangleMesh in = test::read_shared_obj(name);
    const double L = test::peer_length(measure_quality(in));
    for (RemeshMethod method : {RemeshMethod::kIsotropic, RemeshMethod::kLocal}) {
      RemeshOptions options{.method = method, .target_edge_length = L};
      const TriangleMesh one = remesh(in, options);
      options.parallelism.threads = 2;
      const TriangleMesh two = remesh(in, options);
      ASSERT_GT(one.triangles.size(), 0u) << name;
      EXPECT_TRUE(same_bytes(one, two)) << name << " " << to_string(method);
    }
  }
}

}  // namespace
}  // namespace nonobtuse
