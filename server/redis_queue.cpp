#include "redis_queue.h"

#include "upload.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>

namespace nonobtuse::server {

namespace {

using json = nlohmann::ordered_json;

const std::string kStream = "nonobtuse:queue";
const std::string kGroup = "workers";

std::string job_key(const std::string& id) {
  return "nonobtuse:job:" + id;
}

std::string idem_key(const std::string& client, const std::string& key) {
  Sha256 h;
  h.update(client);
  h.update(std::string_view("\n", 1));
  h.update(key);
  return "nonobtuse:idem:" + h.hex_digest();
}

std::string active_key(const std::string& client) {
  return "nonobtuse:active:" + client;
}

long long now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(WallClock::now().time_since_epoch())
      .count();
}

WallClock::time_point from_ms(long long ms) {
  return WallClock::time_point(
      std::chrono::duration_cast<WallClock::duration>(std::chrono::milliseconds(ms)));
}

std::string seconds(double s) {
  return std::to_string(std::max<long long>(1, std::llround(std::ceil(s))));
}

// The options as parse_job_options_json reads them back, so that a job
// decodes the same on every replica whichever form (query or JSON) it came in.
std::string spec_text(const JobSpec& spec) {
  const RemeshOptions& r = spec.options.remesh;
  const WriteOptions& w = spec.options.write;
  json j = {{"method", to_string(r.method)},
            {"min_angle_deg", r.angles.min_angle_deg},
            {"max_angle_deg", r.angles.max_angle_deg},
            {"feature_angle_deg", r.feature_angle_deg},
            {"keep_size", r.keep_size},
            {"time_budget_s", r.time_budget_s},
            {"format", to_string(w.format)},
            {"draco", w.draco},
            {"draco_bits", w.draco_position_bits},
            {"measure_distance", spec.options.measure_distance},
            {"repair", spec.options.repair}};
  if (r.target_faces > 0) j["target_faces"] = r.target_faces;
  if (r.target_edge_length > 0) j["target_edge_length"] = r.target_edge_length;
  if (!spec.callback_url.empty()) j["callback_url"] = spec.callback_url;
  return j.dump();
}

std::optional<JobStatus> parse_status(const std::string& s) {
  for (JobStatus st : {JobStatus::kQueued, JobStatus::kRunning, JobStatus::kSucceeded,
                       JobStatus::kFailed, JobStatus::kCancelled})
    if (s == to_string(st)) return st;
  return std::nullopt;
}

using Fields = std::map<std::string, std::string>;

Fields to_fields(const RedisReply& r) {
  Fields f;
  for (size_t i = 0; i + 1 < r.elements.size(); i += 2)
    f[r.elements[i].str] = r.elements[i + 1].str;
  return f;
}

long long num(const Fields& f, const std::string& name, long long fallback = 0) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.empty()) return fallback;
  RedisReply r;
  r.type = RedisReply::Type::kString;
  r.str = it->second;
  return r.as_int();
}

std::string str(const Fields& f, const std::string& name) {
  const auto it = f.find(name);
  return it == f.end() ? std::string() : it->second;
}

// ---- Lua: each a check and the writes it guards, atomic on the Redis side.

// KEYS: job, stream, active set, idempotency key. ARGV: id, capacity, quota,
// digest, group, use idempotency, then the job's field/value pairs.
const char* const kSubmit = R"lua(
if ARGV[6] == '1' then
  local prev = redis.call('HMGET', KEYS[4], 'digest', 'job')
  if prev[2] and redis.call('EXISTS', 'nonobtuse:job:' .. prev[2]) == 1 then
    if prev[1] ~= ARGV[4] then return {'conflict', prev[2]} end
    return {'replay', prev[2]}
  end
end
local quota = tonumber(ARGV[3])
if quota > 0 and redis.call('SCARD', KEYS[3]) >= quota then return {'quota', ''} end
local waiting = redis.call('XLEN', KEYS[2]) - redis.call('XPENDING', KEYS[2], ARGV[5])[1]
if waiting >= tonumber(ARGV[2]) then return {'full', ''} end
redis.call('HSET', KEYS[1], unpack(ARGV, 7))
redis.call('SADD', KEYS[3], ARGV[1])
if ARGV[6] == '1' then
  redis.call('HSET', KEYS[4], 'digest', ARGV[4], 'job', ARGV[1])
  redis.call('HSET', KEYS[1], 'idem', KEYS[4])
end
redis.call('XADD', KEYS[2], '*', 'job', ARGV[1])
return {'ok', ARGV[1]}
)lua";

// KEYS: job, stream. ARGV: group, entry id, consumer, max attempts, now (ms).
const char* const kStart = R"lua(
local st = redis.call('HGET', KEYS[1], 'status')
if (not st) or (st ~= 'queued' and st ~= 'running') then
  redis.call('XACK', KEYS[2], ARGV[1], ARGV[2])
  redis.call('XDEL', KEYS[2], ARGV[2])
  if not st then return {'gone', 0, 0} end
  return {'done', 0, 0}
end
local fence = redis.call('HINCRBY', KEYS[1], 'fence', 1)
if redis.call('HGET', KEYS[1], 'cancel') == '1' then return {'cancel', fence, 0} end
local attempts = redis.call('HINCRBY', KEYS[1], 'attempts', 1)
if attempts > tonumber(ARGV[4]) then
  redis.call('HINCRBY', KEYS[1], 'attempts', -1)
  return {'exhausted', fence, attempts - 1}
end
redis.call('HSET', KEYS[1], 'status', 'running', 'worker', ARGV[3], 'started_ms', ARGV[5],
           'stage', 'read', 'progress', '0', 'entry', ARGV[2])
return {'run', fence, attempts}
)lua";

// KEYS: job, stream. ARGV: group, consumer, entry id, fence, progress, stage.
const char* const kRenew = R"lua(
if redis.call('HGET', KEYS[1], 'fence') ~= ARGV[4] then return 'lost' end
redis.call('XCLAIM', KEYS[2], ARGV[1], ARGV[2], 0, ARGV[3], 'JUSTID')
redis.call('HSET', KEYS[1], 'progress', ARGV[5], 'stage', ARGV[6])
if redis.call('HGET', KEYS[1], 'cancel') == '1' then return 'cancel' end
return 'held'
)lua";

// What a job that ends gives back, for the scripts that end one: its client's active slot, and
// its idempotency key, which now lives as long as the job.
const std::string kRelease = R"lua(
local function release(job, id, ttl)
  local client = redis.call('HGET', job, 'client')
  if client then redis.call('SREM', 'nonobtuse:active:' .. client, id) end
  local idem = redis.call('HGET', job, 'idem')
  if idem then redis.call('EXPIRE', idem, ttl) end
end
)lua";

// KEYS: job, stream. ARGV: group, entry id, fence, ttl (s), id, then field/value pairs.
const std::string kFinish = kRelease + R"lua(
if redis.call('HGET', KEYS[1], 'fence') ~= ARGV[3] then return 'stale' end
redis.call('HSET', KEYS[1], unpack(ARGV, 6))
redis.call('EXPIRE', KEYS[1], ARGV[4])
redis.call('XACK', KEYS[2], ARGV[1], ARGV[2])
redis.call('XDEL', KEYS[2], ARGV[2])
release(KEYS[1], ARGV[5], ARGV[4])
return 'ok'
)lua";

// KEYS: job. ARGV: now (ms), ttl (s), id, expiry (ms).
const std::string kCancel = kRelease + R"lua(
local st = redis.call('HGET', KEYS[1], 'status')
if not st then return 'gone' end
if st == 'queued' then
  redis.call('HSET', KEYS[1], 'status', 'cancelled', 'stage', 'cancelled', 'finished_ms', ARGV[1],
             'expires_ms', ARGV[4], 'error_code', 'cancelled', 'error_message',
             'cancelled by request', 'cancel', '1')
  redis.call('EXPIRE', KEYS[1], ARGV[2])
  release(KEYS[1], ARGV[3], ARGV[2])
  return 'cancelled'
end
if st == 'running' then
  redis.call('HSET', KEYS[1], 'cancel', '1')
  return 'stopping'
end
return 'finished'
)lua";

// KEYS: job, stream. ARGV: group, entry id, fence, id.
const char* const kHandBack = R"lua(
if redis.call('HGET', KEYS[1], 'fence') ~= ARGV[3] then return 'stale' end
redis.call('HINCRBY', KEYS[1], 'attempts', -1)
redis.call('HSET', KEYS[1], 'status', 'queued', 'stage', 'queued', 'progress', '0')
redis.call('HDEL', KEYS[1], 'worker', 'started_ms')
redis.call('XACK', KEYS[2], ARGV[1], ARGV[2])
redis.call('XDEL', KEYS[2], ARGV[2])
redis.call('XADD', KEYS[2], '*', 'job', ARGV[4])
return 'ok'
)lua";

std::vector<std::string> eval(const char* script, std::vector<std::string> keys,
                              std::vector<std::string> args) {
  std::vector<std::string> cmd = {"EVAL", script, std::to_string(keys.size())};
  for (auto& k : keys) cmd.push_back(std::move(k));
  for (auto& a : args) cmd.push_back(std::move(a));
  return cmd;
}

// Blobs as plain Redis strings with an expiry. References are "redis:NAME".
// A few connections of their own, with a long timeout: a 256 MiB upload must
// neither time out nor hold up the small commands of the queue, nor every
// other blob on this replica.
class RedisBlobStore : public BlobStore {
 public:
  explicit RedisBlobStore(const RedisUrl& url) {
    for (auto& c : conns_) c = std::make_unique<RedisClient>(url, 60.0);
  }
  std::string put(const std::string& name, std::string_view bytes, double ttl_s) override {
    const auto ms = static_cast<long long>(std::max(1.0, ttl_s * 1000));
    conn().command({"SET", "nonobtuse:blob:" + name, std::string(bytes), "PX", std::to_string(ms)});
    return "redis:" + name;
  }
  std::optional<std::string> get(const std::string& ref) override {
    RedisReply r = conn().command({"GET", "nonobtuse:blob:" + ref.substr(6)});
    if (r.is_nil()) return std::nullopt;
    return std::move(r.str);
  }
  void remove(const std::string& ref) override {
    conn().command({"DEL", "nonobtuse:blob:" + ref.substr(6)});
  }
  bool owns(const std::string& ref) const override { return ref.rfind("redis:", 0) == 0; }

 private:
  RedisClient& conn() { return *conns_[next_++ % conns_.size()]; }
  std::array<std::unique_ptr<RedisClient>, 4> conns_;
  std::atomic<size_t> next_{0};
};

struct RedisSession : SharedQueue::Session {
  explicit RedisSession(const RedisUrl& url) : client(url, 5.0) {}
  RedisClient client;
};

RedisClient& client_of(SharedQueue::Session& s) {
  return static_cast<RedisSession&>(s).client;
}

}  // namespace

std::unique_ptr<SharedQueue> make_shared_queue(SharedQueue::Options options) {
  if (options.url.rfind("redis://", 0) == 0) return std::make_unique<RedisJobs>(std::move(options));
  throw std::invalid_argument("no shared queue for '" + options.url + "' (redis://HOST:PORT[/DB])");
}

RedisJobs::RedisJobs(Options options)
    : options_(std::move(options)),
      url_(parse_redis_url(options_.url)),
      admin_conn_(std::make_unique<RedisClient>(url_, 5.0)) {
  redis_blobs_ = std::make_unique<RedisBlobStore>(url_);
  if (!options_.blob_dir.empty())
    dir_blobs_ = std::make_unique<DirBlobStore>(options_.blob_dir, options_.ttl_s);
}

RedisJobs::~RedisJobs() = default;

std::unique_ptr<SharedQueue::Session> RedisJobs::session() const {
  return std::make_unique<RedisSession>(url_);
}

bool RedisJobs::ping(Session& s) {
  return client_of(s).ping();
}

void RedisJobs::ensure_group(RedisClient& conn) {
  try {
    conn.command({"XGROUP", "CREATE", kStream, kGroup, "0", "MKSTREAM"});
  } catch (const RedisError& e) {
    if (e.unreachable || std::string(e.what()).find("BUSYGROUP") == std::string::npos) throw;
  }
}

template <typename Fn>
auto RedisJobs::with_group(RedisClient& conn, Fn fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const RedisError& e) {
    if (e.unreachable || std::string(e.what()).find("NOGROUP") == std::string::npos) throw;
  }
  ensure_group(conn);
  return fn();
}

std::string RedisJobs::put_blob(const std::string& name, std::string_view bytes) {
  if (dir_blobs_ && bytes.size() > options_.max_blob_bytes)
    return dir_blobs_->put(name, bytes, options_.ttl_s);
  return redis_blobs_->put(name, bytes, options_.ttl_s);
}

std::optional<std::string> RedisJobs::get_blob(const std::string& ref) {
  if (ref.empty()) return std::nullopt;
  if (redis_blobs_->owns(ref)) return redis_blobs_->get(ref);
  if (dir_blobs_ && dir_blobs_->owns(ref)) return dir_blobs_->get(ref);
  return std::nullopt;
}

void RedisJobs::remove_blob(const std::string& ref) {
  if (ref.empty()) return;
  if (redis_blobs_->owns(ref)) redis_blobs_->remove(ref);
  if (dir_blobs_ && dir_blobs_->owns(ref)) dir_blobs_->remove(ref);
}

void RedisJobs::sweep() {
  if (dir_blobs_) dir_blobs_->sweep();
  // Replicas that died (kill -9, lost hosts) stay in the group as consumers forever
  // unless someone removes them; only those with nothing pending, inside the script,
  // since deleting a consumer drops its pending entries.
  const char* const script = R"lua(
local n = 0
for _, c in ipairs(redis.call('XINFO', 'CONSUMERS', KEYS[1], ARGV[1])) do
  local f = {}
  for i = 1, #c, 2 do f[c[i]] = c[i + 1] end
  if f['pending'] == 0 and f['idle'] > tonumber(ARGV[2]) and f['name'] ~= ARGV[3] then
    redis.call('XGROUP', 'DELCONSUMER', KEYS[1], ARGV[1], f['name'])
    n = n + 1
  end
end
return n
)lua";
  const auto idle_ms = static_cast<long long>(std::max(10 * options_.lease_s, 1.0) * 1000);
  try {
    with_group(*admin_conn_, [&] {
      return admin_conn_->command(
          eval(script, {kStream}, {kGroup, std::to_string(idle_ms), options_.consumer}));
    });
  } catch (const RedisError&) {
    // The next sweep tries again.
  }
}

RedisJobs::Admission RedisJobs::submit(Session& s, const Job& job, std::string_view upload,
                                       const std::string& idempotency_key,
                                       const std::string& digest, int quota) {
  RedisClient& conn = client_of(s);
  const std::string input_ref = put_blob(job.id + ".input", upload);
  const bool idem = !idempotency_key.empty();
  std::vector<std::string> args = {job.id,
                                   std::to_string(options_.capacity),
                                   std::to_string(quota),
                                   digest,
                                   kGroup,
                                   idem ? "1" : "0",
                                   "id",
                                   job.id,
                                   "client",
                                   job.client,
                                   "owner",
                                   job.owner,
                                   "spec",
                                   spec_text(job.spec),
                                   "test_delay_ms",
                                   std::to_string(job.spec.test.delay_ms),
                                   "test_fail",
                                   job.spec.test.fail ? "1" : "0",
                                   "created_ms",
                                   std::to_string(now_ms()),
                                   "input_format",
                                   std::to_string(static_cast<int>(job.input_format)),
                                   "input_bytes",
                                   std::to_string(job.input_bytes),
                                   "input_faces",
                                   std::to_string(job.input_faces),
                                   "input_units",
                                   std::to_string(job.input_units),
                                   "input_ref",
                                   input_ref,
                                   "status",
                                   "queued",
                                   "stage",
                                   "queued",
                                   "progress",
                                   "0",
                                   "attempts",
                                   "0",
                                   "fence",
                                   "0"};
  RedisReply r;
  try {
    r = with_group(conn, [&] {
      return conn.command(eval(kSubmit,
                               {job_key(job.id), kStream, active_key(job.client),
                                idem ? idem_key(job.client, idempotency_key) : "nonobtuse:idem:-"},
                               args));
    });
  } catch (...) {
    try {
      remove_blob(input_ref);
    } catch (...) {
    }
    throw;
  }
  const std::string outcome = r.elements.at(0).str;
  Admission a;
  a.job_id = r.elements.at(1).str;
  if (outcome == "ok") return a;
  remove_blob(input_ref);
  a.outcome = outcome == "replay"     ? Admit::kReplayed
              : outcome == "conflict" ? Admit::kConflict
              : outcome == "quota"    ? Admit::kQuota
                                      : Admit::kFull;
  return a;
}

std::shared_ptr<Job> RedisJobs::load(Session& s, const std::string& id) {
  RedisClient& conn = client_of(s);
  const Fields f = to_fields(conn.command({"HGETALL", job_key(id)}));
  if (f.empty() || str(f, "id") != id) return nullptr;
  JobSpec spec = parse_job_options_json(str(f, "spec"));
  spec.test.delay_ms = static_cast<int>(num(f, "test_delay_ms"));
  spec.test.fail = str(f, "test_fail") == "1";
  Job::Stored stored;
  stored.created_at = from_ms(num(f, "created_ms"));
  stored.input_format = static_cast<MeshFormat>(num(f, "input_format"));
  stored.input_bytes = static_cast<uint64_t>(num(f, "input_bytes"));
  stored.input_faces = static_cast<uint64_t>(num(f, "input_faces"));
  stored.input_units = static_cast<size_t>(num(f, "input_units"));
  auto job = std::make_shared<Job>(id, str(f, "client"), str(f, "owner"), std::move(spec), stored);
  std::lock_guard lock(job->mutex);
  job->status = parse_status(str(f, "status")).value_or(JobStatus::kQueued);
  job->progress = std::stod(str(f, "progress").empty() ? "0" : str(f, "progress"));
  job->stage = str(f, "stage");
  auto time = [&](const char* name) -> std::optional<WallClock::time_point> {
    if (str(f, name).empty()) return std::nullopt;
    return from_ms(num(f, name));
  };
  job->started_at = time("started_ms");
  job->finished_at = time("finished_ms");
  job->expires_at = time("expires_ms");
  if (!str(f, "error_code").empty())
    job->error = JobError{str(f, "error_code"), str(f, "error_message")};
  else
    job->error.reset();
  if (const std::string report = str(f, "report"); !report.empty()) {
    job->report_text = std::make_shared<const std::string>(report);
    job->report = std::make_shared<const json>(json::parse(report));
  }
  job->result_ref = str(f, "result_ref");
  if (!str(f, "result_bytes").empty())
    job->result_size = static_cast<uint64_t>(num(f, "result_bytes"));
  job->attempts = static_cast<int>(num(f, "attempts"));
  job->cancel_requested = str(f, "cancel") == "1";
  if (!str(f, "callback_state").empty()) {
    const std::string cs = str(f, "callback_state");
    job->callback_state = cs == "delivered" ? CallbackState::kDelivered : CallbackState::kFailed;
    job->callback_attempts = static_cast<int>(num(f, "callback_attempts"));
  }
  return job;
}

bool RedisJobs::refresh(Session& s, Job& job) {
  const auto fresh = load(s, job.id);
  if (!fresh) return false;
  std::scoped_lock lock(job.mutex, fresh->mutex);
  job.status = fresh->status;
  job.progress = fresh->progress;
  job.stage = fresh->stage;
  job.started_at = fresh->started_at;
  job.finished_at = fresh->finished_at;
  job.expires_at = fresh->expires_at;
  job.error = fresh->error;
  job.report = fresh->report;
  job.report_text = fresh->report_text;
  job.result_ref = fresh->result_ref;
  job.result_size = fresh->result_size;
  job.attempts = fresh->attempts;
  job.cancel_requested = fresh->cancel_requested.load();
  job.callback_state = fresh->callback_state;
  job.callback_attempts = fresh->callback_attempts;
  return true;
}

std::optional<std::string> RedisJobs::result(const Job& job) {
  std::string ref;
  {
    std::lock_guard lock(job.mutex);
    ref = job.result_ref;
  }
  return get_blob(ref);
}

RedisJobs::Cancel RedisJobs::cancel(Session& s, const std::string& id) {
  RedisClient& conn = client_of(s);
  const long long now = now_ms();
  const auto expires = now + static_cast<long long>(options_.ttl_s * 1000);
  const std::string r = conn.command(eval(kCancel.c_str(), {job_key(id)},
                                          {std::to_string(now), seconds(options_.ttl_s), id,
                                           std::to_string(expires)}))
                            .str;
  if (r == "cancelled") {
    remove_blob(conn.command({"HGET", job_key(id), "input_ref"}).str);
    return Cancel::kCancelled;
  }
  return r == "stopping" ? Cancel::kStopping : r == "finished" ? Cancel::kFinished : Cancel::kGone;
}

void RedisJobs::erase(Session& s, const std::string& id) {
  RedisClient& conn = client_of(s);
  const RedisReply r = conn.command({"HMGET", job_key(id), "input_ref", "result_ref", "idem"});
  conn.command({"DEL", job_key(id)});
  if (r.elements.size() == 3) {
    remove_blob(r.elements[0].str);
    remove_blob(r.elements[1].str);
    if (!r.elements[2].str.empty()) conn.command({"DEL", r.elements[2].str});
  }
}

void RedisJobs::set_callback(Session& s, const std::string& id, bool delivered, int attempts) {
  RedisClient& conn = client_of(s);
  // Only a job that still exists: HSET alone would bring a deleted one back as a stub.
  const char* const script = R"lua(
if redis.call('EXISTS', KEYS[1]) == 1 then
  redis.call('HSET', KEYS[1], 'callback_state', ARGV[1], 'callback_attempts', ARGV[2])
end
return 1
)lua";
  conn.command(
      eval(script, {job_key(id)}, {delivered ? "delivered" : "failed", std::to_string(attempts)}));
}

long long RedisJobs::depth(Session& s) {
  RedisClient& conn = client_of(s);
  return with_group(conn, [&] {
    const long long len = conn.command({"XLEN", kStream}).as_int();
    const RedisReply p = conn.command({"XPENDING", kStream, kGroup});
    const long long pending = p.elements.empty() ? 0 : p.elements[0].as_int();
    return std::max(0LL, len - pending);
  });
}

std::map<std::string, long long> RedisJobs::active_by_owner(Session& s) {
  RedisClient& conn = client_of(s);
  std::map<std::string, long long> out;
  const std::string prefix = "nonobtuse:active:key:";
  std::string cursor = "0";
  // Bounded: one set per key id that has active jobs, and --metrics-key-ids caps the labels.
  for (int i = 0; i < 1000; ++i) {
    const RedisReply r = conn.command({"SCAN", cursor, "MATCH", prefix + "*", "COUNT", "200"});
    cursor = r.elements.at(0).str;
    for (const RedisReply& key : r.elements.at(1).elements) {
      const long long n = conn.command({"SCARD", key.str}).as_int();
      if (n > 0) out[key.str.substr(prefix.size())] += n;
    }
    if (cursor == "0") break;
  }
  return out;
}

std::optional<RedisJobs::Delivery> RedisJobs::next(Session& s, std::string& cursor,
                                                   double block_s) {
  RedisClient& conn = client_of(s);
  auto entry_of = [](const RedisReply& e, bool reclaimed) -> std::optional<Delivery> {
    if (e.type != RedisReply::Type::kArray || e.elements.size() != 2) return std::nullopt;
    const Fields f = to_fields(e.elements[1]);
    return Delivery{e.elements[0].str, str(f, "job"), reclaimed};
  };
  return with_group(conn, [&]() -> std::optional<Delivery> {
    const auto lease_ms = static_cast<long long>(options_.lease_s * 1000);
    const RedisReply claimed = conn.command({"XAUTOCLAIM", kStream, kGroup, options_.consumer,
                                             std::to_string(lease_ms), cursor, "COUNT", "1"});
    if (claimed.elements.size() >= 2) {
      cursor = claimed.elements[0].str;
      for (const RedisReply& e : claimed.elements[1].elements)
        if (auto d = entry_of(e, true)) return d;
    }
    const auto block_ms = static_cast<long long>(block_s * 1000);
    const RedisReply r =
        conn.command({"XREADGROUP", "GROUP", kGroup, options_.consumer, "COUNT", "1", "BLOCK",
                      std::to_string(block_ms), "STREAMS", kStream, ">"},
                     block_s + 5);
    if (r.is_nil() || r.elements.empty()) return std::nullopt;
    const RedisReply& entries = r.elements[0].elements.at(1);
    for (const RedisReply& e : entries.elements)
      if (auto d = entry_of(e, false)) return d;
    return std::nullopt;
  });
}

RedisJobs::Start RedisJobs::start(Session& s, const Delivery& d) {
  RedisClient& conn = client_of(s);
  const RedisReply r =
      conn.command(eval(kStart, {job_key(d.job_id), kStream},
                        {kGroup, d.entry_id, options_.consumer,
                         std::to_string(options_.max_attempts), std::to_string(now_ms())}));
  Start out;
  const std::string kind = r.elements.at(0).str;
  out.kind = kind == "run"         ? StartKind::kRun
             : kind == "done"      ? StartKind::kDone
             : kind == "cancel"    ? StartKind::kCancel
             : kind == "exhausted" ? StartKind::kExhausted
                                   : StartKind::kGone;
  out.lease = {d.entry_id, d.job_id, r.elements.at(1).as_int()};
  out.attempts = static_cast<int>(r.elements.at(2).as_int());
  return out;
}

std::optional<std::string> RedisJobs::input(Session& s, const std::string& id) {
  RedisClient& conn = client_of(s);
  return get_blob(conn.command({"HGET", job_key(id), "input_ref"}).str);
}

RedisJobs::Renew RedisJobs::renew(Session& s, const Lease& lease, double progress,
                                  const std::string& stage) {
  RedisClient& conn = client_of(s);
  const std::string r =
      conn.command(eval(kRenew, {job_key(lease.job_id), kStream},
                        {kGroup, options_.consumer, lease.entry_id, std::to_string(lease.fence),
                         json(progress).dump(), stage}))
          .str;
  return r == "held" ? Renew::kHeld : r == "cancel" ? Renew::kCancel : Renew::kLost;
}

bool RedisJobs::finish(Session& s, const Lease& lease, const Finish& o) {
  RedisClient& conn = client_of(s);
  // Named by the fence: a stale worker's upload never replaces the successor's blob.
  std::string result_ref;
  if (o.result)
    result_ref = put_blob(lease.job_id + ".result." + std::to_string(lease.fence), *o.result);
  const long long now = now_ms();
  std::vector<std::string> args = {
      kGroup,
      lease.entry_id,
      std::to_string(lease.fence),
      seconds(options_.ttl_s),
      lease.job_id,
      "status",
      to_string(o.status),
      "stage",
      o.status == JobStatus::kSucceeded ? "done" : to_string(o.status),
      "finished_ms",
      std::to_string(now),
      "expires_ms",
      std::to_string(now + static_cast<long long>(options_.ttl_s * 1000)),
      "error_code",
      o.error ? o.error->code : "",
      "error_message",
      o.error ? o.error->message : "",
      "report",
      o.report_text ? *o.report_text : "",
      "result_ref",
      result_ref,
      "result_bytes",
      o.result ? std::to_string(o.result->size()) : ""};
  if (o.status == JobStatus::kSucceeded) {
    args.push_back("progress");
    args.push_back("1");
  }
  // Should this throw, the blob is left to its TTL: whether the write landed is unknown.
  const std::string r =
      conn.command(eval(kFinish.c_str(), {job_key(lease.job_id), kStream}, std::move(args))).str;
  if (r != "ok") {
    if (!result_ref.empty()) remove_blob(result_ref);
    return false;
  }
  try {
    remove_blob(conn.command({"HGET", job_key(lease.job_id), "input_ref"}).str);
  } catch (const RedisError&) {
  }
  return true;
}

bool RedisJobs::hand_back(Session& s, const Lease& lease) {
  RedisClient& conn = client_of(s);
  return conn.command(eval(kHandBack, {job_key(lease.job_id), kStream},
                           {kGroup, lease.entry_id, std::to_string(lease.fence), lease.job_id}))
             .str == "ok";
}

}  // namespace nonobtuse::server
