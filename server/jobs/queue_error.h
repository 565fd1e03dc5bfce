// What a shared job queue throws when its store is unreachable or refuses a
// command; on its own so that a store's client library can throw it too.
#pragma once

#include <stdexcept>
#include <string>

namespace nonobtuse::server {

// `unreachable`: the store did not answer (retry later); otherwise it refused the command.
struct QueueError : std::runtime_error {
  QueueError(const std::string& what, bool unreachable_)
      : std::runtime_error(what), unreachable(unreachable_) {}
  bool unreachable;
};

}  // namespace nonobtuse::server
