// Where jobs live between submission and expiry: lookup by id, idempotency
// keys, a TTL for finished jobs and a cap on the bytes held (inputs waiting
// plus stored results). Thread-safe.
#pragma once

#include "jobs/job.h"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace nonobtuse::server {

class JobStore {
 public:
  using Now = std::function<SteadyClock::time_point()>;
  // `ttl_s`: how long a finished job is kept; `max_bytes`: the cap on charged bytes.
  JobStore(double ttl_s, uint64_t max_bytes, Now now = SteadyClock::now);

  // Charges `bytes` for an input about to be queued, evicting expired jobs and
  // then the oldest stored results if needed. False (nothing charged) when even
  // that would not make room.
  bool reserve(uint64_t bytes);
  void release(uint64_t bytes);

  // Adds a job whose input cost was reserved. Sync jobs are kept out of the
  // index (find() does not return them) but their bytes are charged the same.
  void insert(const std::shared_ptr<Job>& job);
  std::shared_ptr<Job> find(const std::string& id) const;
  // Forgets a job and frees what it holds. False when there was no such job.
  bool erase(const std::string& id);

  // The job recorded for (client, key); sets `conflict` when it was recorded
  // with another body digest. Null when the key is new.
  std::shared_ptr<Job> find_idempotent(const std::string& client, const std::string& key,
                                       const std::string& digest, bool& conflict) const;
  void remember_idempotent(const std::string& client, const std::string& key,
                           const std::string& digest, const std::string& job_id);

  // Moves a finished job's charge from its input to its result (`result_cost`
  // bytes), evicting the oldest other results when over the cap, and starts
  // its TTL. Call with the job's status already final; takes the job's lock.
  void finished(const std::shared_ptr<Job>& job, uint64_t result_cost);

  // Drops jobs whose TTL ran out; returns how many.
  size_t sweep();

  // Active (queued or running) jobs of a client, for the per-client quota.
  int active_jobs(const std::string& client) const;
  // Active (queued or running) jobs by owner key id, sync ones included.
  std::map<std::string, int> active_by_owner() const;
  std::map<JobStatus, size_t> count_by_status() const;
  uint64_t charged_bytes() const;
  // Every job held, sync ones included (for shutdown).
  std::vector<std::shared_ptr<Job>> all() const;
  size_t size() const;

 private:
  void evict_results_locked(uint64_t need);  // frees oldest results until `need` fits
  size_t sweep_locked();
  void forget_locked(const std::string& id);

  const double ttl_s_;
  const uint64_t max_bytes_;
  const Now now_;
  mutable std::mutex mutex_;
  uint64_t bytes_ = 0;
  std::unordered_map<std::string, std::shared_ptr<Job>> jobs_;
  std::vector<std::shared_ptr<Job>> sync_jobs_;  // charged but not findable
  std::vector<std::string> finished_order_;      // ids in finishing order, oldest first
  struct IdempotencyEntry {
    std::string digest, job_id;
  };
  std::map<std::string, IdempotencyEntry> idempotency_;  // "client\nkey" -> entry
};

}  // namespace nonobtuse::server
