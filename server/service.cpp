#include "service.h"

#include "api_error.h"
#include "log.h"
#include "mesh/input_error.h"
#include "report_json.h"
#include "upload.h"

#include <algorithm>
#include <cmath>

#include <unistd.h>

namespace nonobtuse::server {

namespace {

using json = nlohmann::ordered_json;

double seconds_since(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

// What a queued input costs the store: the upload plus the decoded mesh
// (positions in double, indices, the per-face data core keeps) as an estimate.
uint64_t input_cost(uint64_t upload_bytes, const MeshDocument& doc) {
  return upload_bytes + 64ull * doc.triangle_count();
}

// Unique per process, readable in XINFO CONSUMERS and in logs.
std::string replica_name() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return std::string(host[0] ? host : "replica") + "-" + std::to_string(::getpid()) + "-" +
         random_request_id().substr(0, 6);
}

}  // namespace

Service::Service(Config config)
    : config_(std::move(config)),
      keys_(config_.api_key_file, config_.api_keys),
      key_labels_(static_cast<size_t>(config_.metrics_key_ids)),
      store_(config_.result_ttl_s, config_.max_stored_bytes),
      started_(SteadyClock::now()) {
  register_metrics();
  if (keys_.enabled()) register_key_metrics();
  webhooks_ = std::make_unique<WebhookSender>(
      config_.webhook_timeout_s, config_.webhook_attempts,
      [this](const std::string& id, bool ok, int attempts) {
        metrics_.add("nonobtuse_webhooks_total", {{"outcome", ok ? "delivered" : "failed"}});
        if (const auto job = store_.find(id)) {
          std::lock_guard lock(job->mutex);
          job->callback_state = ok ? CallbackState::kDelivered : CallbackState::kFailed;
          job->callback_attempts = attempts;
        } else if (shared_) {
          try {
            shared_->set_callback(*http_conn_, id, ok, attempts);
          } catch (const QueueError& e) {
            log_event("warn", "redis_error", {{"job_id", id}, {"what", e.what()}});
          }
        }
      });
  queue_ =
      std::make_unique<WorkQueue<Job>>(config_.workers, static_cast<size_t>(config_.queue_size),
                                       [this](const std::shared_ptr<Job>& job) { run(job); });
  if (config_.queue != "embedded") {
    SharedQueue::Options o;
    o.url = config_.queue;
    consumer_ = o.consumer = replica_name();
    o.lease_s = config_.lease_s;
    o.max_attempts = config_.max_attempts;
    o.ttl_s = config_.result_ttl_s;
    o.capacity = config_.queue_size;
    o.blob_dir = config_.blob_dir;
    o.max_blob_bytes = config_.max_blob_bytes;
    shared_ = make_shared_queue(std::move(o));
    http_conn_ = shared_->session();
    metrics_.gauge("nonobtuse_redis_up", "1 while the shared queue's Redis answers", [this] {
      return std::vector<std::pair<Metrics::Labels, double>>{
          {{}, shared_->ping(*http_conn_) ? 1.0 : 0.0}};
    });
    metrics_.describe_counter(
        "nonobtuse_shared_jobs_total",
        "Shared-queue events on this replica: reclaimed (lease lapsed elsewhere), lease_lost, "
        "stale_result (rejected by the fence), redelivered_finished, handed_back, "
        "attempts_exhausted");
    for (int i = 0; i < config_.workers; ++i)
      shared_workers_.emplace_back([this] { shared_worker(); });
    lease_keeper_ = std::thread([this] { keep_leases(); });
    log_event("info", "shared_queue",
              {{"url", config_.queue},
               {"consumer", consumer_},
               {"lease_s", config_.lease_s},
               {"max_attempts", config_.max_attempts},
               {"blob_dir", config_.blob_dir}});
  }
  housekeeper_ = std::thread([this] { housekeeping(); });
}

Service::~Service() {
  shutdown();
}

void Service::register_metrics() {
  metrics_.gauge("nonobtuse_jobs", "Jobs held, by state", [this] {
    std::vector<std::pair<Metrics::Labels, double>> out;
    for (const auto& [status, n] : store_.count_by_status())
      out.push_back({{{"state", to_string(status)}}, static_cast<double>(n)});
    return out;
  });
  metrics_.gauge("nonobtuse_queue_depth", "Jobs waiting for a worker (in Redis: on every replica)",
                 [this] {
                   double depth = queue_ ? static_cast<double>(queue_->depth()) : 0;
                   if (shared_) {
                     try {
                       depth += static_cast<double>(shared_->depth(*http_conn_));
                     } catch (const QueueError&) {
                     }
                   }
                   return std::vector<std::pair<Metrics::Labels, double>>{{{}, depth}};
                 });
  metrics_.gauge("nonobtuse_queue_capacity", "Jobs that may wait before 503 queue_full", [this] {
    return std::vector<std::pair<Metrics::Labels, double>>{
        {{}, static_cast<double>(config_.queue_size)}};
  });
  metrics_.gauge("nonobtuse_workers", "Worker threads", [this] {
    return std::vector<std::pair<Metrics::Labels, double>>{
        {{}, static_cast<double>(config_.workers)}};
  });
  metrics_.gauge("nonobtuse_workers_busy", "Workers running a job", [this] {
    double busy = queue_ ? static_cast<double>(queue_->running()) : 0;
    {
      std::lock_guard lock(held_mutex_);
      busy += static_cast<double>(held_.size());
    }
    return std::vector<std::pair<Metrics::Labels, double>>{{{}, busy}};
  });
  metrics_.gauge("nonobtuse_stored_bytes", "Bytes charged: queued inputs and stored results",
                 [this] {
                   return std::vector<std::pair<Metrics::Labels, double>>{
                       {{}, static_cast<double>(store_.charged_bytes())}};
                 });
  metrics_.gauge("nonobtuse_draining", "1 after SIGTERM", [this] {
    return std::vector<std::pair<Metrics::Labels, double>>{{{}, draining_ ? 1.0 : 0.0}};
  });
  metrics_.describe_counter("nonobtuse_jobs_submitted_total", "Jobs accepted");
  metrics_.describe_counter("nonobtuse_jobs_finished_total", "Jobs finished, by status");
  metrics_.describe_counter("nonobtuse_faces_processed_total", "Input faces of succeeded jobs");
  metrics_.describe_counter("nonobtuse_rejects_total", "Uploads refused, by reason (error code)");
  metrics_.describe_counter("nonobtuse_webhooks_total", "Webhook deliveries, by outcome");
  metrics_.describe_counter("nonobtuse_http_requests_total",
                            "HTTP requests, by method and status code");
  const std::vector<double> seconds = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                       1,     2.5,  5,     10,   30,  60,   300};
  metrics_.describe_histogram("nonobtuse_job_duration_seconds",
                              "Running time of finished jobs (start to finish)", seconds);
  metrics_.describe_histogram("nonobtuse_job_queue_wait_seconds", "Time jobs waited for a worker",
                              seconds);
  metrics_.describe_histogram("nonobtuse_http_request_duration_seconds",
                              "Time from request routing to the handler's return", seconds);
}

void Service::register_key_metrics() {
  metrics_.describe_counter("nonobtuse_key_jobs_submitted_total", "Jobs accepted, by API key id");
  metrics_.describe_counter("nonobtuse_key_jobs_finished_total",
                            "Jobs finished, by API key id and status");
  metrics_.describe_counter("nonobtuse_key_rejects_total",
                            "Jobs refused at admission (quota, queue, storage), by API key id and "
                            "reason");
  metrics_.describe_counter("nonobtuse_key_job_access_denied_total",
                            "Requests for another key's job (answered 404), by requesting key id");
  metrics_.gauge("nonobtuse_key_jobs_active",
                 "Queued and running jobs, by API key id (what --max-jobs-per-client counts)",
                 [this] {
                   std::map<std::string, double> by_label;
                   for (const auto& [owner, n] : store_.active_by_owner())
                     by_label[key_label(owner)] += n;
                   if (shared_) {
                     // In Redis, what the quota counts: every replica's jobs.
                     try {
                       for (const auto& [owner, n] : shared_->active_by_owner(*http_conn_))
                         by_label[key_label(owner)] += n;
                     } catch (const QueueError&) {
                     }
                   }
                   std::vector<std::pair<Metrics::Labels, double>> out;
                   for (const auto& [label, n] : by_label) out.push_back({{{"key_id", label}}, n});
                   return out;
                 });
  metrics_.gauge("nonobtuse_api_keys", "API keys in use, by role", [this] {
    std::vector<std::pair<Metrics::Labels, double>> out;
    const auto counts = keys_.count_by_role();
    for (KeyRole role : {KeyRole::kClient, KeyRole::kOperator, KeyRole::kMetrics}) {
      const auto it = counts.find(role);
      out.push_back({{{"role", to_string(role)}},
                     it == counts.end() ? 0.0 : static_cast<double>(it->second)});
    }
    return out;
  });
  metrics_.describe_counter("nonobtuse_api_key_reloads_total",
                            "Re-reads of the API key file, by outcome (reloaded, failed)");
}

std::string Service::key_label(const std::string& owner) const {
  return key_labels_.admit(owner);
}

void Service::reload_keys(bool force) {
  const auto r = keys_.reload(force);
  if (!r) return;
  metrics_.add("nonobtuse_api_key_reloads_total", {{"outcome", r->ok ? "reloaded" : "failed"}});
  const char* trigger = force ? "SIGHUP" : "file_changed";
  if (!r->ok) {
    log_event("error", "api_keys_reload_failed",
              {{"trigger", trigger}, {"error", r->error}, {"keys_in_use", r->keys}});
    return;
  }
  // Ids only (never keys), and a bounded number of them.
  auto some = [](const std::vector<std::string>& ids) {
    return std::vector<std::string>(
        ids.begin(), ids.begin() + static_cast<long>(std::min<size_t>(20, ids.size())));
  };
  log_event("info", "api_keys_reloaded",
            {{"trigger", trigger},
             {"keys", r->keys},
             {"added_ids", some(r->added_ids)},
             {"removed_ids", some(r->removed_ids)}});
}

Service::Submitted Service::submit(MeshDocument input, uint64_t input_bytes, JobSpec spec,
                                   const Requester& who, const std::string& client,
                                   const std::string& idempotency_key, const std::string& digest,
                                   bool sync, std::string_view upload) {
  const bool keyed = keys_.enabled();
  // Once a job is in either queue: counted, and logged with `fields`.
  auto count_queued = [&](const Job& job, json fields) {
    metrics_.add("nonobtuse_jobs_submitted_total");
    if (keyed)
      metrics_.add("nonobtuse_key_jobs_submitted_total", {{"key_id", key_label(who.key_id)}});
    fields["job_id"] = job.id;
    fields["faces"] = job.input_faces;
    fields["bytes"] = job.input_bytes;
    fields["method"] = to_string(job.spec.options.remesh.method);
    if (keyed) fields["key_id"] = who.key_id;
    log_event("info", "job_queued", std::move(fields));
  };
  auto count_reject = [&](const std::string& code) {
    metrics_.add("nonobtuse_rejects_total", {{"reason", code}});
    if (keyed)
      metrics_.add("nonobtuse_key_rejects_total",
                   {{"key_id", key_label(who.key_id)}, {"reason", code}});
  };
  auto reject = [&](int status, const std::string& code, const std::string& message,
                    int retry_after = 0) {
    count_reject(code);
    throw ApiError(status, code, message, {}, retry_after);
  };
  if (draining_)
    reject(503, "shutting_down", "the server is shutting down and takes no new jobs", 5);

  // The pipeline's own budget stops the method gracefully before the hard limit cancels it.
  RemeshOptions& remesh = spec.options.remesh;
  const double soft_limit = 0.9 * config_.job_time_limit_s;
  if (remesh.time_budget_s <= 0 || remesh.time_budget_s > soft_limit)
    remesh.time_budget_s = soft_limit;

  if (shared_ && !sync) {
    // Idempotency, quota and capacity are checked in Redis, atomically and across
    // replicas, so no lock here: uploads to Redis go on side by side. The quota
    // also counts this replica's sync jobs, which never go there.
    int quota = 0;
    if (config_.max_jobs_per_client > 0) {
      quota = config_.max_jobs_per_client - store_.active_jobs(client);
      if (quota <= 0) quota = -1;
    }
    auto job = std::make_shared<Job>(random_id(), client, who.key_id, std::move(spec),
                                     std::move(input), input_bytes, 0, false);
    SharedQueue::Admission a;
    try {
      a = quota < 0 ? SharedQueue::Admission{SharedQueue::Admit::kQuota, {}}
                    : shared_->submit(*http_conn_, *job, upload, idempotency_key, digest, quota);
    } catch (const QueueError& e) {
      count_reject("queue_unavailable");
      queue_unavailable(e);
    }
    switch (a.outcome) {
      case SharedQueue::Admit::kAccepted:
        break;
      case SharedQueue::Admit::kReplayed:
      case SharedQueue::Admit::kConflict: {
        std::shared_ptr<Job> earlier;
        try {
          earlier = shared_->load(*http_conn_, a.job_id);
        } catch (const QueueError& e) {
          queue_unavailable(e);
        }
        // Expired between the two reads: the key is free again, a retry stores the job.
        if (!earlier)
          throw ApiError(503, "queue_unavailable",
                         "the earlier job of this Idempotency-Key just expired; retry", {}, 1);
        if (a.outcome == SharedQueue::Admit::kReplayed) return {earlier, true};
        count_reject("idempotency_conflict");
        throw ApiError(409, "idempotency_conflict",
                       "Idempotency-Key '" + idempotency_key +
                           "' was used with another body (mesh or options)",
                       earlier->id);
      }
      case SharedQueue::Admit::kQuota: {
        const std::string whose =
            keyed ? "API key '" + who.key_id + "'" : std::string("this client");
        reject(429, "quota_exceeded",
               whose + " already has " + std::to_string(config_.max_jobs_per_client) +
                   " queued or running jobs (the per-" + (keyed ? "key" : "client") + " quota)",
               retry_after_s());
        break;
      }
      case SharedQueue::Admit::kFull:
        reject(503, "queue_full",
               "the job queue is full (" + std::to_string(config_.queue_size) +
                   " jobs waiting on all replicas); retry later",
               retry_after_s());
        break;
    }
    count_queued(*job, {{"sync", false}, {"queue", "redis"}});
    try {
      if (auto stored = shared_->load(*http_conn_, job->id)) return {stored, false};
    } catch (const QueueError&) {
    }
    return {job, false};
  }

  std::lock_guard admission(admission_mutex_);
  if (!idempotency_key.empty()) {
    bool conflict = false;
    if (auto earlier = store_.find_idempotent(client, idempotency_key, digest, conflict)) {
      if (conflict) {
        count_reject("idempotency_conflict");
        throw ApiError(409, "idempotency_conflict",
                       "Idempotency-Key '" + idempotency_key +
                           "' was used with another body (mesh or options)",
                       earlier->id);
      }
      return {earlier, true};
    }
  }
  if (config_.max_jobs_per_client > 0 &&
      store_.active_jobs(client) >= config_.max_jobs_per_client) {
    const std::string whose = keyed ? "API key '" + who.key_id + "'" : std::string("this client");
    reject(429, "quota_exceeded",
           whose + " already has " + std::to_string(config_.max_jobs_per_client) +
               " queued or running jobs (the per-" + (keyed ? "key" : "client") + " quota)",
           retry_after_s());
  }

  spec.options.embed_report = [](const RunReport& r) { return nonobtuse::to_json(r).dump(); };

  const uint64_t cost = input_cost(input_bytes, input);
  if (!store_.reserve(cost)) {
    reject(503, "storage_full",
           "the server holds too much data to take this upload now (" + std::to_string(cost) +
               " bytes needed)",
           retry_after_s());
  }
  auto job = std::make_shared<Job>(random_id(), client, who.key_id, std::move(spec),
                                   std::move(input), input_bytes, cost, sync);
  store_.insert(job);
  switch (queue_->push(job)) {
    case WorkQueue<Job>::Push::kAccepted:
      break;
    case WorkQueue<Job>::Push::kFull:
      store_.erase(job->id);
      reject(503, "queue_full",
             "the job queue is full (" + std::to_string(config_.queue_size) +
                 " jobs waiting); retry later",
             retry_after_s());
      break;
    case WorkQueue<Job>::Push::kClosed:
      store_.erase(job->id);
      reject(503, "shutting_down", "the server is shutting down and takes no new jobs", 5);
      break;
  }
  if (!idempotency_key.empty())
    store_.remember_idempotent(client, idempotency_key, digest, job->id);
  count_queued(*job, {{"sync", sync}});
  return {job, false};
}

[[noreturn]] void Service::queue_unavailable(const QueueError& e) const {
  log_event("warn", "redis_error", {{"what", e.what()}});
  throw ApiError(503, "queue_unavailable",
                 "the shared job queue (Redis) is unreachable; retry shortly", {}, 1);
}

std::shared_ptr<Job> Service::find(const std::string& id, const Requester& who) {
  auto job = store_.find(id);
  if (!job && shared_) {
    try {
      job = shared_->load(*http_conn_, id);
    } catch (const QueueError& e) {
      queue_unavailable(e);
    }
  }
  if (job && !may_access(*job, who)) {
    log_event("warn", "job_access_denied",
              {{"job_id", job->id}, {"key_id", who.key_id}, {"owner", job->owner}});
    metrics_.add("nonobtuse_key_job_access_denied_total", {{"key_id", key_label(who.key_id)}});
    job.reset();
  }
  // One message for both cases: the answer must not tell an unknown id from another key's job.
  if (!job)
    throw ApiError(404, "job_not_found", "no job '" + id + "' (unknown, deleted or expired)");
  return job;
}

void Service::run(const std::shared_ptr<Job>& job) {
  std::optional<MeshDocument> input;
  {
    std::lock_guard lock(job->mutex);
    if (job->status != JobStatus::kQueued) return;  // cancelled while waiting
    job->status = JobStatus::kRunning;
    job->started_at = WallClock::now();
    job->stage = "read";
    input = std::move(job->input);
    job->input.reset();
  }
  metrics_.observe("nonobtuse_job_queue_wait_seconds", seconds_since(job->created_steady));
  Outcome o = execute(job, std::move(input));
  finish(job, o.status, std::move(o.error), std::move(o.result), std::move(o.report),
         std::move(o.report_text));
}

Service::Outcome Service::execute(const std::shared_ptr<Job>& job,
                                  std::optional<MeshDocument> input) {
  const auto started = SteadyClock::now();
  const auto deadline = started + std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(config_.job_time_limit_s));
  bool timed_out = false;
  const ProgressFn progress = [&](double fraction, std::string_view stage) {
    if (job->cancel_requested) return false;
    if (SteadyClock::now() > deadline) {
      timed_out = true;
      return false;
    }
    std::lock_guard lock(job->mutex);
    job->progress = std::clamp(std::max(job->progress, fraction), 0.0, 1.0);
    job->stage = std::string(stage);
    return true;
  };

  std::optional<JobError> error;
  JobStatus status = JobStatus::kSucceeded;
  std::shared_ptr<const std::string> result, report_text;
  std::shared_ptr<const json> report;
  try {
    if (job->spec.test.delay_ms > 0) {
      // A fake stage that holds the worker like a long pass would, cancellable between slices.
      const auto until = started + std::chrono::milliseconds(job->spec.test.delay_ms);
      while (SteadyClock::now() < until) {
        const double f = std::chrono::duration<double>(SteadyClock::now() - started) /
                         std::chrono::milliseconds(job->spec.test.delay_ms);
        if (!progress(0.05 * f, "test_delay")) throw Cancelled();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    if (job->spec.test.fail) throw std::runtime_error("injected failure (X-Nonobtuse-Test-Fail)");
    JobOptions options = job->spec.options;
    // A job read back from Redis has lost its function-valued options.
    if (!options.embed_report)
      options.embed_report = [](const RunReport& r) { return nonobtuse::to_json(r).dump(); };
    options.parallelism.threads = static_cast<unsigned>(config_.threads_per_job);
    JobResult out = run_remesh_job([&] { return std::move(*input); }, options, progress);
    auto r = std::make_shared<json>(nonobtuse::to_json(out.report));
    report_text = std::make_shared<const std::string>(r->dump(2) + "\n");
    report = std::move(r);
    result = std::make_shared<const std::string>(std::move(out.bytes));
    if (job->cancel_requested) throw Cancelled();  // DELETE won the race with the last pass
  } catch (const Cancelled&) {
    result.reset();
    report.reset();
    report_text.reset();
    if (timed_out) {
      status = JobStatus::kFailed;
      error = JobError{"time_limit_exceeded", "the job ran longer than the per-job limit of " +
                                                  json(config_.job_time_limit_s).dump() + " s"};
    } else {
      status = JobStatus::kCancelled;
      error = JobError{"cancelled",
                       draining_ ? "cancelled: the server shut down" : "cancelled by request"};
    }
  } catch (const InputError& e) {
    status = JobStatus::kFailed;
    error = JobError{to_string(e.code()), e.what()};
  } catch (const std::invalid_argument& e) {
    status = JobStatus::kFailed;
    error = JobError{"invalid_options", e.what()};
  } catch (const std::bad_alloc&) {
    status = JobStatus::kFailed;
    error = JobError{"internal_error", "the job ran out of memory"};
    log_event("error", "job_error", {{"job_id", job->id}, {"what", "std::bad_alloc"}});
  } catch (const std::exception& e) {
    status = JobStatus::kFailed;
    error = JobError{"internal_error",
                     "the job failed inside the server (see the log for job " + job->id + ")"};
    log_event("error", "job_error", {{"job_id", job->id}, {"what", e.what()}});
  }
  input.reset();
  const double took = seconds_since(started);
  metrics_.observe("nonobtuse_job_duration_seconds", took);
  mean_job_s_ = 0.8 * mean_job_s_.load() + 0.2 * took;
  return {status, std::move(error), std::move(result), std::move(report), std::move(report_text)};
}

void Service::finish(const std::shared_ptr<Job>& job, JobStatus status,
                     std::optional<JobError> error, std::shared_ptr<const std::string> result,
                     std::shared_ptr<const json> report,
                     std::shared_ptr<const std::string> report_text) {
  const uint64_t cost = (result ? result->size() : 0) + (report_text ? 2 * report_text->size() : 0);
  {
    std::lock_guard lock(job->mutex);
    job->status = status;
    job->finished_at = WallClock::now();
    if (status == JobStatus::kSucceeded) job->progress = 1;
    job->stage = status == JobStatus::kSucceeded ? "done" : to_string(status);
    job->error = std::move(error);
    job->result = std::move(result);
    job->report = std::move(report);
    job->report_text = std::move(report_text);
    job->input.reset();
  }
  store_.finished(job, cost);
  job->changed.notify_all();
  count_finished(*job, status);
  log_finished(*job, status);
  if (job->spec.callback_url.empty()) return;
  // The job document carries the report, which a key removed while its job ran
  // may no longer read: its own callback URL is no exception.
  if (keys_.enabled() && !keys_.has_id(job->owner)) {
    {
      std::lock_guard lock(job->mutex);
      job->callback_state = CallbackState::kFailed;
    }
    metrics_.add("nonobtuse_webhooks_total", {{"outcome", "skipped"}});
    log_event("warn", "webhook_skipped",
              {{"job_id", job->id}, {"key_id", job->owner}, {"reason", "key_removed"}});
    return;
  }
  webhooks_->send(job->id, job->spec.callback_url, to_json(*job).dump());
}

void Service::count_finished(const Job& job, JobStatus status) {
  metrics_.add("nonobtuse_jobs_finished_total", {{"status", to_string(status)}});
  if (keys_.enabled())
    metrics_.add("nonobtuse_key_jobs_finished_total",
                 {{"key_id", key_label(job.owner)}, {"status", to_string(status)}});
  if (status == JobStatus::kSucceeded)
    metrics_.add("nonobtuse_faces_processed_total", {}, static_cast<double>(job.input_faces));
}

void Service::log_finished(const Job& job, JobStatus status) {
  json fields = {{"job_id", job.id}, {"status", to_string(status)}, {"sync", job.sync}};
  if (!job.owner.empty()) fields["key_id"] = job.owner;
  {
    std::lock_guard lock(job.mutex);
    if (job.error) fields["error"] = job.error->code;
    if (job.started_at && job.finished_at)
      fields["run_ms"] =
          std::chrono::duration<double, std::milli>(*job.finished_at - *job.started_at).count();
    if (job.shared) fields["attempts"] = job.attempts;
  }
  log_event(status == JobStatus::kFailed ? "warn" : "info", "job_finished", std::move(fields));
}

Service::Cancel Service::cancel(const std::shared_ptr<Job>& job, std::chrono::milliseconds wait) {
  if (job->shared) return cancel_shared(job, wait);
  JobStatus status;
  {
    std::lock_guard lock(job->mutex);
    status = job->status;
  }
  if (is_finished(status)) {
    store_.erase(job->id);
    log_event("info", "job_deleted", {{"job_id", job->id}});
    return Cancel::kDeleted;
  }
  job->cancel_requested = true;
  if (status == JobStatus::kQueued && queue_->remove(job.get())) {
    finish(job, JobStatus::kCancelled, JobError{"cancelled", "cancelled by request"}, nullptr,
           nullptr, nullptr);
    return Cancel::kCancelled;
  }
  // Running (or just picked up by a worker): it stops at its next progress check.
  return wait_finished(job, SteadyClock::now() + wait) ? Cancel::kCancelled : Cancel::kStopping;
}

bool Service::wait_finished(const std::shared_ptr<Job>& job, SteadyClock::time_point deadline) {
  std::unique_lock lock(job->mutex);
  return job->changed.wait_until(lock, deadline, [&] { return is_finished(job->status); });
}

void Service::forget(const std::string& id) {
  store_.erase(id);
}

Service::Result Service::result(const std::shared_ptr<Job>& job, const WriteOptions& wanted) const {
  std::shared_ptr<const std::string> bytes, report;
  JobStatus status;
  bool evicted;
  {
    std::lock_guard lock(job->mutex);
    status = job->status;
    bytes = job->result;
    report = job->report_text;
    evicted = job->result_evicted;
  }
  if (job->shared && status == JobStatus::kSucceeded && !bytes) {
    try {
      if (auto stored = shared_->result(*job))
        bytes = std::make_shared<const std::string>(std::move(*stored));
    } catch (const QueueError& e) {
      queue_unavailable(e);
    }
  }
  if (status == JobStatus::kQueued || status == JobStatus::kRunning)
    throw ApiError(409, "not_ready", "job " + job->id + " is " + to_string(status), job->id, 1);
  if (status == JobStatus::kFailed)
    throw ApiError(409, "job_failed", "job " + job->id + " failed; GET the job for its error",
                   job->id);
  if (status == JobStatus::kCancelled)
    throw ApiError(409, "job_cancelled", "job " + job->id + " was cancelled", job->id);
  if (evicted || !bytes)
    throw ApiError(410, "result_gone",
                   job->shared ? "the stored result of job " + job->id + " expired or was removed"
                               : "the result of job " + job->id +
                                     " was evicted to keep stored bytes under the cap",
                   job->id);
  const WriteOptions& stored = job->spec.options.write;
  const bool same = wanted.format == stored.format && wanted.draco == stored.draco &&
                    (!wanted.draco || wanted.draco_position_bits == stored.draco_position_bits);
  if (same) return {bytes, stored.format, false};
  // Re-encode what was stored: the remesher's double-precision output is gone by now.
  MeshDocument doc = read_mesh_bytes(*bytes, "result " + job->id, stored.format);
  std::vector<TriangleMesh> outputs;
  // The stored file's UVs, normals, colours and skins are written again as they were read.
  std::vector<VertexAttributes> attributes;
  const bool any = std::any_of(doc.units.begin(), doc.units.end(),
                               [](const MeshUnit& u) { return !u.vertex_attributes.empty(); });
  for (const MeshUnit& unit : doc.units) {
    outputs.push_back(unit.mesh);
    if (any) attributes.push_back(unit.vertex_attributes);
  }
  WriteOptions w = wanted;
  if (report) w.report_json = json::parse(*report).dump();
  // A stored result that met the bound keeps it in the new encoding too.
  const RemeshOptions& asked = job->spec.options.remesh;
  WriteResult written =
      write_mesh_keeping_bound(doc, outputs, asked.angles, w, nullptr, attributes);
  return {std::make_shared<const std::string>(std::move(written.bytes)), w.format, true};
}

std::shared_ptr<const std::string> Service::report_text(const std::shared_ptr<Job>& job) const {
  std::shared_ptr<const std::string> text;
  {
    std::lock_guard lock(job->mutex);
    text = job->report_text;
  }
  if (!text) result(job, job->spec.options.write);  // throws the reason
  return text;
}

int Service::retry_after_s() const {
  const double workers = std::max(1, config_.workers);
  const double wait =
      (static_cast<double>(queue_ ? queue_->depth() : 0) + 1) * mean_job_s_ / workers;
  return static_cast<int>(std::clamp(std::ceil(wait), 1.0, 60.0));
}

std::optional<std::string> Service::not_ready() const {
  if (draining_) return "the server is draining and takes no new jobs";
  if (shared_ && !shared_->ping(*http_conn_))
    return "the shared job queue (Redis) is unreachable; reconnecting";
  return std::nullopt;
}

json Service::health(bool ready) const {
  size_t depth = queue_->depth(), running = queue_->running();
  if (shared_) {
    {
      std::lock_guard lock(held_mutex_);
      running += held_.size();
    }
    try {
      depth += static_cast<size_t>(shared_->depth(*http_conn_));
    } catch (const QueueError&) {
    }
  }
  json bounds = json::object();
  for (const std::string& name : method_names()) {
    const SupportedBounds b = supported_bounds(*parse_method(name));
    bounds[name] = {{"min_angle_deg", {b.min_lo, b.min_hi}},
                    {"max_angle_deg", {b.max_lo, b.max_hi}},
                    {"min_below_max", b.ordered},
                    {"why", b.why}};
  }
  return {
      {"status", ready ? "ready" : "ok"},
      {"version", NONOBTUSE_VERSION},
      {"uptime_s", seconds_since(started_)},
      {"methods", method_names()},
      {"angle_bounds", bounds},
      {"workers", config_.workers},
      {"queue", {{"depth", depth}, {"capacity", config_.queue_size}, {"running", running}}},
      {"limits",
       {{"max_upload_bytes", config_.max_upload_bytes},
        {"max_triangles", config_.max_triangles},
        {"sync_max_triangles", config_.sync_max_triangles},
        {"job_time_limit_s", config_.job_time_limit_s},
        {"result_ttl_s", config_.result_ttl_s},
        {"max_stored_bytes", config_.max_stored_bytes}}},
  };
}

void Service::begin_drain() {
  if (draining_.exchange(true)) return;
  queue_->close();
  log_event("info", "draining",
            {{"queued", queue_->depth()},
             {"running", queue_->running()},
             {"grace_s", config_.drain_grace_s}});
}

bool Service::wait_drained(SteadyClock::time_point deadline) {
  if (!queue_->wait_idle(deadline)) return false;
  if (shared_) {
    std::unique_lock lock(held_mutex_);
    // Workers take nothing new while draining; what they hold runs to its end.
    if (!lease_wake_.wait_until(lock, deadline, [&] { return held_.empty(); })) return false;
  }
  return webhooks_->wait_idle(deadline);
}

void Service::housekeeping() {
  double period_s = std::clamp(config_.result_ttl_s / 4, 0.05, 1.0);
  const bool poll_keys = keys_.enabled() && config_.api_key_poll_s > 0;
  if (poll_keys) period_s = std::min(period_s, std::max(config_.api_key_poll_s, 0.05));
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(period_s));
  const auto key_period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(config_.api_key_poll_s));
  auto keys_checked = SteadyClock::now();
  auto blobs_swept = SteadyClock::now();
  std::unique_lock lock(housekeeping_mutex_);
  while (!housekeeping_wake_.wait_for(lock, period, [&] { return stopping_; })) {
    lock.unlock();
    if (const size_t n = store_.sweep()) log_event("info", "jobs_expired", {{"count", n}});
    if (shared_ && SteadyClock::now() - blobs_swept > std::chrono::seconds(30)) {
      blobs_swept = SteadyClock::now();
      shared_->sweep();
    }
    if (poll_keys && SteadyClock::now() - keys_checked >= key_period) {
      keys_checked = SteadyClock::now();
      reload_keys(false);
    }
    lock.lock();
  }
}

void Service::shutdown() {
  std::call_once(shutdown_once_, [&] {
    draining_ = true;
    if (shared_) {
      // What still runs goes back to the queue for another replica, not to "cancelled".
      handing_back_ = true;
      stop_shared_ = true;
      {
        std::lock_guard lock(held_mutex_);
        for (auto& [id, held] : held_) held.job->cancel_requested = true;
      }
      for (std::thread& t : shared_workers_)
        if (t.joinable()) t.join();
      lease_wake_.notify_all();
      if (lease_keeper_.joinable()) lease_keeper_.join();
    }
    for (const auto& job : store_.all()) job->cancel_requested = true;
    for (const auto& job : queue_->stop()) {
      finish(job, JobStatus::kCancelled, JobError{"cancelled", "cancelled: the server shut down"},
             nullptr, nullptr, nullptr);
    }
    webhooks_->stop();
    {
      std::lock_guard lock(housekeeping_mutex_);
      stopping_ = true;
    }
    housekeeping_wake_.notify_all();
    if (housekeeper_.joinable()) housekeeper_.join();
  });
}

// ---- --queue redis://

namespace {

// Sleeps up to `s` seconds in slices, returning early once `stop` is set.
void nap(double s, const std::atomic<bool>& stop) {
  const auto until = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                              std::chrono::duration<double>(s));
  while (!stop && SteadyClock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace

void Service::shared_worker() {
  const auto conn = shared_->session();
  std::string cursor = "0-0";
  double backoff_s = 0.05;
  while (!stop_shared_) {
    if (draining_) {
      nap(0.05, stop_shared_);
      continue;
    }
    std::optional<SharedQueue::Delivery> delivery;
    try {
      // Short blocks, so that a drain or shutdown is seen within half a second.
      delivery = shared_->next(*conn, cursor, 0.5);
      backoff_s = 0.05;
    } catch (const QueueError& e) {
      if (!e.unreachable) log_event("error", "redis_error", {{"what", e.what()}});
      nap(backoff_s, stop_shared_);
      backoff_s = std::min(backoff_s * 2, 2.0);
      continue;
    }
    if (delivery) run_shared(*conn, *delivery);
  }
}

void Service::run_shared(SharedQueue::Session& conn, const SharedQueue::Delivery& d) {
  SharedQueue::Start start;
  std::shared_ptr<Job> job;
  try {
    start = shared_->start(conn, d);
    if (start.kind == SharedQueue::StartKind::kGone) return;
    if (start.kind == SharedQueue::StartKind::kDone) {
      // Its result was stored before the entry was acknowledged: nothing to compute again.
      metrics_.add("nonobtuse_shared_jobs_total", {{"event", "redelivered_finished"}});
      log_event("info", "job_redelivered_finished", {{"job_id", d.job_id}});
      return;
    }
    job = shared_->load(conn, d.job_id);
  } catch (const std::exception& e) {
    // The entry stays pending: once its lease lapses a worker tries it again.
    log_event("warn", "job_start_failed", {{"job_id", d.job_id}, {"what", e.what()}});
    return;
  }
  if (!job) return;
  const SharedQueue::Lease& lease = start.lease;
  if (start.kind == SharedQueue::StartKind::kCancel) {
    finish_shared(
        conn, lease, job,
        {JobStatus::kCancelled, JobError{"cancelled", "cancelled by request"}, {}, {}, {}});
    return;
  }
  if (start.kind == SharedQueue::StartKind::kExhausted) {
    metrics_.add("nonobtuse_shared_jobs_total", {{"event", "attempts_exhausted"}});
    finish_shared(conn, lease, job,
                  {JobStatus::kFailed,
                   JobError{"attempts_exhausted",
                            "the job was started " + std::to_string(start.attempts) +
                                " times (--max-attempts) and each time the replica running it "
                                "was lost before it finished"},
                   {},
                   {},
                   {}});
    return;
  }
  if (draining_ || stop_shared_) {
    hand_back(conn, lease, *job, false);
    return;
  }
  if (d.reclaimed) {
    metrics_.add("nonobtuse_shared_jobs_total", {{"event", "reclaimed"}});
    log_event("info", "job_reclaimed", {{"job_id", job->id}, {"attempt", start.attempts}});
  }
  {
    // Held (and so renewed) before the input is fetched: a large one takes a while.
    std::lock_guard lock(held_mutex_);
    held_[job->id] = Held{job, lease};
  }
  log_event("info", "job_started",
            {{"job_id", job->id},
             {"attempt", start.attempts},
             {"fence", lease.fence},
             {"consumer", consumer_}});
  Outcome outcome;
  bool unreachable = false;
  try {
    const auto bytes = shared_->input(conn, job->id);
    if (!bytes) {
      outcome = {
          JobStatus::kFailed,
          JobError{"input_gone", "the stored upload expired before a worker started the job"},
          {},
          {},
          {}};
    } else {
      MeshDocument doc = decode_upload(
          *bytes, job->input_format,
          {.max_triangles = config_.max_triangles, .max_buffer_bytes = config_.max_upload_bytes});
      metrics_.observe("nonobtuse_job_queue_wait_seconds", seconds_since(job->created_steady));
      outcome = execute(job, std::move(doc));
    }
  } catch (const ApiError& e) {
    outcome = {JobStatus::kFailed, JobError{e.code, e.what()}, {}, {}, {}};
  } catch (const QueueError& e) {
    log_event("warn", "redis_error", {{"job_id", job->id}, {"what", e.what()}});
    unreachable = true;
  }
  Held held;
  {
    std::lock_guard lock(held_mutex_);
    held = held_[job->id];
    held_.erase(job->id);
  }
  lease_wake_.notify_all();
  if (unreachable) return;  // pending still: retried once the lease lapses
  if (held.lost) {
    metrics_.add("nonobtuse_shared_jobs_total", {{"event", "lease_lost"}});
    log_event("warn", "job_abandoned",
              {{"job_id", job->id}, {"fence", lease.fence}, {"reason", "lease_lost"}});
    return;
  }
  if (handing_back_ && !held.cancelled && outcome.status == JobStatus::kCancelled) {
    hand_back(conn, lease, *job, true);
    return;
  }
  finish_shared(conn, lease, job, std::move(outcome));
}

void Service::hand_back(SharedQueue::Session& conn, const SharedQueue::Lease& lease, const Job& job,
                        bool started) {
  try {
    if (shared_->hand_back(conn, lease)) {
      metrics_.add("nonobtuse_shared_jobs_total", {{"event", "handed_back"}});
      log_event("info", "job_handed_back", {{"job_id", job.id}, {"started", started}});
    }
  } catch (const QueueError&) {
    // Left pending: another replica takes it over when the lease lapses.
  }
}

void Service::finish_shared(SharedQueue::Session& conn, const SharedQueue::Lease& lease,
                            const std::shared_ptr<Job>& job, Outcome o) {
  const SharedQueue::Finish f{o.status, o.error, o.result, o.report_text};
  bool stored = false;
  double backoff_s = 0.1;
  for (int attempt = 0; attempt < 6 && !stored; ++attempt) {
    try {
      if (!shared_->finish(conn, lease, f)) {
        // Someone started the job again since (our lease lapsed): theirs is the result.
        metrics_.add("nonobtuse_shared_jobs_total", {{"event", "stale_result"}});
        log_event("warn", "job_result_rejected",
                  {{"job_id", job->id}, {"fence", lease.fence}, {"reason", "stale_fence"}});
        return;
      }
      stored = true;
    } catch (const QueueError& e) {
      log_event("warn", "redis_error", {{"job_id", job->id}, {"what", e.what()}});
      std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s));
      backoff_s *= 2;
    }
  }
  if (!stored) {
    log_event("error", "job_result_unsaved", {{"job_id", job->id}, {"fence", lease.fence}});
    return;
  }
  {
    std::lock_guard lock(job->mutex);
    job->status = o.status;
    job->finished_at = WallClock::now();
    job->expires_at = *job->finished_at + std::chrono::duration_cast<WallClock::duration>(
                                              std::chrono::duration<double>(config_.result_ttl_s));
    if (o.status == JobStatus::kSucceeded) job->progress = 1;
    job->stage = o.status == JobStatus::kSucceeded ? "done" : to_string(o.status);
    job->error = o.error;
    job->report = o.report;
    job->report_text = o.report_text;
    if (o.result) job->result_size = o.result->size();
  }
  count_finished(*job, o.status);
  log_finished(*job, o.status);
  if (job->spec.callback_url.empty()) return;
  if (keys_.enabled() && !keys_.has_id(job->owner)) {
    metrics_.add("nonobtuse_webhooks_total", {{"outcome", "skipped"}});
    log_event("warn", "webhook_skipped",
              {{"job_id", job->id}, {"key_id", job->owner}, {"reason", "key_removed"}});
    return;
  }
  webhooks_->send(job->id, job->spec.callback_url, to_json(*job).dump());
}

void Service::keep_leases() {
  const auto conn = shared_->session();
  // Every lease/3 at least, and often enough that progress looks live.
  const auto tick = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(std::min(config_.lease_s / 3, 0.5)));
  std::unique_lock lock(held_mutex_);
  while (!stop_shared_) {
    lease_wake_.wait_for(lock, tick, [&] { return stop_shared_.load(); });
    if (stop_shared_) break;
    const std::vector<std::pair<std::string, Held>> snapshot(held_.begin(), held_.end());
    lock.unlock();
    for (const auto& [id, h] : snapshot) {
      if (h.lost) continue;
      double progress;
      std::string stage;
      {
        std::lock_guard job_lock(h.job->mutex);
        progress = h.job->progress;
        stage = h.job->stage;
      }
      SharedQueue::Renew r;
      try {
        r = shared_->renew(*conn, h.lease, progress, stage);
      } catch (const QueueError&) {
        continue;  // next tick; should the lease lapse meanwhile, the fence protects the result
      }
      if (r == SharedQueue::Renew::kHeld) continue;
      h.job->cancel_requested = true;
      std::lock_guard held_lock(held_mutex_);
      const auto it = held_.find(id);
      if (it == held_.end()) continue;
      if (r == SharedQueue::Renew::kLost) {
        it->second.lost = true;
        log_event("warn", "job_lease_lost", {{"job_id", id}, {"fence", h.lease.fence}});
      } else {
        it->second.cancelled = true;
      }
    }
    lock.lock();
  }
}

Service::Cancel Service::cancel_shared(const std::shared_ptr<Job>& job,
                                       std::chrono::milliseconds wait) {
  SharedQueue::Cancel c = SharedQueue::Cancel::kGone;
  try {
    c = shared_->cancel(*http_conn_, job->id);
    switch (c) {
      case SharedQueue::Cancel::kGone:
        break;
      case SharedQueue::Cancel::kFinished:
        shared_->erase(*http_conn_, job->id);
        log_event("info", "job_deleted", {{"job_id", job->id}});
        return Cancel::kDeleted;
      case SharedQueue::Cancel::kCancelled:
        shared_->refresh(*http_conn_, *job);
        count_finished(*job, JobStatus::kCancelled);
        log_finished(*job, JobStatus::kCancelled);
        if (!job->spec.callback_url.empty() && (!keys_.enabled() || keys_.has_id(job->owner)))
          webhooks_->send(job->id, job->spec.callback_url, to_json(*job).dump());
        return Cancel::kCancelled;
      case SharedQueue::Cancel::kStopping: {
        // The replica running it sees the flag at its next lease renewal.
        const auto until = SteadyClock::now() + wait;
        for (int i = 0; i < 10'000 && SteadyClock::now() < until; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          if (!shared_->refresh(*http_conn_, *job)) return Cancel::kCancelled;
          std::lock_guard lock(job->mutex);
          if (is_finished(job->status)) return Cancel::kCancelled;
        }
        return Cancel::kStopping;
      }
    }
  } catch (const QueueError& e) {
    queue_unavailable(e);
  }
  throw ApiError(404, "job_not_found", "no job '" + job->id + "' (unknown, deleted or expired)");
}

}  // namespace nonobtuse::server
