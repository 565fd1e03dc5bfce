// A job queue and store shared by replicas (--queue URL): what the service's
// routes and workers need of it, whatever holds the jobs. Redis is the one
// implementation (redis_queue.h); the embedded queue (job_queue.h, job_store.h)
// keeps live objects in this process instead and is not one of these.
//
// Delivery is at least once: a worker holds a delivered job under a lease that
// its replica renews; a lapsed lease lets another replica take the job over.
// Each start bumps the job's fencing counter and every write of a worker names
// the counter it started under, so a worker that lost its lease cannot
// overwrite its successor's result.
#pragma once

#include "jobs/job.h"
#include "jobs/queue_error.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace nonobtuse::server {

class SharedQueue {
 public:
  struct Options {
    std::string url;       // e.g. redis://HOST:PORT[/DB]
    std::string consumer;  // this replica's name among the workers
    double lease_s = 30;
    int max_attempts = 3;
    double ttl_s = 3600;   // finished jobs and every blob
    int capacity = 64;     // jobs waiting, across replicas, before queue_full
    std::string blob_dir;  // blobs above max_blob_bytes go there (when set)
    uint64_t max_blob_bytes = 64ull << 20;
  };
  // One thread's connection: calls on one session are serialised, so each
  // worker (which blocks waiting for jobs) has its own.
  class Session {
   public:
    virtual ~Session() = default;
  };

  virtual ~SharedQueue() = default;
  virtual const Options& options() const = 0;
  virtual std::unique_ptr<Session> session() const = 0;
  // Never throws: false when the store does not answer.
  virtual bool ping(Session& s) = 0;

  // ---- any replica, for the HTTP side. Every call may throw QueueError.
  enum class Admit { kAccepted, kReplayed, kConflict, kQuota, kFull };
  struct Admission {
    Admit outcome = Admit::kAccepted;
    std::string job_id;  // the new job, or the earlier one of the Idempotency-Key
  };
  // Stores the upload and the job and queues it, unless the idempotency key
  // names an earlier job, the client has `quota` (> 0) active jobs, or
  // `capacity` jobs wait already.
  virtual Admission submit(Session& s, const Job& job, std::string_view upload,
                           const std::string& idempotency_key, const std::string& digest,
                           int quota) = 0;
  // The job as stored (a snapshot, Job::shared), or null when there is none.
  virtual std::shared_ptr<Job> load(Session& s, const std::string& id) = 0;
  // Copies the stored state (status, progress, ...) into `job`; false when gone.
  virtual bool refresh(Session& s, Job& job) = 0;
  virtual std::optional<std::string> result(const Job& job) = 0;

  enum class Cancel { kGone, kCancelled, kStopping, kFinished };
  // DELETE: a queued job is cancelled at once; a running one is flagged and its
  // replica stops it at its next lease renewal.
  virtual Cancel cancel(Session& s, const std::string& id) = 0;
  // Forgets a finished job and its blobs.
  virtual void erase(Session& s, const std::string& id) = 0;
  virtual void set_callback(Session& s, const std::string& id, bool delivered, int attempts) = 0;
  // Jobs waiting for a worker, across replicas.
  virtual long long depth(Session& s) = 0;
  // Queued and running jobs by owner (API key id), across replicas.
  virtual std::map<std::string, long long> active_by_owner(Session& s) = 0;

  // ---- workers
  struct Delivery {
    std::string entry_id, job_id;
    bool reclaimed = false;  // taken over from a worker whose lease lapsed
  };
  // A job whose lease lapsed (scanning on from `cursor`), else a new one
  // (waiting up to `block_s`). nullopt when none came.
  virtual std::optional<Delivery> next(Session& s, std::string& cursor, double block_s) = 0;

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
  virtual Start start(Session& s, const Delivery& d) = 0;
  virtual std::optional<std::string> input(Session& s, const std::string& id) = 0;

  enum class Renew { kHeld, kCancel, kLost };
  virtual Renew renew(Session& s, const Lease& lease, double progress,
                      const std::string& stage) = 0;

  struct Finish {
    JobStatus status = JobStatus::kSucceeded;
    std::optional<JobError> error;
    std::shared_ptr<const std::string> result, report_text;
  };
  // Stores the outcome unless the fence moved on (false: rejected as stale).
  virtual bool finish(Session& s, const Lease& lease, const Finish& outcome) = 0;
  // Puts a started job back in the queue (a draining replica's unfinished work).
  virtual bool hand_back(Session& s, const Lease& lease) = 0;

  // Drops blobs that outlived their TTL where the store does not expire them itself.
  virtual void sweep() = 0;
};

// The queue for `options.url` (redis://...). Throws std::invalid_argument for another scheme.
std::unique_ptr<SharedQueue> make_shared_queue(SharedQueue::Options options);

}  // namespace nonobtuse::server
