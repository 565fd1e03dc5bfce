// Structured logging: one JSON object per line on stdout, so a log collector
// (docker logs, journald) can parse every request and job event.
#pragma once

#include <nlohmann/json.hpp>

#include <string_view>

namespace nonobtuse::server {

// Writes {"ts", "level", "event", ...fields} as one line; safe from any thread.
void log_event(std::string_view level, std::string_view event, nlohmann::ordered_json fields = {});

}  // namespace nonobtuse::server
