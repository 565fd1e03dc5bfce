#include "config.h"

#include "redis_client.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <thread>

extern char** environ;

namespace nonobtuse::server {

namespace {

struct Setting {
  const char* flag;  // without the leading dashes
  const char* help;
  bool is_switch;  // a flag without a value (--enable-test-hooks); env takes true/false
  std::function<std::string(const Config&)> show;
  std::function<void(Config&, const std::string&)> set;
};

std::string env_name(const std::string& flag) {
  std::string name = "NONOBTUSE_";
  for (char c : flag) name += c == '-' ? '_' : static_cast<char>(std::toupper(c));
  return name;
}

template <typename T>
T parse_number(const std::string& what, const std::string& text, T min, T max) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size())
    throw ConfigError(what + ": '" + text + "' is not a number");
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) throw ConfigError(what + ": '" + text + "' is not finite");
  }
  if (v < min || v > max) {
    std::ostringstream s;
    s << what << ": " << text << " is outside [" << min << ", " << max << "]";
    throw ConfigError(s.str());
  }
  return v;
}

bool parse_bool(const std::string& what, const std::string& text) {
  if (text == "1" || text == "true" || text == "yes" || text == "on") return true;
  if (text == "0" || text == "false" || text == "no" || text == "off") return false;
  throw ConfigError(what + ": '" + text + "' is not true or false");
}

std::vector<std::string> parse_list(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    const auto e = item.find_last_not_of(" \t");
    out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::string show_double(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// One table drives parsing, the environment names and --help, so they cannot drift apart.
const std::vector<Setting>& settings() {
  using C = Config;
  using S = std::string;
  constexpr uint64_t kU64 = std::numeric_limits<uint64_t>::max();
  static const std::vector<Setting> table = {
      {"host", "address to listen on", false, [](const C& c) { return c.host; },
       [](C& c, const S& v) { c.host = v; }},
      {"port", "TCP port; 0 = any free port", false,
       [](const C& c) { return std::to_string(c.port); },
       [](C& c, const S& v) { c.port = parse_number<int>("port", v, 0, 65535); }},
      {"workers", "remeshing worker threads; 0 = one per core", false,
       [](const C& c) { return std::to_string(c.workers); },
       [](C& c, const S& v) { c.workers = parse_number<int>("workers", v, 0, 1024); }},
      {"threads-per-job",
       "threads one job's data-parallel stages use; 0 = cores / workers, so that workers x "
       "threads stay within the cores (results are the same for any count)",
       false, [](const C& c) { return std::to_string(c.threads_per_job); },
       [](C& c, const S& v) {
         c.threads_per_job = parse_number<int>("threads-per-job", v, 0, 1024);
       }},
      {"http-threads", "HTTP connections served at once", false,
       [](const C& c) { return std::to_string(c.http_threads); },
       [](C& c, const S& v) { c.http_threads = parse_number<int>("http-threads", v, 2, 4096); }},
      {"queue-size", "jobs waiting for a worker before 503 queue_full", false,
       [](const C& c) { return std::to_string(c.queue_size); },
       [](C& c, const S& v) { c.queue_size = parse_number<int>("queue-size", v, 1, 1 << 20); }},
      {"max-upload-bytes", "largest request body (413 payload_too_large)", false,
       [](const C& c) { return std::to_string(c.max_upload_bytes); },
       [](C& c, const S& v) {
         c.max_upload_bytes = parse_number<uint64_t>("max-upload-bytes", v, 1, kU64);
       }},
      {"max-triangles", "most triangles an upload may declare (413 too_large)", false,
       [](const C& c) { return std::to_string(c.max_triangles); },
       [](C& c, const S& v) {
         c.max_triangles = parse_number<uint64_t>("max-triangles", v, 1, kU64);
       }},
      {"sync-max-triangles", "most triangles for POST /v1/remesh (413 too_large_for_sync)", false,
       [](const C& c) { return std::to_string(c.sync_max_triangles); },
       [](C& c, const S& v) {
         c.sync_max_triangles = parse_number<uint64_t>("sync-max-triangles", v, 1, kU64);
       }},
      {"job-time-limit-s", "wall-clock seconds a job may run (time_limit_exceeded)", false,
       [](const C& c) { return show_double(c.job_time_limit_s); },
       [](C& c, const S& v) {
         c.job_time_limit_s = parse_number<double>("job-time-limit-s", v, 0.001, 1e7);
       }},
      {"result-ttl-s", "seconds a finished job and its result are kept", false,
       [](const C& c) { return show_double(c.result_ttl_s); },
       [](C& c, const S& v) {
         c.result_ttl_s = parse_number<double>("result-ttl-s", v, 0.001, 1e9);
       }},
      {"max-stored-bytes", "cap on queued inputs + stored results (oldest results evicted)", false,
       [](const C& c) { return std::to_string(c.max_stored_bytes); },
       [](C& c, const S& v) {
         c.max_stored_bytes = parse_number<uint64_t>("max-stored-bytes", v, 1, kU64);
       }},
      {"max-jobs-per-client", "active jobs per API key or address (429); 0 = no quota", false,
       [](const C& c) { return std::to_string(c.max_jobs_per_client); },
       [](C& c, const S& v) {
         c.max_jobs_per_client = parse_number<int>("max-jobs-per-client", v, 0, 1 << 20);
       }},
      {"drain-grace-s", "on SIGTERM, seconds to finish queued and running jobs", false,
       [](const C& c) { return show_double(c.drain_grace_s); },
       [](C& c, const S& v) {
         c.drain_grace_s = parse_number<double>("drain-grace-s", v, 0, 1e6);
       }},
      {"read-timeout-s", "drop a client that sends nothing for this long", false,
       [](const C& c) { return show_double(c.read_timeout_s); },
       [](C& c, const S& v) {
         c.read_timeout_s = parse_number<double>("read-timeout-s", v, 0.01, 3600);
       }},
      {"api-key-file", "file of API keys (below); then /v1 needs Authorization: Bearer KEY", false,
       [](const C& c) { return c.api_key_file; }, [](C& c, const S& v) { c.api_key_file = v; }},
      {"api-key-poll-s", "seconds between checks of the key file for changes; 0 = SIGHUP only",
       false, [](const C& c) { return show_double(c.api_key_poll_s); },
       [](C& c, const S& v) {
         c.api_key_poll_s = parse_number<double>("api-key-poll-s", v, 0, 3600);
       }},
      {"metrics-auth", "GET /metrics needs a key with role=metrics or role=operator", true,
       [](const C& c) { return c.metrics_auth ? S("true") : S("false"); },
       [](C& c, const S& v) { c.metrics_auth = parse_bool("metrics-auth", v); }},
      {"metrics-listen", "HOST:PORT serving /metrics (only), instead of the API's address", false,
       [](const C& c) { return c.metrics_listen; },
       [](C& c, const S& v) {
         if (!v.empty()) parse_listen_address(v);
         c.metrics_listen = v;
       }},
      {"metrics-key-ids", "key ids with their own per-key metrics; later ones share key_id=_other",
       false, [](const C& c) { return std::to_string(c.metrics_key_ids); },
       [](C& c, const S& v) {
         c.metrics_key_ids = parse_number<int>("metrics-key-ids", v, 0, 10'000);
       }},
      {"cors-origins", "comma-separated Origins allowed by CORS, or *; empty = no CORS", false,
       [](const C& c) { return join(c.cors_origins); },
       [](C& c, const S& v) { c.cors_origins = parse_list(v); }},
      {"webhook-allow-hosts", "comma-separated host or host:port callback URLs may name", false,
       [](const C& c) { return join(c.webhook_allow_hosts); },
       [](C& c, const S& v) { c.webhook_allow_hosts = parse_list(v); }},
      {"webhook-timeout-s", "seconds per webhook delivery attempt", false,
       [](const C& c) { return show_double(c.webhook_timeout_s); },
       [](C& c, const S& v) {
         c.webhook_timeout_s = parse_number<double>("webhook-timeout-s", v, 0.01, 600);
       }},
      {"webhook-attempts", "webhook delivery attempts", false,
       [](const C& c) { return std::to_string(c.webhook_attempts); },
       [](C& c, const S& v) {
         c.webhook_attempts = parse_number<int>("webhook-attempts", v, 1, 20);
       }},
      {"log-requests", "one JSON log line per request (true/false)", false,
       [](const C& c) { return c.log_requests ? S("true") : S("false"); },
       [](C& c, const S& v) { c.log_requests = parse_bool("log-requests", v); }},
      {"queue",
       "where jobs, status and results live: 'embedded' (this process) or redis://HOST:PORT[/DB], "
       "shared by every replica",
       false, [](const C& c) { return c.queue; },
       [](C& c, const S& v) {
         if (v != "embedded") {
           try {
             parse_redis_url(v);
           } catch (const std::invalid_argument& e) {
             throw ConfigError(std::string("queue: ") + e.what() + " (or 'embedded')");
           }
         }
         c.queue = v;
       }},
      {"lease-s",
       "redis queue: a running job's lease; renewed every lease/3, after it lapses another replica "
       "takes the job over",
       false, [](const C& c) { return show_double(c.lease_s); },
       [](C& c, const S& v) { c.lease_s = parse_number<double>("lease-s", v, 0.3, 3600); }},
      {"max-attempts", "redis queue: starts of one job (lost workers included) before it fails",
       false, [](const C& c) { return std::to_string(c.max_attempts); },
       [](C& c, const S& v) { c.max_attempts = parse_number<int>("max-attempts", v, 1, 100); }},
      {"blob-dir",
       "redis queue: a directory every replica mounts, for uploads and results above "
       "--max-blob-bytes; unset = all in Redis",
       false, [](const C& c) { return c.blob_dir; }, [](C& c, const S& v) { c.blob_dir = v; }},
      {"max-blob-bytes",
       "redis queue: largest upload or result kept in Redis itself (with --blob-dir)", false,
       [](const C& c) { return std::to_string(c.max_blob_bytes); },
       [](C& c, const S& v) {
         c.max_blob_bytes = parse_number<uint64_t>("max-blob-bytes", v, 1, kU64);
       }},
      {"enable-test-hooks", "tests only: honour X-Nonobtuse-Test-Delay-Ms / -Fail headers", true,
       [](const C& c) { return c.enable_test_hooks ? S("true") : S("false"); },
       [](C& c, const S& v) { c.enable_test_hooks = parse_bool("enable-test-hooks", v); }},
  };
  return table;
}

}  // namespace

ParsedConfig load_config(int argc, const char* const* argv,
                         const std::map<std::string, std::string>& env) {
  ParsedConfig parsed;
  Config& c = parsed.config;
  for (const Setting& s : settings()) {
    const auto it = env.find(env_name(s.flag));
    if (it == env.end()) continue;
    try {
      s.set(c, it->second);
    } catch (const ConfigError& e) {
      throw ConfigError(env_name(s.flag) + " (" + e.what() + ")");
    }
  }
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      parsed.help = true;
      return parsed;
    }
    if (arg.rfind("--", 0) != 0) throw ConfigError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const Setting* setting = nullptr;
    for (const Setting& s : settings())
      if (name == s.flag) setting = &s;
    if (!setting) throw ConfigError("unknown option '--" + name + "' (see --help)");
    if (!has_value) {
      if (setting->is_switch) {
        value = "true";
      } else {
        if (i + 1 >= argc) throw ConfigError("--" + name + " needs a value");
        value = argv[++i];
      }
    }
    try {
      setting->set(c, value);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("--") + e.what());
    }
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (c.workers == 0) c.workers = cores;
  if (c.threads_per_job == 0) c.threads_per_job = std::max(1, cores / c.workers);
  if (!c.api_key_file.empty()) {
    try {
      c.api_keys = read_api_keys(c.api_key_file);
    } catch (const KeyFileError& e) {
      throw ConfigError(std::string("api-key-file: ") + e.what());
    }
  }
  if (c.metrics_auth) {
    const bool has_metrics_key = std::any_of(c.api_keys.begin(), c.api_keys.end(), [](auto& k) {
      return k.role == KeyRole::kMetrics || k.role == KeyRole::kOperator;
    });
    if (!has_metrics_key)
      throw ConfigError(
          "metrics-auth: needs --api-key-file with a role=metrics or role=operator key");
  }
  return parsed;
}

ListenAddress parse_listen_address(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw ConfigError("metrics-listen: '" + text + "' is not HOST:PORT");
  ListenAddress a;
  a.host = text.substr(0, colon);
  if (a.host.front() == '[') {
    if (a.host.size() < 3 || a.host.back() != ']')
      throw ConfigError("metrics-listen: '" + text + "' is not [HOST]:PORT");
    a.host = a.host.substr(1, a.host.size() - 2);
  } else if (a.host.find(':') != std::string::npos) {
    throw ConfigError("metrics-listen: write an IPv6 address as [HOST]:PORT");
  }
  a.port = parse_number<int>("metrics-listen port", text.substr(colon + 1), 0, 65535);
  return a;
}

std::map<std::string, std::string> nonobtuse_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    if (kv.rfind("NONOBTUSE_", 0) != 0) continue;
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return env;
}

std::string help_text() {
  std::ostringstream out;
  out << "usage: nonobtuse-server [options]\n\n"
         "The nonobtuse remeshing service (HTTP API: GET /v1/openapi.yaml).\n"
         "Each option can also be set by the environment variable shown; a flag wins.\n\n"
         "options:\n";
  const Config defaults;
  for (const Setting& s : settings()) {
    std::string lhs = std::string("  --") + s.flag + (s.is_switch ? "" : " VALUE");
    out << lhs << std::string(lhs.size() < 32 ? 32 - lhs.size() : 1, ' ') << s.help << "\n"
        << std::string(32, ' ') << "env " << env_name(s.flag) << ", default: ";
    const std::string shown = s.show(defaults);
    out << (shown.empty() ? std::string("(none)") : shown) << "\n";
  }
  out << "  --healthcheck                 probe GET /healthz of the server these options "
         "describe;\n"
         "                                exit 0 when it answers 200 (the Docker HEALTHCHECK)\n"
         "  -h, --help                    show this help\n"
         "\n"
         "API key file (--api-key-file): one key per line; blank lines and lines starting\n"
         "with # are skipped. A line is KEY [id=NAME] [role=client|operator|metrics]:\n"
         "  id     names the key in logs, metrics and job ownership (default key- and 12 hex\n"
         "         digits of its SHA-256); keys that share an id share its jobs and quota\n"
         "  role   client (default): its own jobs only; operator: every job, and /metrics;\n"
         "         metrics: GET /metrics only (with --metrics-auth)\n"
         "A job belongs to the key id that created it; another id gets 404 as for an\n"
         "unknown job. The file is re-read on SIGHUP and when it changes; a removed key\n"
         "is refused from the next request on, and its jobs run on, visible to operators.\n";
  return out.str();
}

}  // namespace nonobtuse::server
