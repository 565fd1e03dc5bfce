// nonobtuse-server: the HTTP remeshing service. See --help and proto/openapi.yaml.
//
// Shutdown: the first SIGTERM (or SIGINT) stops taking jobs and lets queued
// and running ones finish within --drain-grace-s, then exits 0; a second
// signal cuts the grace short. With --api-key-file, SIGHUP re-reads the key
// file (at any time, draining included); without one it keeps its default.
#include "config.h"
#include "log.h"
#include "routes.h"
#include "service.h"
#include "web_page.h"

#include <httplib.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string_view>
#include <thread>
#include <vector>

namespace nonobtuse::server {
namespace {

// Binds `http` to host:port (0 = any free port); the port, or -1 (logged).
int bind_listener(httplib::Server& http, const std::string& host, int port) {
  const int bound = port == 0                       ? http.bind_to_any_port(host)
                    : http.bind_to_port(host, port) ? port
                                                    : -1;
  if (bound <= 0) log_event("error", "bind_failed", {{"host", host}, {"port", port}});
  return bound;
}

std::string url_of(const std::string& host, int port) {
  return "http://" + (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" +
         std::to_string(port);
}

int serve(const Config& config) {
  // Signals are taken synchronously by this thread only; every thread started
  // below inherits the mask, so no handler can run in the middle of a job.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  const bool has_keys = !config.api_key_file.empty();
  if (has_keys) sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a client hanging up mid-answer is not fatal

  Service service(config);
  httplib::Server http;
  const size_t threads = static_cast<size_t>(config.http_threads);
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http.set_payload_max_length(static_cast<size_t>(config.max_upload_bytes));
  const auto timeout = std::chrono::duration<double>(config.read_timeout_s);
  http.set_read_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
  http.set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
  http.set_keep_alive_max_count(1000);
  // Short, because stop() waits for idle keep-alive connections to time out.
  http.set_keep_alive_timeout(2);
  install_routes(http, service);
  install_web_page(http);

  // --metrics-listen: /metrics alone on an address of its own (an internal network).
  std::unique_ptr<httplib::Server> metrics_http;
  if (!config.metrics_listen.empty()) {
    metrics_http = std::make_unique<httplib::Server>();
    metrics_http->new_task_queue = [] { return new httplib::ThreadPool(4); };
    metrics_http->set_payload_max_length(64 << 10);
    metrics_http->set_read_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
    metrics_http->set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
    metrics_http->set_keep_alive_timeout(2);
    install_metrics_routes(*metrics_http, service);
  }

  const int port = bind_listener(http, config.host, config.port);
  if (port <= 0) return 1;
  nlohmann::ordered_json fields = {
      {"url", url_of(config.host, port)}, {"port", port},
      {"workers", config.workers},        {"threads_per_job", config.threads_per_job},
      {"queue_size", config.queue_size},  {"auth", has_keys},
      {"version", NONOBTUSE_VERSION}};
  if (metrics_http) {
    const ListenAddress a = parse_listen_address(config.metrics_listen);
    const int metrics_port = bind_listener(*metrics_http, a.host, a.port);
    if (metrics_port <= 0) return 1;
    fields["metrics_url"] = url_of(a.host, metrics_port) + "/metrics";
  }
  if (has_keys) {
    fields["api_keys"] = config.api_keys.size();
    fields["metrics_auth"] = config.metrics_auth;
  }
  log_event("info", "listening", std::move(fields));
  std::thread listener([&] { http.listen_after_bind(); });
  std::thread metrics_listener;
  if (metrics_http) metrics_listener = std::thread([&] { metrics_http->listen_after_bind(); });

  // SIGHUP re-reads the keys and goes on waiting; anything else ends the wait.
  // `poll`: return at once (-1) when no signal is pending.
  auto next_signal = [&](bool poll) {
    for (;;) {
      int got = -1;
      if (poll) {
        const timespec zero{0, 0};
        got = sigtimedwait(&signals, nullptr, &zero);
      } else if (sigwait(&signals, &got) != 0) {
        got = -1;
      }
      if (got != SIGHUP) return got;
      log_event("info", "signal", {{"signal", "SIGHUP"}});
      service.reload_keys(true);
    }
  };
  const int sig = next_signal(false);
  service.begin_drain();
  log_event("info", "signal", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
  const auto deadline =
      SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(config.drain_grace_s));
  bool drained = false;
  for (;;) {
    const auto slice = std::min(deadline, SteadyClock::now() + std::chrono::milliseconds(100));
    drained = service.wait_drained(slice);
    if (drained || SteadyClock::now() >= deadline) break;
    if (next_signal(true) > 0) {
      log_event("warn", "signal", {{"note", "second signal: cutting the drain short"}});
      break;
    }
  }
  // Jobs still queued or running are cancelled (and say so) before the HTTP side stops.
  service.shutdown();
  http.stop();
  listener.join();
  if (metrics_http) {
    metrics_http->stop();
    metrics_listener.join();
  }
  log_event("info", "stopped", {{"drained", drained}});
  return 0;
}

// The container's HEALTHCHECK: GET /healthz of the server this configuration
// describes, so the slim image needs no curl.
int healthcheck(const Config& config) {
  const std::string host = config.host == "0.0.0.0" ? "127.0.0.1"
                           : config.host == "::"    ? "::1"
                                                    : config.host;
  httplib::Client client(host, config.port);
  client.set_connection_timeout(std::chrono::seconds(2));
  client.set_read_timeout(std::chrono::seconds(2));
  const auto res = client.Get("/healthz");
  if (res && res->status == 200) return 0;
  std::cerr << "nonobtuse-server: healthcheck failed: "
            << (res ? "status " + std::to_string(res->status) : httplib::to_string(res.error()))
            << "\n";
  return 1;
}

}  // namespace
}  // namespace nonobtuse::server

int main(int argc, char** argv) {
  using namespace nonobtuse::server;
  try {
    std::vector<const char*> args(argv, argv + argc);
    const auto probe = std::find(args.begin(), args.end(), std::string_view("--healthcheck"));
    const bool is_probe = probe != args.end();
    if (is_probe) args.erase(probe);
    const ParsedConfig parsed =
        load_config(static_cast<int>(args.size()), args.data(), nonobtuse_environment());
    if (parsed.help) {
      std::cout << help_text();
      return 0;
    }
    if (is_probe) return healthcheck(parsed.config);
    return serve(parsed.config);
  } catch (const ConfigError& e) {
    std::cerr << "nonobtuse-server: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "nonobtuse-server: " << e.what() << "\n";
    return 1;
  }
}
