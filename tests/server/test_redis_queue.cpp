// The Redis queue's protocol against a real redis-server (started here on a
// free loopback port with a temporary directory, killed at the end): leases,
// takeover, the fencing counter, redelivery of a finished job, attempts,
// cancellation, blobs in a directory, and the client's reconnection.
// redis-server comes from packages.txt: without it these tests fail.
#include "redis_queue.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace nonobtuse::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  return ntohs(a.sin_port);
}

class RedisServer {
 public:
  RedisServer() : dir_(fs::temp_directory_path() / ("nonobtuse-redis-ut-" + random_id())) {
    // Writing to a connection the killed server closed must be an error, not the end of the test.
    ::signal(SIGPIPE, SIG_IGN);
    fs::create_directories(dir_);
    port_ = free_port();
  }
  ~RedisServer() {
    stop();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Starts redis-server and waits (bounded) for PING; false when it did not come up.
  bool start() {
    const std::string port = std::to_string(port_), dir = dir_.string();
    pid_ = ::fork();
    if (pid_ == 0) {
      // Its start-up banner and warnings are noise in the test log.
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, STDOUT_FILENO);
      ::execlp("redis-server", "redis-server", "--bind", "127.0.0.1", "--port", port.c_str(),
               "--dir", dir.c_str(), "--save", "", "--appendonly", "no", "--loglevel", "warning",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    RedisClient probe(url(), 0.5);
    for (int i = 0; i < 250; ++i) {
      if (probe.ping()) return true;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  RedisUrl url() const { return RedisUrl{"127.0.0.1", port_, 0}; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  int port_ = 0;
  pid_t pid_ = -1;
};

class RedisJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(redis_.start())
        << "redis-server did not start: it must be on PATH (packages.txt installs it)";
    conn_ = std::make_unique<RedisClient>(redis_.url());
    probe_ = jobs("probe");
    session_ = probe_->session();
  }

  std::unique_ptr<RedisJobs> jobs(const std::string& consumer, double lease_s = 0.3,
                                  int max_attempts = 3, std::string blob_dir = {},
                                  uint64_t max_blob_bytes = 64ull << 20) {
    RedisJobs::Options o;
    o.url = "redis://127.0.0.1:" + std::to_string(redis_.url().port);
    o.consumer = consumer;
    o.lease_s = lease_s;
    o.max_attempts = max_attempts;
    o.ttl_s = 60;
    o.capacity = 8;
    o.blob_dir = std::move(blob_dir);
    o.max_blob_bytes = max_blob_bytes;
    return std::make_unique<RedisJobs>(o);
  }

  // A job as the service would queue it (the mesh is not decoded here).
  std::string submit(RedisJobs& q, const std::string& upload = "glb bytes",
                     const std::string& owner = "team-a") {
    Job job(random_id(), "key:" + owner, owner, JobSpec{}, MeshDocument{}, upload.size(), 0, false);
    const auto a = q.submit(*session_, job, upload, "", "", 0);
    EXPECT_EQ(a.outcome, RedisJobs::Admit::kAccepted);
    return job.id;
  }

  // Polls next() for a bounded time.
  std::optional<RedisJobs::Delivery> next(RedisJobs& q, SharedQueue::Session& conn,
                                          double within_s) {
    std::string cursor = "0-0";
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(within_s);
    for (int i = 0; i < 100 && std::chrono::steady_clock::now() < end; ++i) {
      if (auto d = q.next(conn, cursor, 0.05)) return d;
    }
    return std::nullopt;
  }

  long long pending() {
    return conn_->command({"XPENDING", "nonobtuse:queue", "workers"}).elements.at(0).as_int();
  }

  RedisServer redis_;
  std::unique_ptr<RedisClient> conn_;  // raw commands, to look at what is stored
  std::unique_ptr<RedisJobs> probe_;
  std::unique_ptr<SharedQueue::Session> session_;  // queue calls "from the HTTP side"
};

RedisJobs::Finish succeeded(const std::string& bytes) {
  RedisJobs::Finish f;
  f.status = JobStatus::kSucceeded;
  f.result = std::make_shared<const std::string>(bytes);
  f.report_text = std::make_shared<const std::string>("{\"by\":\"" + bytes + "\"}\n");
  return f;
}

TEST_F(RedisJobsTest, JobRoundTripsWithItsOwnerAndOptions) {
  auto q = jobs("a");
  JobSpec spec;
  spec.options.remesh.target_faces = 1234;
  Job job(random_id(), "key:team-b", "team-b", spec, MeshDocument{}, 9, 0, false);
  ASSERT_EQ(q->submit(*session_, job, "glb bytes", "", "", 0).outcome, RedisJobs::Admit::kAccepted);
  const auto loaded = q->load(*session_, job.id);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->owner, "team-b");
  EXPECT_EQ(loaded->client, "key:team-b");
  EXPECT_EQ(loaded->spec.options.remesh.target_faces, 1234u);
  EXPECT_EQ(loaded->status, JobStatus::kQueued);
  EXPECT_TRUE(loaded->shared);
  EXPECT_EQ(q->depth(*session_), 1);
  EXPECT_EQ(q->input(*session_, job.id).value_or(""), "glb bytes");
  EXPECT_EQ(q->load(*session_, "nope"), nullptr);
}

TEST_F(RedisJobsTest, StaleFenceResultIsRejectedAndTheSuccessorsStays) {
  auto a = jobs("replica-a"), b = jobs("replica-b");
  auto ca = a->session(), cb = b->session();
  const std::string id = submit(*a);
  const auto da = next(*a, *ca, 2);
  ASSERT_TRUE(da);
  EXPECT_FALSE(da->reclaimed);
  const auto sa = a->start(*ca, *da);
  ASSERT_EQ(sa.kind, RedisJobs::StartKind::kRun);
  EXPECT_EQ(sa.attempts, 1);
  // a stops renewing (paused): after the lease b takes the job over.
  std::this_thread::sleep_for(400ms);
  const auto db = next(*b, *cb, 2);
  ASSERT_TRUE(db);
  EXPECT_TRUE(db->reclaimed);
  EXPECT_EQ(db->job_id, id);
  const auto sb = b->start(*cb, *db);
  ASSERT_EQ(sb.kind, RedisJobs::StartKind::kRun);
  EXPECT_EQ(sb.attempts, 2);
  EXPECT_GT(sb.lease.fence, sa.lease.fence);
  // a resumes: its renewal says the lease is gone.
  EXPECT_EQ(a->renew(*ca, sa.lease, 0.5, "x"), RedisJobs::Renew::kLost);
  EXPECT_TRUE(b->finish(*cb, sb.lease, succeeded("from-b")));
  EXPECT_FALSE(a->finish(*ca, sa.lease, succeeded("from-a")));
  const auto job = a->load(*session_, id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->status, JobStatus::kSucceeded);
  EXPECT_EQ(job->attempts, 2);
  EXPECT_EQ(a->result(*job).value_or(""), "from-b");
  EXPECT_EQ(*job->report_text, "{\"by\":\"from-b\"}\n");
  EXPECT_EQ(pending(), 0);
  // The rejected blob was not left behind; the input went with the finish.
  EXPECT_EQ(conn_->command({"KEYS", "nonobtuse:blob:*"}).elements.size(), 1u);
}

TEST_F(RedisJobsTest, RenewedLeaseIsNotTakenOver) {
  auto a = jobs("replica-a"), b = jobs("replica-b");
  auto ca = a->session(), cb = b->session();
  submit(*a);
  const auto d = next(*a, *ca, 2);
  ASSERT_TRUE(d);
  const auto s = a->start(*ca, *d);
  ASSERT_EQ(s.kind, RedisJobs::StartKind::kRun);
  // Renewed every 0.1 s (= lease/3) for 1 s: three leases long, never lapses.
  std::string cursor = "0-0";
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a->renew(*ca, s.lease, 0.1 * i, "stage"), RedisJobs::Renew::kHeld);
    EXPECT_FALSE(b->next(*cb, cursor, 0.1));
  }
  EXPECT_DOUBLE_EQ(a->load(*session_, d->job_id)->progress, 0.9);
}

TEST_F(RedisJobsTest, RedeliveredFinishedJobIsAcknowledgedNotRecomputed) {
  auto a = jobs("replica-a");
  auto ca = a->session();
  const std::string id = submit(*a);
  const auto d = next(*a, *ca, 2);
  const auto s = a->start(*ca, *d);
  ASSERT_TRUE(a->finish(*ca, s.lease, succeeded("once")));
  // The same job delivered again (as after a crash between storing and acknowledging).
  conn_->command({"XADD", "nonobtuse:queue", "*", "job", id});
  const auto again = next(*a, *ca, 2);
  ASSERT_TRUE(again);
  EXPECT_EQ(a->start(*ca, *again).kind, RedisJobs::StartKind::kDone);
  EXPECT_EQ(pending(), 0);
  EXPECT_EQ(a->load(*session_, id)->attempts, 1);
  EXPECT_EQ(a->result(*a->load(*session_, id)).value_or(""), "once");
}

TEST_F(RedisJobsTest, AttemptsAreBoundedByMaxAttempts) {
  auto q = jobs("replica-a", 0.2, 2);
  auto c = q->session();
  submit(*q);
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const auto d = next(*q, *c, 2);
    ASSERT_TRUE(d);
    const auto s = q->start(*c, *d);
    ASSERT_EQ(s.kind, RedisJobs::StartKind::kRun);
    EXPECT_EQ(s.attempts, attempt);
    std::this_thread::sleep_for(300ms);  // the worker dies: no renewal
  }
  const auto d = next(*q, *c, 2);
  ASSERT_TRUE(d);
  const auto s = q->start(*c, *d);
  EXPECT_EQ(s.kind, RedisJobs::StartKind::kExhausted);
  EXPECT_EQ(s.attempts, 2);
}

TEST_F(RedisJobsTest, CancelQueuedAndRunning) {
  auto q = jobs("replica-a", 5);
  auto c = q->session();
  const std::string running = submit(*q);
  const auto d = next(*q, *c, 2);
  const auto s = q->start(*c, *d);
  ASSERT_EQ(s.kind, RedisJobs::StartKind::kRun);
  const std::string queued = submit(*q);
  EXPECT_EQ(q->cancel(*session_, queued), RedisJobs::Cancel::kCancelled);
  EXPECT_EQ(q->load(*session_, queued)->status, JobStatus::kCancelled);
  EXPECT_EQ(q->cancel(*session_, running), RedisJobs::Cancel::kStopping);
  EXPECT_EQ(q->renew(*c, s.lease, 0.2, "x"), RedisJobs::Renew::kCancel);
  // The cancelled queued entry is acknowledged when a worker meets it.
  const auto dq = next(*q, *c, 2);
  ASSERT_TRUE(dq);
  EXPECT_EQ(q->start(*c, *dq).kind, RedisJobs::StartKind::kDone);
  EXPECT_EQ(q->cancel(*session_, queued), RedisJobs::Cancel::kFinished);
  q->erase(*session_, queued);
  EXPECT_EQ(q->load(*session_, queued), nullptr);
  EXPECT_EQ(q->cancel(*session_, queued), RedisJobs::Cancel::kGone);
}

TEST_F(RedisJobsTest, HandedBackJobIsDeliveredAgainWithoutCountingAnAttempt) {
  auto q = jobs("replica-a", 30);
  auto c = q->session();
  const std::string id = submit(*q);
  const auto d = next(*q, *c, 2);
  const auto s = q->start(*c, *d);
  ASSERT_TRUE(q->hand_back(*c, s.lease));
  EXPECT_EQ(q->load(*session_, id)->status, JobStatus::kQueued);
  EXPECT_EQ(pending(), 0);
  const auto again = next(*q, *c, 2);
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->reclaimed);
  const auto s2 = q->start(*c, *again);
  EXPECT_EQ(s2.kind, RedisJobs::StartKind::kRun);
  EXPECT_EQ(s2.attempts, 1);
}

TEST_F(RedisJobsTest, QueueFullAndQuota) {
  auto q = jobs("replica-a");
  for (int i = 0; i < 8; ++i) submit(*q, "x", "team-" + std::to_string(i));
  Job extra(random_id(), "key:z", "z", JobSpec{}, MeshDocument{}, 1, 0, false);
  EXPECT_EQ(q->submit(*session_, extra, "x", "", "", 0).outcome, RedisJobs::Admit::kFull);
  Job again(random_id(), "key:team-1", "team-1", JobSpec{}, MeshDocument{}, 1, 0, false);
  EXPECT_EQ(q->submit(*session_, again, "x", "", "", 1).outcome, RedisJobs::Admit::kQuota);
}

TEST_F(RedisJobsTest, IdempotencyKeyAcrossReplicas) {
  auto a = jobs("replica-a"), b = jobs("replica-b");
  Job first(random_id(), "key:k", "k", JobSpec{}, MeshDocument{}, 1, 0, false);
  ASSERT_EQ(a->submit(*session_, first, "x", "idem-1", "digest-1", 0).outcome,
            RedisJobs::Admit::kAccepted);
  Job second(random_id(), "key:k", "k", JobSpec{}, MeshDocument{}, 1, 0, false);
  const auto replay = b->submit(*session_, second, "x", "idem-1", "digest-1", 0);
  EXPECT_EQ(replay.outcome, RedisJobs::Admit::kReplayed);
  EXPECT_EQ(replay.job_id, first.id);
  EXPECT_EQ(b->submit(*session_, second, "y", "idem-1", "digest-2", 0).outcome,
            RedisJobs::Admit::kConflict);
  EXPECT_EQ(b->depth(*session_), 1);
}

TEST_F(RedisJobsTest, LargeBlobsGoToTheBlobDir) {
  const fs::path blobs = redis_.dir() / "blobs";
  auto q = jobs("replica-a", 30, 3, blobs.string(), 16);
  auto c = q->session();
  const std::string small = submit(*q, "tiny");
  const std::string large = submit(*q, std::string(1000, 'L'));
  EXPECT_FALSE(fs::exists(blobs / (small + ".input")));
  EXPECT_TRUE(fs::exists(blobs / (large + ".input")));
  EXPECT_EQ(q->input(*session_, large).value_or(""), std::string(1000, 'L'));
  std::optional<RedisJobs::Delivery> d;
  for (int i = 0; i < 2; ++i) {
    d = next(*q, *c, 2);
    if (d && d->job_id == large) break;
    q->start(*c, *d);
  }
  ASSERT_TRUE(d);
  const auto s = q->start(*c, *d);
  ASSERT_TRUE(q->finish(*c, s.lease, succeeded(std::string(500, 'R'))));
  EXPECT_FALSE(fs::exists(blobs / (large + ".input")));
  EXPECT_EQ(q->result(*q->load(*session_, large)).value_or(""), std::string(500, 'R'));
}

TEST_F(RedisJobsTest, SweepForgetsIdleConsumersWithNothingPending) {
  auto dead = jobs("dead-replica", 0.05), busy = jobs("busy-replica", 0.05),
       sweeper = jobs("sweeper", 0.05);
  auto cd = dead->session(), cb = busy->session();
  // dead ran a job to its end (nothing pending), then died.
  submit(*dead);
  const auto d = next(*dead, *cd, 2);
  ASSERT_TRUE(d);
  ASSERT_TRUE(dead->finish(*cd, dead->start(*cd, *d).lease, succeeded("r")));
  submit(*busy);
  ASSERT_TRUE(next(*busy, *cb, 2));  // holds an entry: must stay
  // Idle for longer than sweep()'s bound: 10 leases, at least 1 s.
  std::this_thread::sleep_for(1500ms);
  auto consumers = [&] {
    std::vector<std::string> names;
    for (const RedisReply& c :
         conn_->command({"XINFO", "CONSUMERS", "nonobtuse:queue", "workers"}).elements)
      names.push_back(c.elements.at(1).str);
    return names;
  };
  EXPECT_EQ(consumers().size(), 2u) << ::testing::PrintToString(consumers());
  sweeper->sweep();
  EXPECT_EQ(consumers(), std::vector<std::string>{"busy-replica"});
  EXPECT_EQ(pending(), 1);
}

TEST(RedisClientTest, ReconnectsWithBackoffAfterRedisComesBack) {
  RedisServer redis;
  ASSERT_TRUE(redis.start()) << "redis-server must be on PATH (packages.txt installs it)";
  RedisClient client(redis.url(), 0.5);
  EXPECT_TRUE(client.ping());
  redis.stop();
  EXPECT_FALSE(client.ping());
  // Refused fast while backing off: no request waits for a connect timeout.
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(client.ping());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  ASSERT_TRUE(redis.start());
  bool back = false;
  for (int i = 0; i < 100 && !back; ++i) {
    back = client.ping();
    if (!back) std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(back);
  EXPECT_THROW(client.command({"NOSUCHCOMMAND"}), RedisError);
  EXPECT_TRUE(client.ping());
}

TEST(RedisUrlTest, Parses) {
  const RedisUrl u = parse_redis_url("redis://cache.internal:6380/2");
  EXPECT_EQ(u.host, "cache.internal");
  EXPECT_EQ(u.port, 6380);
  EXPECT_EQ(u.db, 2);
  EXPECT_EQ(parse_redis_url("redis://h").port, 6379);
  EXPECT_THROW(parse_redis_url("http://h:1"), std::invalid_argument);
  EXPECT_THROW(parse_redis_url("redis://h:x"), std::invalid_argument);
  EXPECT_THROW(parse_redis_url("redis://:1"), std::invalid_argument);
}

}  // namespace
}  // namespace nonobtuse::server
