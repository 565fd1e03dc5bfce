#include "log.h"

#include "util.h"

#include <cstdio>
#include <mutex>

namespace nonobtuse::server {

void log_event(std::string_view level, std::string_view event, nlohmann::ordered_json fields) {
  nlohmann::ordered_json line = {{"ts", iso8601(WallClock::now())},
                                 {"level", std::string(level)},
                                 {"event", std::string(event)}};
  if (fields.is_object()) {
    for (auto& [k, v] : fields.items()) line[k] = std::move(v);
  }
  // Invalid UTF-8 from a client (a path, a header) must not make the logger throw.
  const std::string text =
      line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace nonobtuse::server
