// The shared job queue in one Redis (--queue redis://HOST:PORT[/DB]).
//
// A job is a hash (status, progress, owner, options, timings, report, where
// its blobs are) plus one entry on the stream "nonobtuse:queue" read by the
// consumer group "workers". A lease is the entry's idle time in the group's
// pending list: the holder resets it (XCLAIM JUSTID), and once it passes
// --lease-s another replica's XAUTOCLAIM takes the entry. The fencing counter
// is a field of the hash. Each step is one Lua script, so a check and the write
// it guards cannot interleave with another replica's.
#pragma once

#include "jobs/blob_store.h"
#include "jobs/shared_queue.h"
#include "redis_client.h"

#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace nonobtuse::server {

class RedisJobs : public SharedQueue {
 public:
  explicit RedisJobs(Options options);
  ~RedisJobs() override;

  const Options& options() const override { return options_; }
  std::unique_ptr<Session> session() const override;
  bool ping(Session& s) override;

  Admission submit(Session& s, const Job& job, std::string_view upload,
                   const std::string& idempotency_key, const std::string& digest,
                   int quota) override;
  std::shared_ptr<Job> load(Session& s, const std::string& id) override;
  bool refresh(Session& s, Job& job) override;
  std::optional<std::string> result(const Job& job) override;
  Cancel cancel(Session& s, const std::string& id) override;
  void erase(Session& s, const std::string& id) override;
  void set_callback(Session& s, const std::string& id, bool delivered, int attempts) override;
  long long depth(Session& s) override;
  std::map<std::string, long long> active_by_owner(Session& s) override;

  std::optional<Delivery> next(Session& s, std::string& cursor, double block_s) override;
  Start start(Session& s, const Delivery& d) override;
  std::optional<std::string> input(Session& s, const std::string& id) override;
  Renew renew(Session& s, const Lease& lease, double progress, const std::string& stage) override;
  bool finish(Session& s, const Lease& lease, const Finish& outcome) override;
  bool hand_back(Session& s, const Lease& lease) override;
  void sweep() override;

 private:
  std::string put_blob(const std::string& name, std::string_view bytes);
  std::optional<std::string> get_blob(const std::string& ref);
  void remove_blob(const std::string& ref);
  void ensure_group(RedisClient& conn);
  // Runs `fn`; when Redis forgot the group (restarted without its data), creates it and retries.
  template <typename Fn>
  auto with_group(RedisClient& conn, Fn fn) -> decltype(fn());

  const Options options_;
  const RedisUrl url_;
  std::unique_ptr<RedisClient> admin_conn_;  // the housekeeper's sweep
  std::unique_ptr<BlobStore> redis_blobs_, dir_blobs_;
};

}  // namespace nonobtuse::server
