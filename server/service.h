// The service behind the routes: admission (limits, quota, idempotency),
// the worker pool running core's pipeline, cancellation, results, drain.
// Routes translate HTTP to these calls; nothing here knows about sockets.
#pragma once

#include "api_keys.h"
#include "config.h"
#include "jobs/job.h"
#include "jobs/job_queue.h"
#include "jobs/job_store.h"
#include "jobs/shared_queue.h"
#include "jobs/webhook.h"
#include "metrics.h"

#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace nonobtuse::server {

class Service {
 public:
  explicit Service(Config config);
  ~Service();  // shutdown()

  const Config& config() const { return config_; }
  Metrics& metrics() { return metrics_; }
  // The API keys in use (disabled without --api-key-file).
  const KeyRing& keys() const { return keys_; }
  // Re-reads the key file: `force` on SIGHUP, otherwise only if it changed (the
  // housekeeper polls every --api-key-poll-s). Logs and counts the outcome; a bad
  // file leaves the keys in use.
  void reload_keys(bool force);

  struct Submitted {
    std::shared_ptr<Job> job;
    bool replayed = false;  // the job of an earlier request with the same Idempotency-Key
  };
  // Queues a decoded upload for `who` (the job's owner). `client` scopes the quota
  // and `idempotency_key` (empty: none); `digest` identifies the request body for
  // the latter. Throws ApiError: 409 idempotency_conflict, 429 quota_exceeded,
  // 503 queue_full / storage_full / shutting_down.
  // `upload` (the request body) is what a shared queue stores for the worker of
  // any replica to decode again; the embedded queue keeps the decoded `input`.
  Submitted submit(MeshDocument input, uint64_t input_bytes, JobSpec spec, const Requester& who,
                   const std::string& client, const std::string& idempotency_key,
                   const std::string& digest, bool sync, std::string_view upload = {});

  // The job if `who` may see it (may_access). Throws ApiError 404 job_not_found
  // with the same message for an unknown id and for another key's job, so that
  // answers tell nothing about which ids exist; the latter is logged.
  std::shared_ptr<Job> find(const std::string& id, const Requester& who);

  enum class Cancel { kCancelled, kStopping, kDeleted };
  // DELETE semantics: cancels a queued job, asks a running one to stop (waiting
  // up to `wait`), deletes a finished one.
  Cancel cancel(const std::shared_ptr<Job>& job, std::chrono::milliseconds wait);

  // Waits for a job to finish, up to `deadline`; true when it has.
  bool wait_finished(const std::shared_ptr<Job>& job, SteadyClock::time_point deadline);
  // Drops a job and its data (sync jobs once answered).
  void forget(const std::string& id);

  // The result in the encoding asked for: the stored bytes, or a transcoding
  // of them. Throws ApiError 409 (not_ready, job_failed, job_cancelled) / 410.
  struct Result {
    std::shared_ptr<const std::string> bytes;
    MeshFormat format = MeshFormat::kGlb;
    bool transcoded = false;
  };
  Result result(const std::shared_ptr<Job>& job, const WriteOptions& wanted) const;
  std::shared_ptr<const std::string> report_text(const std::shared_ptr<Job>& job) const;

  // Seconds a client should wait before retrying a full queue.
  int retry_after_s() const;
  nlohmann::ordered_json health(bool ready) const;
  bool draining() const { return draining_; }
  // Why /readyz answers 503 (draining, Redis unreachable); nullopt when ready.
  std::optional<std::string> not_ready() const;

  // SIGTERM: refuse new jobs, let queued and running ones finish.
  void begin_drain();
  // True once no job waits or runs and every webhook was sent; false at `deadline`.
  bool wait_drained(SteadyClock::time_point deadline);
  // Cancels what is left and joins every thread. Idempotent.
  void shutdown();

 private:
  struct Outcome {
    JobStatus status = JobStatus::kSucceeded;
    std::optional<JobError> error;
    std::shared_ptr<const std::string> result;
    std::shared_ptr<const nlohmann::ordered_json> report;
    std::shared_ptr<const std::string> report_text;
  };
  void run(const std::shared_ptr<Job>& job);
  // The pipeline on one job (already marked running), cancellable through the job.
  Outcome execute(const std::shared_ptr<Job>& job, std::optional<MeshDocument> input);
  void count_finished(const Job& job, JobStatus status);
  void log_finished(const Job& job, JobStatus status);

  // --queue redis://: a shared job's worker thread, its run, and the thread
  // that renews the leases of the jobs this replica runs.
  void shared_worker();
  void run_shared(SharedQueue::Session& conn, const SharedQueue::Delivery& delivery);
  // Returns a job this replica will not run (draining, or stopped mid-run) to the queue.
  void hand_back(SharedQueue::Session& conn, const SharedQueue::Lease& lease, const Job& job,
                 bool started);
  void finish_shared(SharedQueue::Session& conn, const SharedQueue::Lease& lease,
                     const std::shared_ptr<Job>& job, Outcome outcome);
  void keep_leases();
  Cancel cancel_shared(const std::shared_ptr<Job>& job, std::chrono::milliseconds wait);
  [[noreturn]] void queue_unavailable(const QueueError& e) const;
  void finish(const std::shared_ptr<Job>& job, JobStatus status, std::optional<JobError> error,
              std::shared_ptr<const std::string> result,
              std::shared_ptr<const nlohmann::ordered_json> report,
              std::shared_ptr<const std::string> report_text);
  void housekeeping();
  void register_metrics();
  void register_key_metrics();
  // The key_id label of per-key series for `owner` (bounded by --metrics-key-ids).
  std::string key_label(const std::string& owner) const;

  const Config config_;
  Metrics metrics_;
  KeyRing keys_;
  mutable LabelBudget key_labels_;
  JobStore store_;
  std::mutex admission_mutex_;  // makes idempotency lookup + insert atomic
  std::atomic<bool> draining_{false};
  std::atomic<double> mean_job_s_{0.5};  // moving average, for Retry-After
  const SteadyClock::time_point started_;
  std::unique_ptr<WebhookSender> webhooks_;
  std::unique_ptr<WorkQueue<Job>> queue_;
  std::mutex housekeeping_mutex_;
  std::condition_variable housekeeping_wake_;
  bool stopping_ = false;
  std::thread housekeeper_;
  std::once_flag shutdown_once_;

  // Set with --queue redis://; null for the embedded queue. Sync jobs stay in
  // store_ and queue_ either way: their request waits on this replica.
  std::unique_ptr<SharedQueue> shared_;
  std::unique_ptr<SharedQueue::Session> http_conn_;  // the HTTP threads' connection (serialised)
  std::string consumer_;                             // this replica in the consumer group
  struct Held {
    std::shared_ptr<Job> job;
    SharedQueue::Lease lease;
    bool lost = false;       // another worker holds the job now
    bool cancelled = false;  // DELETE from some replica
  };
  mutable std::mutex held_mutex_;
  std::map<std::string, Held> held_;  // running here, by job id
  std::atomic<bool> stop_shared_{false}, handing_back_{false};
  std::vector<std::thread> shared_workers_;
  std::thread lease_keeper_;
  std::condition_variable lease_wake_;
};

}  // namespace nonobtuse::server
