// The data-parallel facility (core/parallel/parallel_for.h) and what it promises the stages that
// use it: every index once, chunk bounds independent of the thread count, errors rethrown, and
// the report's distance the same bytes on 1, 2 and 3 threads.
#include "fixtures.h"
#include "parallel/parallel_for.h"
#include "quality/surface_distance.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace nonobtuse {
namespace {

using Chunk = std::tuple<size_t, size_t, size_t>;

std::set<Chunk> chunks_of(size_t n, size_t grain, unsigned threads) {
  std::set<Chunk> seen;
  std::mutex m;
  parallel_chunks(n, grain, {threads}, [&](size_t c, size_t b, size_t e) {
    const std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(seen.emplace(c, b, e).second) << "chunk " << c << " ran twice";
  });
  return seen;
}

TEST(ParallelFor, ChunksCoverTheRangeOnceWhateverTheThreads) {
  const std::set<Chunk> one = chunks_of(1001, 100, 1);
  ASSERT_EQ(one.size(), 11u);
  EXPECT_EQ(*one.rbegin(), Chunk(10, 1000, 1001));
  size_t covered = 0;
  for (const auto& [c, b, e] : one) covered += e - b;
  EXPECT_EQ(covered, 1001u);
  EXPECT_EQ(chunks_of(1001, 100, 2), one);
  EXPECT_EQ(chunks_of(1001, 100, 7), one);
  EXPECT_EQ(chunks_of(1001, 100, 0), one);  // one per core
  EXPECT_TRUE(chunks_of(0, 100, 4).empty());
  EXPECT_EQ(chunk_count(0, 8), 0u);
  EXPECT_EQ(chunk_count(8, 8), 1u);
  EXPECT_EQ(chunk_count(9, 8), 2u);
}

TEST(ParallelFor, TheFirstErrorReachesTheCallerAfterTheOthersStop) {
  std::atomic<int> running{0}, peak{0};
  EXPECT_THROW(parallel_chunks(64, 1, {4},
                               [&](size_t c, size_t, size_t) {
                                 const int now = ++running;
                                 int p = peak;
                                 while (now > p && !peak.compare_exchange_weak(p, now)) {
                                 }
                                 --running;
                                 if (c == 3) throw std::runtime_error("chunk 3");
                               }),
               std::runtime_error);
  EXPECT_EQ(running.load(), 0);  // nothing still runs when the error arrives
  EXPECT_LE(peak.load(), 4);
}

// A sweep in levels: every item once, and no item of a level starts before the level below is
// done, on any thread count; an error stops the later levels.
TEST(ParallelFor, LevelsRunInOrderAndEachItemOnce) {
  const std::vector<size_t> level_begin{0, 5, 5, 105, 106, 400};  // level 1 is empty
  for (unsigned threads : {1u, 2u, 3u}) {
    std::vector<std::atomic<int>> runs(400);
    std::atomic<size_t> finished{0};
    std::atomic<bool> early{false};
    parallel_levels(level_begin, 7, {threads}, [&](size_t begin, size_t end) {
      size_t level = 0;
      while (begin >= level_begin[level + 1]) ++level;
      EXPECT_LE(end, level_begin[level + 1]) << "a chunk crosses a level";
      if (finished.load() < level_begin[level]) early = true;
      for (size_t i = begin; i < end; ++i) ++runs[i];
      finished += end - begin;
    });
    for (size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].load(), 1) << i;
    EXPECT_FALSE(early.load()) << threads << " threads";
  }
  std::atomic<bool> later{false};
  EXPECT_THROW(parallel_levels(level_begin, 7, {2},
                               [&](size_t begin, size_t) {
                                 if (begin >= 105) later = true;
                                 if (begin == 5) throw std::runtime_error("level 2");
                               }),
               std::runtime_error);
  EXPECT_FALSE(later.load());
  parallel_levels({}, 4, {2}, [](size_t, size_t) { FAIL() << "no levels, no calls"; });
}

// Field by field, as bytes: "the same numbers" means the same doubles, not close ones.
void expect_same_bytes(const SurfaceDistance& a, const SurfaceDistance& b) {
  for (auto field :
       {&SurfaceDistance::hausdorff, &SurfaceDistance::hausdorff_a_to_b,
        &SurfaceDistance::hausdorff_b_to_a, &SurfaceDistance::rms, &SurfaceDistance::rms_a_to_b,
        &SurfaceDistance::rms_b_to_a, &SurfaceDistance::mean, &SurfaceDistance::bbox_diagonal}) {
    EXPECT_EQ(std::memcmp(&(a.*field), &(b.*field), sizeof(double)), 0) << a << " vs " << b;
  }
  EXPECT_EQ(a.samples_a, b.samples_a);
  EXPECT_EQ(a.samples_b, b.samples_b);
}

TEST(ParallelFor, TheReportsDistanceIsTheSameOnAnyThreadCount) {
  // Several chunks of faces on each side, and a real distance between them.
  const TriangleMesh a = test::icosphere(5);  // 20480 faces
  TriangleMesh b = test::icosphere(4);
  for (Vec3& p : b.positions) p *= 1.01;
  DistanceOptions options;
  const SurfaceDistance one = surface_distance(a, b, options);
  EXPECT_GT(one.hausdorff, 0.005);
  for (unsigned threads : {2u, 3u, 0u}) {
    options.parallelism.threads = threads;
    expect_same_bytes(one, surface_distance(a, b, options));
  }
}

}  // namespace
}  // namespace nonobtuse
