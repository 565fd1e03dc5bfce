// One remeshing job as the service tracks it: what was asked (fixed at
// submission), where it is (guarded by `mutex`), and what it produced.
#pragma once

#include "api_keys.h"
#include "io/mesh_document.h"
#include "pipeline/remesh_job.h"
#include "util.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace nonobtuse::server {

enum class JobStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* to_string(JobStatus status);
inline bool is_finished(JobStatus s) {
  return s == JobStatus::kSucceeded || s == JobStatus::kFailed || s == JobStatus::kCancelled;
}

enum class CallbackState { kPending, kDelivered, kFailed };

struct JobError {
  std::string code;  // stable, snake_case (error.schema.json)
  std::string message;
};

// Hooks that only a server started with --enable-test-hooks honours, so tests can
// hold a job in a running state or make it fail without a big or broken mesh.
struct TestHooks {
  int delay_ms = 0;   // a fake stage "test_delay" before the pipeline, cancellable
  bool fail = false;  // throw an internal error in the worker
};

struct JobSpec {
  JobOptions options;  // core options (remesh, write, distance); embed_report set by the service
  std::string callback_url;  // empty: no webhook
  TestHooks test;
};

struct Job {
  Job(std::string id, std::string client, std::string owner, JobSpec spec, MeshDocument input,
      uint64_t input_bytes, uint64_t input_cost, bool sync);
  // What a shared store (--queue redis://) keeps of a job's submission, so that any
  // replica can rebuild the job from it.
  struct Stored {
    WallClock::time_point created_at;
    MeshFormat input_format = MeshFormat::kGlb;
    uint64_t input_bytes = 0, input_faces = 0;
    size_t input_units = 0;
  };
  // A job read back from a shared store: a snapshot, not the live object of a worker.
  Job(std::string id, std::string client, std::string owner, JobSpec spec, const Stored& stored);

  // Fixed at submission.
  const std::string id;
  const std::string client;  // quota and idempotency scope: "key:" + owner, or "addr:" + address
  // Id of the API key that created the job (api_keys.h); empty when the server has
  // no keys. A plain string, so any job store can keep it with the job.
  const std::string owner;
  const JobSpec spec;
  const WallClock::time_point created_at;
  const SteadyClock::time_point created_steady;
  const MeshFormat input_format;
  const uint64_t input_bytes;  // upload size
  const uint64_t input_faces;
  const size_t input_units;
  const uint64_t input_cost;  // bytes charged to the store while the input is held
  const bool sync;            // POST /v1/remesh: never listed, dropped after the answer
  const bool shared;          // lives in a shared store; this object is a copy of it

  std::atomic<bool> cancel_requested{false};

  mutable std::mutex mutex;
  std::condition_variable changed;  // notified when the job finishes
  // Guarded by mutex:
  JobStatus status = JobStatus::kQueued;
  double progress = 0;
  std::string stage = "queued";
  std::optional<WallClock::time_point> started_at, finished_at, expires_at;
  std::optional<SteadyClock::time_point> expires_steady;
  std::optional<JobError> error;
  std::optional<MeshDocument> input;          // released when the job starts running
  std::shared_ptr<const std::string> result;  // the encoded mesh
  std::shared_ptr<const nlohmann::ordered_json> report;
  std::shared_ptr<const std::string> report_text;  // the report as served (CLI --report bytes)
  uint64_t result_cost = 0;                        // bytes of result + report charged to the store
  bool result_evicted = false;
  CallbackState callback_state = CallbackState::kPending;
  int callback_attempts = 0;
  // Shared jobs only: where the stored result is (fetched when asked for, not
  // with every status poll), its size, and how many times a worker started it.
  std::string result_ref;
  std::optional<uint64_t> result_size;
  int attempts = 0;
};

// Whether `who` may see the job (GET, DELETE, result, report): the key id that
// created it, or an operator key. Without API keys both ids are empty: anyone.
inline bool may_access(const Job& job, const Requester& who) {
  return who.role == KeyRole::kOperator || job.owner == who.key_id;
}

// The Job document of proto/schemas/job.schema.json (takes the job's lock).
nlohmann::ordered_json to_json(const Job& job);

}  // namespace nonobtuse::server
