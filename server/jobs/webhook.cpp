#include "jobs/webhook.h"

#include "log.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <charconv>

namespace nonobtuse::server {

std::optional<CallbackUrl> parse_callback_url(const std::string& url) {
  CallbackUrl u;
  const auto sep = url.find("://");
  if (sep == std::string::npos) return std::nullopt;
  u.scheme = url.substr(0, sep);
  std::transform(u.scheme.begin(), u.scheme.end(), u.scheme.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (u.scheme != "http" && u.scheme != "https") return std::nullopt;
  if (url.find('#') != std::string::npos) return std::nullopt;
  for (unsigned char c : url)
    if (c <= ' ' || c >= 0x7f) return std::nullopt;
  const auto path_at = url.find_first_of("/?", sep + 3);
  const std::string authority =
      url.substr(sep + 3, path_at == std::string::npos ? std::string::npos : path_at - sep - 3);
  u.path = path_at == std::string::npos ? "/" : url.substr(path_at);
  if (u.path[0] == '?') u.path = "/" + u.path;
  // User info lets "allowed.host@other.host" look allowed to a careless reader: refuse it.
  if (authority.empty() || authority.find('@') != std::string::npos) return std::nullopt;
  std::string port;
  if (authority[0] == '[') {
    const auto close = authority.find(']');
    if (close == std::string::npos) return std::nullopt;
    u.host = authority.substr(1, close - 1);
    if (close + 1 < authority.size()) {
      if (authority[close + 1] != ':') return std::nullopt;
      port = authority.substr(close + 2);
    }
  } else {
    const auto colon = authority.find(':');
    u.host = authority.substr(0, colon);
    if (colon != std::string::npos) port = authority.substr(colon + 1);
  }
  if (u.host.empty()) return std::nullopt;
  std::transform(u.host.begin(), u.host.end(), u.host.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  u.port = u.scheme == "https" ? 443 : 80;
  if (!port.empty()) {
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), u.port);
    if (ec != std::errc() || end != port.data() + port.size() || u.port < 1 || u.port > 65535)
      return std::nullopt;
  }
  return u;
}

bool callback_allowed(const CallbackUrl& url, const std::vector<std::string>& allow) {
  const std::string host_port = url.host + ":" + std::to_string(url.port);
  const std::string bracketed = "[" + url.host + "]:" + std::to_string(url.port);
  for (std::string a : allow) {
    std::transform(a.begin(), a.end(), a.begin(), [](unsigned char c) { return std::tolower(c); });
    if (a == url.host || a == host_port || a == bracketed || a == "[" + url.host + "]") return true;
  }
  return false;
}

WebhookSender::WebhookSender(double timeout_s, int attempts, Done done)
    : timeout_s_(timeout_s), attempts_(attempts), done_(std::move(done)) {
  thread_ = std::thread([this] { work(); });
}

WebhookSender::~WebhookSender() {
  stop();
}

void WebhookSender::send(std::string job_id, std::string url, std::string body) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    pending_.push_back({std::move(job_id), std::move(url), std::move(body)});
  }
  wake_.notify_one();
}

bool WebhookSender::wait_idle(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(mutex_);
  return idle_.wait_until(lock, deadline, [&] { return pending_.empty() && !busy_; });
}

void WebhookSender::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool WebhookSender::deliver(const Delivery& d, int attempt) {
  const auto url = parse_callback_url(d.url);
  if (!url) return false;
  httplib::Client client(
      url->scheme + "://" +
      (url->host.find(':') != std::string::npos ? "[" + url->host + "]" : url->host) + ":" +
      std::to_string(url->port));
  const auto timeout = std::chrono::duration<double>(timeout_s_);
  client.set_connection_timeout(timeout);
  client.set_read_timeout(timeout);
  client.set_write_timeout(timeout);
  client.set_follow_location(false);  // a redirect could lead off the allow-list
  const httplib::Headers headers = {{"X-Nonobtuse-Event", "job.finished"},
                                    {"X-Nonobtuse-Job-Id", d.job_id},
                                    {"X-Nonobtuse-Delivery-Attempt", std::to_string(attempt)}};
  const auto res = client.Post(url->path, headers, d.body, "application/json");
  const bool ok = res && res->status >= 200 && res->status < 300;
  log_event(ok ? "info" : "warn", "webhook",
            {{"job_id", d.job_id},
             {"attempt", attempt},
             {"status", res ? res->status : 0},
             {"error", res ? std::string() : httplib::to_string(res.error())}});
  return ok;
}

void WebhookSender::work() {
  for (;;) {
    Delivery d;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !pending_.empty(); });
      if (stopping_) return;
      d = std::move(pending_.front());
      pending_.pop_front();
      busy_ = true;
    }
    bool ok = false;
    int attempt = 0;
    while (!ok && attempt < attempts_) {
      ++attempt;
      ok = deliver(d, attempt);
      if (!ok && attempt < attempts_) {
        // Backoff of 1 s, 2 s, 4 s ... that stop() can cut short.
        std::unique_lock lock(mutex_);
        if (wake_.wait_for(lock, std::chrono::seconds(1 << (attempt - 1)),
                           [&] { return stopping_; }))
          break;
      }
    }
    done_(d.job_id, ok, attempt);
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
      if (pending_.empty()) idle_.notify_all();
    }
  }
}

}  // namespace nonobtuse::server
