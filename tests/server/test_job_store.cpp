// JobStore with a fake clock: TTL expiry, the byte cap and result eviction,
// idempotency keys, quotas.
#include "jobs/job_store.h"

#include <gtest/gtest.h>

namespace nonobtuse::server {
namespace {

using namespace std::chrono_literals;

struct FakeClock {
  SteadyClock::time_point now = SteadyClock::time_point{} + 1000h;
};

std::shared_ptr<Job> make_job(const std::string& id, uint64_t cost, const std::string& client = "c",
                              bool sync = false) {
  MeshDocument doc;
  doc.format = MeshFormat::kGlb;
  return std::make_shared<Job>(id, client, "", JobSpec{}, std::move(doc), cost, cost, sync);
}

void succeed(JobStore& store, const std::shared_ptr<Job>& job, uint64_t result_bytes) {
  {
    std::lock_guard lock(job->mutex);
    job->status = JobStatus::kSucceeded;
    job->result = std::make_shared<const std::string>(result_bytes, 'x');
  }
  store.finished(job, result_bytes);
}

TEST(JobStore, FinishedJobsExpireAfterTheTtl) {
  FakeClock clock;
  JobStore store(10, 1 << 20, [&] { return clock.now; });
  auto job = make_job("a", 100);
  ASSERT_TRUE(store.reserve(100));
  store.insert(job);
  clock.now += 100s;
  EXPECT_EQ(store.sweep(), 0u) << "a job that has not finished never expires";
  succeed(store, job, 50);
  EXPECT_EQ(store.charged_bytes(), 50u);
  clock.now += 9s;
  EXPECT_EQ(store.sweep(), 0u);
  clock.now += 2s;
  EXPECT_EQ(store.sweep(), 1u);
  EXPECT_EQ(store.find("a"), nullptr);
  EXPECT_EQ(store.charged_bytes(), 0u);
}

TEST(JobStore, ByteCapEvictsOldestResultsThenRefuses) {
  FakeClock clock;
  JobStore store(3600, 1000, [&] { return clock.now; });
  std::vector<std::shared_ptr<Job>> jobs;
  for (int i = 0; i < 3; ++i) {
    auto job = make_job(std::string{'j', static_cast<char>('0' + i)}, 100);
    ASSERT_TRUE(store.reserve(100));
    store.insert(job);
    succeed(store, job, 300);
    jobs.push_back(job);
  }
  EXPECT_EQ(store.charged_bytes(), 900u);
  ASSERT_TRUE(store.reserve(400)) << "evicts the oldest result to make room";
  EXPECT_TRUE(jobs[0]->result_evicted);
  EXPECT_EQ(jobs[0]->result, nullptr);
  EXPECT_FALSE(jobs[1]->result_evicted);
  EXPECT_NE(store.find("j0"), nullptr) << "the job itself is still known";
  EXPECT_FALSE(store.reserve(2000)) << "never more than the cap";
  EXPECT_LE(store.charged_bytes(), 1000u);
}

TEST(JobStore, DeletingARunningJobReleasesItsInputOnce) {
  JobStore store(3600, 1000);
  auto job = make_job("r", 400);
  ASSERT_TRUE(store.reserve(400));
  store.insert(job);
  {
    std::lock_guard lock(job->mutex);
    job->status = JobStatus::kRunning;
  }
  EXPECT_TRUE(store.erase("r"));
  EXPECT_TRUE(job->cancel_requested);
  EXPECT_EQ(store.charged_bytes(), 0u);
  succeed(store, job, 300);  // the worker finishes after the delete
  EXPECT_EQ(store.charged_bytes(), 0u);
  EXPECT_EQ(job->result, nullptr);
  EXPECT_FALSE(store.erase("r"));
}

TEST(JobStore, IdempotencyKeysAreScopedByClientAndBody) {
  JobStore store(3600, 1 << 20);
  auto job = make_job("i", 1, "alice");
  store.insert(job);
  store.remember_idempotent("alice", "k", "digest1", "i");
  bool conflict = true;
  EXPECT_EQ(store.find_idempotent("alice", "k", "digest1", conflict), job);
  EXPECT_FALSE(conflict);
  EXPECT_EQ(store.find_idempotent("alice", "k", "digest2", conflict), job);
  EXPECT_TRUE(conflict);
  EXPECT_EQ(store.find_idempotent("bob", "k", "digest1", conflict), nullptr);
  store.erase("i");
  EXPECT_EQ(store.find_idempotent("alice", "k", "digest1", conflict), nullptr);
}

TEST(JobStore, QuotaCountsActiveJobsOfAClient) {
  JobStore store(3600, 1 << 20);
  auto a = make_job("a", 1, "alice"), b = make_job("b", 1, "alice"), c = make_job("c", 1, "bob");
  for (auto& j : {a, b, c}) store.insert(j);
  EXPECT_EQ(store.active_jobs("alice"), 2);
  succeed(store, a, 1);
  EXPECT_EQ(store.active_jobs("alice"), 1);
  EXPECT_EQ(store.active_jobs("bob"), 1);
  EXPECT_EQ(store.count_by_status()[JobStatus::kSucceeded], 1u);
}

TEST(JobStore, SyncJobsAreChargedButNotFindable) {
  JobStore store(3600, 1000);
  auto job = make_job("s", 100, "c", true);
  ASSERT_TRUE(store.reserve(100));
  store.insert(job);
  EXPECT_EQ(store.find("s"), nullptr);
  succeed(store, job, 200);
  EXPECT_EQ(store.charged_bytes(), 200u);
  EXPECT_TRUE(store.erase("s"));
  EXPECT_EQ(store.charged_bytes(), 0u);
}

}  // namespace
}  // namespace nonobtuse::server
