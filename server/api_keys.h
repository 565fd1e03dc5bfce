// API keys of --api-key-file: which key a request carries (its id and role),
// and the key set of a running server, re-read without a restart.
//
// Keys are held as SHA-256 digests and never logged; logs, metrics and job
// records name a key by its id. A job belongs to the key id that created it
// (Job::owner), so rotating a tenant's key under the same id keeps its jobs,
// and a removed id leaves its jobs to operator keys alone.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace nonobtuse::server {

// client: its own jobs. operator: every job, and /metrics. metrics: /metrics only.
enum class KeyRole { kClient, kOperator, kMetrics };
const char* to_string(KeyRole role);

struct ApiKey {
  std::string digest;  // SHA-256 of the key, hex; the key itself is not kept
  std::string id;      // [A-Za-z0-9][A-Za-z0-9._-]{0,63}; default "key-" + 12 hex of the digest
  KeyRole role = KeyRole::kClient;
};

// Limits of a key file, so that a wrong path (a log, a binary) is refused, not held.
constexpr size_t kMaxKeyFileBytes = 1 << 20;
constexpr size_t kMaxKeys = 10'000;
constexpr size_t kMaxKeyBytes = 1024;

struct KeyFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses a key file. One key per line; blank lines and lines starting with '#'
// are skipped; spaces and tabs around a line are trimmed. After the key, separated
// by spaces, optional `id=NAME` (the key id logs, metrics and job ownership use;
// several keys may share one, e.g. the old and the new key of a rotation, and then
// share its jobs and quota) and `role=client|operator|metrics` (default client).
// A key itself cannot contain spaces. Throws KeyFileError naming `origin` and the
// line: no key, a repeated key, an id used with two roles, an unknown field, a bad
// id, or more than kMaxKeys keys.
std::vector<ApiKey> parse_api_keys(std::string_view text, const std::string& origin);
// Reads and parses the file at `path` (at most kMaxKeyFileBytes). Throws KeyFileError.
std::vector<ApiKey> read_api_keys(const std::string& path);

// Who made a request: the id and role of its key. Without API keys the id is
// empty and every request may see every job, as before keys existed.
struct Requester {
  std::string key_id;
  KeyRole role = KeyRole::kClient;
};

// The key set a running server checks requests against. Thread-safe: requests
// authenticate while a reload swaps the set; a key removed by a reload fails
// from the next request on.
class KeyRing {
 public:
  // `path` empty: the server has no keys (enabled() is false).
  KeyRing(std::string path, std::vector<ApiKey> keys);

  bool enabled() const { return !path_.empty(); }
  // The key named by an `Authorization: Bearer KEY` header value, or nullopt.
  std::optional<Requester> authenticate(std::string_view authorization) const;

  struct Reload {
    bool ok = true;     // false: the file could not be used; the keys in use stay
    std::string error;  // why, when !ok
    size_t keys = 0;    // keys in use afterwards
    std::vector<std::string> added_ids, removed_ids;
  };
  // Re-reads the file if `force`, or if it changed (device, inode, size, mtime or
  // ctime) since it was last read; nullopt when it did not. A file that keeps
  // changing while it is read (three tries) is a failed reload, retried by the
  // next call even without `force`.
  std::optional<Reload> reload(bool force);

  std::map<KeyRole, size_t> count_by_role() const;
  // Whether some key in use has this id (a job's owner may have been removed).
  bool has_id(const std::string& id) const;

 private:
  struct Stamp {
    dev_t dev = 0;
    ino_t ino = 0;
    off_t size = -1;
    long mtime_s = 0, mtime_ns = 0, ctime_s = 0, ctime_ns = 0;
    bool operator==(const Stamp&) const = default;
  };
  struct Set {
    std::unordered_map<std::string, Requester> by_digest;
    std::map<KeyRole, size_t> by_role;
    std::set<std::string> ids;
  };
  static std::shared_ptr<const Set> make_set(const std::vector<ApiKey>& keys);
  std::optional<Stamp> stamp() const;

  const std::string path_;
  mutable std::mutex mutex_;
  std::shared_ptr<const Set> set_;   // guarded by mutex_; swapped whole by reload()
  std::mutex reload_mutex_;          // one reload at a time (SIGHUP and the poll)
  std::optional<Stamp> last_stamp_;  // guarded by reload_mutex_; nullopt: missing
};

}  // namespace nonobtuse::server
