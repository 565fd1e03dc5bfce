// Completion webhooks: a job's final document POSTed to the URL it named, from
// one background thread, with a few bounded attempts. Only hosts on the
// operator's allow-list can be named, so the service cannot be used to reach
// arbitrary (internal) addresses.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace nonobtuse::server {

struct CallbackUrl {
  std::string scheme;  // http or https
  std::string host;    // lowercase; IPv6 literals without brackets
  int port = 0;
  std::string path;  // with the query, "/" at least
};

// Parses an absolute http(s) URL without user info or fragment; nullopt otherwise.
std::optional<CallbackUrl> parse_callback_url(const std::string& url);
// True when `allow` names the URL's host, or its host:port.
bool callback_allowed(const CallbackUrl& url, const std::vector<std::string>& allow);

class WebhookSender {
 public:
  // Called after each delivery with (job id, delivered?, attempts made).
  using Done = std::function<void(const std::string&, bool, int)>;
  WebhookSender(double timeout_s, int attempts, Done done);
  ~WebhookSender();  // stops; pending deliveries are dropped

  void send(std::string job_id, std::string url, std::string body);
  // Waits until every queued delivery was made (or failed), up to `deadline`.
  bool wait_idle(std::chrono::steady_clock::time_point deadline);
  void stop();

 private:
  struct Delivery {
    std::string job_id, url, body;
  };
  void work();
  bool deliver(const Delivery& d, int attempt);

  const double timeout_s_;
  const int attempts_;
  const Done done_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Delivery> pending_;
  bool busy_ = false, stopping_ = false;
  std::thread thread_;
};

}  // namespace nonobtuse::server
