// Jobs shared by replicas through one Redis (--queue redis://HOST:PORT[/DB]).
//
// A job is a hash (status, progress, owner, options, timings, report, where
// its blobs are) plus one entry on a stream read by the consumer group
// "workers". Delivery is at-least-once: a worker holds a delivered entry under
// a lease that its replica renews (XCLAIM JUSTID resets the idle time); once
// the idle time passes the lease another replica's XAUTOCLAIM takes it. Every
// start bumps the job's fencing counter and every write of a worker names the
// counter it started under, so a worker that lost its lease (paused, cut off)
// cannot overwrite its successor's result. Each step is one Lua script, so a
// check and its write cannot interleave with another replica's.
#pragma once

#include "jobs/blob_store.h"
#include "jobs/job.h"
#include "redis_client.h"

#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace nonobtuse::server {

class RedisJobs {
 public:
  struct Options {
    RedisUrl url;
    std::string consumer;  // this replica's name in the consumer group
    double lease_s = 30;
    int max_attempts = 3;
    double ttl_s = 3600;   // finished jobs and every blob
    int capacity = 64;     // jobs waiting, across replicas, before queue_full
    std::string blob_dir;  // blobs above max_blob_bytes go there (when set)
    uint64_t max_blob_bytes = 64ull << 20;
  };
  explicit RedisJobs(Options options);
  ~RedisJobs();

  const Options& options() const { return options_; }
  // A new connection (each worker thread blocks on its own).
  std::unique_ptr<RedisClient> connect() const;

  // ---- any replica, for the HTTP side. Every call may throw RedisError.
  enum class Admit { kAccepted, kReplayed, kConflict, kQuota, kFull };
  struct Admission {
    Admit outcome = Admit::kAccepted;
    std::string job_id;  // the new job, or the earlier one of the Idempotency-Key
  };
  // Stores the upload and the job and queues it, unless the idempotency key
  // names an earlier job, the client has `quota` (> 0) active jobs, or
  // `capacity` jobs wait already.
  Admission submit(RedisClient& conn, const Job& job, std::string_view upload,
                   const std::string& idempotency_key, const std::string& digest, int quota);
  // The job as stored, or null when there is none.
  std::shared_ptr<Job> load(RedisClient& conn, const std::string& id);
  // Copies the stored state (status, progress, ...) into `job`; false when gone.
  bool refresh(RedisClient& conn, Job& job);
  std::optional<std::string> result(const Job& job);

  enum class Cancel { kGone, kCancelled, kStopping, kFinished };
  // DELETE: a queued job is cancelled here and then; a running one is flagged
  // and its replica stops it at its next lease renewal.
  Cancel cancel(RedisClient& conn, const std::string& id);
  // Forgets a finished job and its blobs.
  void erase(RedisClient& conn, const std::string& id);
  void set_callback(RedisClient& conn, const std::string& id, bool delivered, int attempts);
  // Jobs waiting for a worker, across replicas.
  long long depth(RedisClient& conn);

  // ---- workers
  struct Delivery {
    std::string entry_id, job_id;
    bool reclaimed = false;  // taken over from a worker whose lease lapsed
  };
  // An entry whose lease lapsed (XAUTOCLAIM, scanning on from `cursor`), else a
  // new one (XREADGROUP, blocking up to `block_s`). nullopt when none came.
  std::optional<Delivery> next(RedisClient& conn, std::string& cursor, double block_s);

  struct Lease {
    std::string entry_id, job_id;
    long long fence = 0;
  };
  enum class StartKind { kRun, kDone, kGone, kCancel, kExhausted };
  struct Start {
    StartKind kind = StartKind::kGone;
    Lease lease;
    int attempts = 0;
  };
  // Bumps the fence and the attempt count and marks the job running. kDone: it
  // had finished (a redelivery after its result was stored) and is acknowledged.
  Start start(RedisClient& conn, const Delivery& d, const std::string& consumer);
  std::optional<std::string> input(RedisClient& conn, const std::string& id);

  enum class Renew { kHeld, kCancel, kLost };
  Renew renew(RedisClient& conn, const Lease& lease, double progress, const std::string& stage);

  struct Finish {
    JobStatus status = JobStatus::kSucceeded;
    std::optional<JobError> error;
    std::shared_ptr<const std::string> result, report_text;
  };
  // Stores the outcome unless the fence moved on (false: rejected as stale).
  bool finish(RedisClient& conn, const Lease& lease, const Finish& outcome);
  // Puts a started job back in the queue (a draining replica's unfinished work).
  bool hand_back(RedisClient& conn, const Lease& lease);

  // Blob stores with their own expiry; removes old files of --blob-dir.
  void sweep();

 private:
  std::string put_blob(const std::string& name, std::string_view bytes);
  std::optional<std::string> get_blob(const std::string& ref);
  void remove_blob(const std::string& ref);
  void ensure_group(RedisClient& conn);
  // Runs `fn`; when Redis forgot the group (restarted without its data), creates it and retries.
  template <typename Fn>
  auto with_group(RedisClient& conn, Fn fn) -> decltype(fn());

  const Options options_;
  std::unique_ptr<RedisClient> blob_conn_;  // blobs travel on a connection of their own
  std::unique_ptr<BlobStore> redis_blobs_, dir_blobs_;
};

}  // namespace nonobtuse::server
