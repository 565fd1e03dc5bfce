#include "jobs/job_store.h"

#include <algorithm>

namespace nonobtuse::server {

JobStore::JobStore(double ttl_s, uint64_t max_bytes, Now now)
    : ttl_s_(ttl_s), max_bytes_(max_bytes), now_(std::move(now)) {}

bool JobStore::reserve(uint64_t bytes) {
  std::lock_guard lock(mutex_);
  if (bytes > max_bytes_) return false;
  if (bytes_ + bytes > max_bytes_) sweep_locked();
  if (bytes_ + bytes > max_bytes_) evict_results_locked(bytes);
  if (bytes_ + bytes > max_bytes_) return false;
  bytes_ += bytes;
  return true;
}

void JobStore::release(uint64_t bytes) {
  std::lock_guard lock(mutex_);
  bytes_ -= std::min(bytes_, bytes);
}

void JobStore::insert(const std::shared_ptr<Job>& job) {
  std::lock_guard lock(mutex_);
  if (job->sync) {
    sync_jobs_.push_back(job);
  } else {
    jobs_[job->id] = job;
  }
}

std::shared_ptr<Job> JobStore::find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

bool JobStore::erase(const std::string& id) {
  std::lock_guard lock(mutex_);
  const bool known = jobs_.count(id) > 0 || std::any_of(sync_jobs_.begin(), sync_jobs_.end(),
                                                        [&](const auto& j) { return j->id == id; });
  if (known) forget_locked(id);
  return known;
}

void JobStore::forget_locked(const std::string& id) {
  std::shared_ptr<Job> job;
  if (const auto it = jobs_.find(id); it != jobs_.end()) {
    job = it->second;
    jobs_.erase(it);
  } else {
    const auto s = std::find_if(sync_jobs_.begin(), sync_jobs_.end(),
                                [&](const auto& j) { return j->id == id; });
    if (s == sync_jobs_.end()) return;
    job = *s;
    sync_jobs_.erase(s);
  }
  uint64_t held = 0;
  {
    std::lock_guard job_lock(job->mutex);
    // A job still waiting or running keeps its input charge until finished() moves it.
    if (is_finished(job->status)) {
      held = job->result_cost;
      job->result_cost = 0;
    } else {
      held = job->input_cost;
      job->cancel_requested = true;
    }
    job->result.reset();
    job->report.reset();
    job->report_text.reset();
    job->input.reset();
  }
  bytes_ -= std::min(bytes_, held);
  finished_order_.erase(std::remove(finished_order_.begin(), finished_order_.end(), id),
                        finished_order_.end());
  for (auto it = idempotency_.begin(); it != idempotency_.end();) {
    it = it->second.job_id == id ? idempotency_.erase(it) : std::next(it);
  }
}

std::shared_ptr<Job> JobStore::find_idempotent(const std::string& client, const std::string& key,
                                               const std::string& digest, bool& conflict) const {
  std::lock_guard lock(mutex_);
  conflict = false;
  const auto it = idempotency_.find(client + "\n" + key);
  if (it == idempotency_.end()) return nullptr;
  const auto job = jobs_.find(it->second.job_id);
  if (job == jobs_.end()) return nullptr;
  conflict = it->second.digest != digest;
  return job->second;
}

void JobStore::remember_idempotent(const std::string& client, const std::string& key,
                                   const std::string& digest, const std::string& job_id) {
  std::lock_guard lock(mutex_);
  idempotency_[client + "\n" + key] = {digest, job_id};
}

void JobStore::finished(const std::shared_ptr<Job>& job, uint64_t result_cost) {
  std::lock_guard lock(mutex_);
  const bool indexed =
      jobs_.count(job->id) > 0 || std::any_of(sync_jobs_.begin(), sync_jobs_.end(),
                                              [&](const auto& j) { return j->id == job->id; });
  {
    std::lock_guard job_lock(job->mutex);
    const auto expires = now_() + std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(ttl_s_));
    job->expires_steady = expires;
    job->expires_at = WallClock::now() + std::chrono::duration_cast<WallClock::duration>(
                                             std::chrono::duration<double>(ttl_s_));
    if (!indexed) {
      // Deleted while running: its charge went with it; keep nothing.
      job->result.reset();
      job->report_text.reset();
      return;
    }
    bytes_ -= std::min(bytes_, job->input_cost);
    job->result_cost = result_cost;
  }
  bytes_ += result_cost;
  if (!job->sync) finished_order_.push_back(job->id);
  if (bytes_ > max_bytes_) evict_results_locked(0);
}

void JobStore::evict_results_locked(uint64_t need) {
  for (size_t i = 0; i < finished_order_.size() && bytes_ + need > max_bytes_; ++i) {
    const auto it = jobs_.find(finished_order_[i]);
    if (it == jobs_.end()) continue;
    Job& job = *it->second;
    std::lock_guard job_lock(job.mutex);
    if (job.result_cost == 0) continue;
    bytes_ -= std::min(bytes_, job.result_cost);
    job.result_cost = 0;
    job.result.reset();
    job.report_text.reset();
    job.result_evicted = true;
  }
}

size_t JobStore::sweep() {
  std::lock_guard lock(mutex_);
  return sweep_locked();
}

size_t JobStore::sweep_locked() {
  const auto now = now_();
  std::vector<std::string> expired;
  for (const std::string& id : finished_order_) {
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) continue;
    std::lock_guard job_lock(it->second->mutex);
    if (it->second->expires_steady && *it->second->expires_steady <= now) expired.push_back(id);
  }
  for (const std::string& id : expired) forget_locked(id);
  return expired.size();
}

int JobStore::active_jobs(const std::string& client) const {
  std::lock_guard lock(mutex_);
  int n = 0;
  auto count = [&](const std::shared_ptr<Job>& job) {
    if (job->client != client) return;
    std::lock_guard job_lock(job->mutex);
    if (!is_finished(job->status)) ++n;
  };
  for (const auto& [id, job] : jobs_) count(job);
  for (const auto& job : sync_jobs_) count(job);
  return n;
}

std::map<std::string, int> JobStore::active_by_owner() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, int> n;
  auto count = [&](const std::shared_ptr<Job>& job) {
    std::lock_guard job_lock(job->mutex);
    if (!is_finished(job->status)) ++n[job->owner];
  };
  for (const auto& [id, job] : jobs_) count(job);
  for (const auto& job : sync_jobs_) count(job);
  return n;
}

std::map<JobStatus, size_t> JobStore::count_by_status() const {
  std::lock_guard lock(mutex_);
  std::map<JobStatus, size_t> counts;
  for (JobStatus s : {JobStatus::kQueued, JobStatus::kRunning, JobStatus::kSucceeded,
                      JobStatus::kFailed, JobStatus::kCancelled})
    counts[s] = 0;
  for (const auto& [id, job] : jobs_) {
    std::lock_guard job_lock(job->mutex);
    ++counts[job->status];
  }
  return counts;
}

uint64_t JobStore::charged_bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

std::vector<std::shared_ptr<Job>> JobStore::all() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<Job>> out(sync_jobs_.begin(), sync_jobs_.end());
  for (const auto& [id, job] : jobs_) out.push_back(job);
  return out;
}

size_t JobStore::size() const {
  std::lock_guard lock(mutex_);
  return jobs_.size();
}

}  // namespace nonobtuse::server
