// Configuration of nonobtuse-server. Every setting is a flag (--max-upload-bytes N)
// and an environment variable of the same name (NONOBTUSE_MAX_UPLOAD_BYTES=N);
// a flag wins over the environment, which wins over the default.
#pragma once

#include "api_keys.h"

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace nonobtuse::server {

struct Config {
  std::string host = "127.0.0.1";  // address to listen on
  int port = 8080;                 // 0 = any free port (printed in the "listening" log line)
  int workers = 0;                 // remeshing threads; 0 = one per core
  int threads_per_job = 0;         // data-parallel threads of one job; 0 = cores / workers (≥ 1)
  int http_threads = 64;           // connections served at once (sync requests hold one each)
  int queue_size = 64;             // jobs waiting for a worker; full -> 503 queue_full
  uint64_t max_upload_bytes = 256ull << 20;  // request body limit -> 413 payload_too_large
  uint64_t max_triangles = 10'000'000;       // declared triangles of an upload -> 413 too_large
  uint64_t sync_max_triangles = 200'000;     // POST /v1/remesh limit -> 413 too_large_for_sync
  double job_time_limit_s = 600;           // wall clock per job, from start -> time_limit_exceeded
  double result_ttl_s = 3600;              // finished jobs are forgotten after this
  uint64_t max_stored_bytes = 2ull << 30;  // inputs waiting + results kept; oldest results go first
  int max_jobs_per_client = 0;  // queued+running jobs per API key id (or address); 0 = no quota
  double drain_grace_s = 60;    // on SIGTERM: time to finish queued and running jobs
  double read_timeout_s = 30;   // a client sending nothing this long is dropped
  std::string api_key_file;     // one key per line; set = every /v1 route needs a Bearer key
  double api_key_poll_s = 1;    // how often the key file is checked for changes; 0 = SIGHUP only
  bool metrics_auth = false;    // GET /metrics needs a key with role metrics or operator
  std::string metrics_listen;   // HOST:PORT serving /metrics instead of the API's address
  int metrics_key_ids = 100;    // key ids with their own per-key series; later ids share one
  std::vector<std::string> cors_origins;         // allowed Origins ("*" = any); empty = no CORS
  std::vector<std::string> webhook_allow_hosts;  // host or host:port that callback URLs may name
  double webhook_timeout_s = 5;                  // per delivery attempt
  int webhook_attempts = 3;                      // delivery attempts (1 s, 2 s backoff)
  bool log_requests = true;                      // one JSON line per request on stdout
  // "embedded" (in-process) or redis://HOST:PORT[/DB]: replicas sharing one Redis.
  std::string queue = "embedded";
  double lease_s = 30;   // redis: a worker's hold on a job, renewed every lease/3
  int max_attempts = 3;  // redis: starts of one job before it fails (attempts_exhausted)
  std::string blob_dir;  // redis: shared directory for blobs above max_blob_bytes
  uint64_t max_blob_bytes = 64ull << 20;
  bool enable_test_hooks = false;  // tests only: honour X-Nonobtuse-Test-* request headers

  std::vector<ApiKey> api_keys;  // read from api_key_file by load_config
};

// A listen address HOST:PORT ([HOST]:PORT for IPv6); port 0 = any free port.
struct ListenAddress {
  std::string host;
  int port = 0;
};

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses argv and `env` (NAME=value). Returns nullopt-like `help` = true when
// --help was given. Throws ConfigError naming the flag or variable at fault.
struct ParsedConfig {
  Config config;
  bool help = false;
};
ParsedConfig load_config(int argc, const char* const* argv,
                         const std::map<std::string, std::string>& env);

// Parses --metrics-listen. Throws ConfigError.
ListenAddress parse_listen_address(const std::string& text);

// The environment of this process, NONOBTUSE_* variables only.
std::map<std::string, std::string> nonobtuse_environment();

// `--help` text: every flag, its variable and its default.
std::string help_text();

}  // namespace nonobtuse::server
