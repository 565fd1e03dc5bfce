#include "redis_client.h"

#include "log.h"

#include <hiredis.h>

#include <sys/time.h>
#include <algorithm>
#include <charconv>

namespace nonobtuse::server {

namespace {

timeval to_timeval(double s) {
  timeval tv;
  tv.tv_sec = static_cast<time_t>(s);
  tv.tv_usec = static_cast<suseconds_t>((s - static_cast<double>(tv.tv_sec)) * 1e6);
  return tv;
}

RedisReply convert(const redisReply* r) {
  RedisReply out;
  switch (r->type) {
    case REDIS_REPLY_STRING:
      out.type = RedisReply::Type::kString;
      out.str.assign(r->str, r->len);
      break;
    case REDIS_REPLY_STATUS:
      out.type = RedisReply::Type::kStatus;
      out.str.assign(r->str, r->len);
      break;
    case REDIS_REPLY_ERROR:
      out.type = RedisReply::Type::kError;
      out.str.assign(r->str, r->len);
      break;
    case REDIS_REPLY_INTEGER:
      out.type = RedisReply::Type::kInteger;
      out.integer = r->integer;
      break;
    case REDIS_REPLY_ARRAY:
      out.type = RedisReply::Type::kArray;
      out.elements.reserve(r->elements);
      for (size_t i = 0; i < r->elements; ++i) out.elements.push_back(convert(r->element[i]));
      break;
    default:
      out.type = RedisReply::Type::kNil;
  }
  return out;
}

}  // namespace

RedisUrl parse_redis_url(const std::string& text) {
  const std::string scheme = "redis://";
  if (text.rfind(scheme, 0) != 0)
    throw std::invalid_argument("'" + text + "' is not redis://HOST:PORT[/DB]");
  std::string rest = text.substr(scheme.size());
  RedisUrl url;
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    const std::string db = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (!db.empty()) {
      const auto [end, ec] = std::from_chars(db.data(), db.data() + db.size(), url.db);
      if (ec != std::errc() || end != db.data() + db.size() || url.db < 0)
        throw std::invalid_argument("'" + text + "': the database must be a number");
    }
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), url.port);
    if (ec != std::errc() || end != port.data() + port.size() || url.port <= 0 || url.port > 65535)
      throw std::invalid_argument("'" + text + "': the port must be in 1..65535");
    rest = rest.substr(0, colon);
  }
  if (rest.empty()) throw std::invalid_argument("'" + text + "' names no host");
  url.host = rest;
  return url;
}

long long RedisReply::as_int() const {
  if (type == Type::kInteger) return integer;
  long long v = 0;
  std::from_chars(str.data(), str.data() + str.size(), v);
  return v;
}

RedisClient::RedisClient(RedisUrl url, double timeout_s)
    : url_(std::move(url)), timeout_s_(timeout_s) {}

RedisClient::~RedisClient() {
  if (ctx_) redisFree(ctx_);
}

void RedisClient::drop_locked(const std::string& why) {
  if (ctx_) redisFree(ctx_);
  ctx_ = nullptr;
  backoff_s_ = std::clamp(backoff_s_ * 2, 0.05, 2.0);
  retry_at_ = std::chrono::steady_clock::now() +
              std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                  std::chrono::duration<double>(backoff_s_));
  if (was_up_) {
    was_up_ = false;
    log_event("warn", "redis_lost", {{"host", url_.host}, {"port", url_.port}, {"error", why}});
  }
}

void RedisClient::connect_locked() {
  if (ctx_) return;
  if (std::chrono::steady_clock::now() < retry_at_)
    throw RedisError("redis " + url_.host + ":" + std::to_string(url_.port) +
                         " is unreachable (retrying with backoff)",
                     true);
  // A long command timeout (blobs) is no reason to wait that long for an unreachable host.
  redisContext* c =
      redisConnectWithTimeout(url_.host.c_str(), url_.port, to_timeval(std::min(timeout_s_, 5.0)));
  if (!c || c->err) {
    const std::string why = c ? c->errstr : "out of memory";
    if (c) redisFree(c);
    drop_locked(why);
    throw RedisError("redis " + url_.host + ":" + std::to_string(url_.port) + ": " + why, true);
  }
  redisSetTimeout(c, to_timeval(timeout_s_));
  ctx_ = c;
  if (url_.db != 0) {
    auto* r = static_cast<redisReply*>(redisCommand(ctx_, "SELECT %d", url_.db));
    const bool ok = r && r->type != REDIS_REPLY_ERROR;
    if (r) freeReplyObject(r);
    if (!ok) {
      drop_locked("SELECT failed");
      throw RedisError("redis: SELECT " + std::to_string(url_.db) + " failed", true);
    }
  }
  backoff_s_ = 0;
  if (!was_up_) {
    was_up_ = true;
    log_event("info", "redis_connected", {{"host", url_.host}, {"port", url_.port}});
  }
}

RedisReply RedisClient::command(const std::vector<std::string>& args) {
  return command(args, timeout_s_);
}

RedisReply RedisClient::command(const std::vector<std::string>& args, double timeout_s) {
  std::lock_guard lock(mutex_);
  connect_locked();
  std::vector<const char*> argv;
  std::vector<size_t> lens;
  argv.reserve(args.size());
  lens.reserve(args.size());
  for (const std::string& a : args) {
    argv.push_back(a.data());
    lens.push_back(a.size());
  }
  if (timeout_s != timeout_s_) redisSetTimeout(ctx_, to_timeval(timeout_s));
  auto* r = static_cast<redisReply*>(
      redisCommandArgv(ctx_, static_cast<int>(args.size()), argv.data(), lens.data()));
  if (!r) {
    // The connection is in an unknown state after any I/O error: start afresh.
    const std::string why = ctx_->errstr;
    drop_locked(why);
    throw RedisError("redis: " + why, true);
  }
  if (timeout_s != timeout_s_) redisSetTimeout(ctx_, to_timeval(timeout_s_));
  RedisReply out = convert(r);
  freeReplyObject(r);
  // LOADING: a restarted Redis replaying its AOF answers nothing else yet.
  if (out.type == RedisReply::Type::kError)
    throw RedisError("redis: " + out.str, out.str.rfind("LOADING", 0) == 0);
  return out;
}

bool RedisClient::ping() {
  try {
    return command({"PING"}).str == "PONG";
  } catch (const RedisError&) {
    return false;
  }
}

}  // namespace nonobtuse::server
