#include "jobs/job.h"

#include "report_json.h"

namespace nonobtuse::server {

const char* to_string(JobStatus status) {
  switch (status) {
    case JobStatus::kQueued:
      return "queued";
    case JobStatus::kRunning:
      return "running";
    case JobStatus::kSucceeded:
      return "succeeded";
    case JobStatus::kFailed:
      return "failed";
    case JobStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

namespace {

const char* callback_name(CallbackState s) {
  switch (s) {
    case CallbackState::kPending:
      return "pending";
    case CallbackState::kDelivered:
      return "delivered";
    case CallbackState::kFailed:
      return "failed";
  }
  return "pending";
}

nlohmann::ordered_json time_or_null(const std::optional<WallClock::time_point>& t) {
  return t ? nlohmann::ordered_json(iso8601(*t)) : nlohmann::ordered_json(nullptr);
}

}  // namespace

Job::Job(std::string id_, std::string client_, std::string owner_, JobSpec spec_,
         MeshDocument input_, uint64_t input_bytes_, uint64_t input_cost_, bool sync_)
    : id(std::move(id_)),
      client(std::move(client_)),
      owner(std::move(owner_)),
      spec(std::move(spec_)),
      created_at(WallClock::now()),
      created_steady(SteadyClock::now()),
      input_format(input_.format),
      input_bytes(input_bytes_),
      input_faces(input_.triangle_count()),
      input_units(input_.units.size()),
      input_cost(input_cost_),
      sync(sync_),
      shared(false),
      input(std::move(input_)) {}

Job::Job(std::string id_, std::string client_, std::string owner_, JobSpec spec_,
         const Stored& stored)
    : id(std::move(id_)),
      client(std::move(client_)),
      owner(std::move(owner_)),
      spec(std::move(spec_)),
      created_at(stored.created_at),
      created_steady(SteadyClock::now() - std::chrono::duration_cast<SteadyClock::duration>(
                                              WallClock::now() - stored.created_at)),
      input_format(stored.input_format),
      input_bytes(stored.input_bytes),
      input_faces(stored.input_faces),
      input_units(stored.input_units),
      input_cost(0),
      sync(false),
      shared(true) {}

nlohmann::ordered_json to_json(const Job& job) {
  using json = nlohmann::ordered_json;
  std::lock_guard lock(job.mutex);
  const std::string self = "/v1/jobs/" + job.id;
  const WriteOptions& w = job.spec.options.write;
  json j = {
      {"id", job.id},
      {"status", to_string(job.status)},
      {"progress", job.progress},
      {"stage", job.stage},
      {"created_at", iso8601(job.created_at)},
      {"started_at", time_or_null(job.started_at)},
      {"finished_at", time_or_null(job.finished_at)},
      {"expires_at", time_or_null(job.expires_at)},
      {"cancel_requested", job.cancel_requested.load()},
      {"input",
       {{"format", to_string(job.input_format)},
        {"bytes", job.input_bytes},
        {"faces", job.input_faces},
        {"units", job.input_units}}},
      {"options", nonobtuse::to_json(job.spec.options.remesh)},
      {"output",
       {{"format", to_string(w.format)},
        {"draco", w.draco},
        {"draco_bits", w.draco_position_bits},
        {"bytes", job.result        ? json(job.result->size())
                  : job.result_size ? json(*job.result_size)
                                    : json(nullptr)}}},
  };
  if (job.shared) j["attempts"] = job.attempts;
  j["error"] =
      job.error
          ? json{{"code", job.error->code}, {"message", job.error->message}, {"job_id", job.id}}
          : json(nullptr);
  j["report"] = job.report ? *job.report : json(nullptr);
  if (!job.spec.callback_url.empty()) {
    j["callback"] = {{"url", job.spec.callback_url},
                     {"state", callback_name(job.callback_state)},
                     {"attempts", job.callback_attempts}};
  }
  j["links"] = {{"self", self}, {"result", self + "/result"}, {"report", self + "/report"}};
  return j;
}

}  // namespace nonobtuse::server
