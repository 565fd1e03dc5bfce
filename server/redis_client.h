// A small synchronous Redis client over hiredis: one connection, commands as
// argument vectors (binary-safe), and reconnection with backoff so a Redis
// restart costs errors for a while, never the process.
#pragma once

#include "jobs/queue_error.h"

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

struct redisContext;

namespace nonobtuse::server {

struct RedisUrl {
  std::string host = "127.0.0.1";
  int port = 6379;
  int db = 0;
};
// redis://HOST:PORT[/DB]; throws std::invalid_argument.
RedisUrl parse_redis_url(const std::string& text);

struct RedisReply {
  enum class Type { kNil, kString, kStatus, kInteger, kArray, kError };
  Type type = Type::kNil;
  std::string str;  // string, status and error replies
  long long integer = 0;
  std::vector<RedisReply> elements;

  bool is_nil() const { return type == Type::kNil; }
  // The integer of an integer reply or of a numeric string (Lua returns numbers either way).
  long long as_int() const;
};

// Redis could not be reached (connection refused, timed out, dropped), or it
// answered with an error reply (`unreachable` false then).
struct RedisError : QueueError {
  using QueueError::QueueError;
};

class RedisClient {
 public:
  // `timeout_s` bounds connecting and every command (a blocking read passes
  // its own longer bound to command()).
  RedisClient(RedisUrl url, double timeout_s = 5);
  ~RedisClient();
  RedisClient(const RedisClient&) = delete;
  RedisClient& operator=(const RedisClient&) = delete;

  // Sends one command and waits for its reply. Throws RedisError; an error
  // reply is thrown too, so callers only see answers. Thread-safe (serialised).
  RedisReply command(const std::vector<std::string>& args);
  // The same with a longer read timeout, for XREADGROUP BLOCK.
  RedisReply command(const std::vector<std::string>& args, double timeout_s);

  // PING; false (never throws) when Redis does not answer.
  bool ping();

 private:
  void connect_locked();
  void drop_locked(const std::string& why);

  const RedisUrl url_;
  const double timeout_s_;
  std::mutex mutex_;
  redisContext* ctx_ = nullptr;
  // While Redis is down, attempts are spaced out (doubling up to 2 s) so that
  // request threads fail fast instead of each waiting for a connect timeout.
  std::chrono::steady_clock::time_point retry_at_{};
  double backoff_s_ = 0;
  bool was_up_ = false;
};

}  // namespace nonobtuse::server
