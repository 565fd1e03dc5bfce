// The error every handler throws for a 4xx/5xx answer; routes.cpp renders it as
// proto/schemas/error.schema.json. Messages name the problem for a client and
// never carry internals (those go to the log only).
#pragma once

#include <stdexcept>
#include <string>

namespace nonobtuse::server {

struct ApiError : std::runtime_error {
  ApiError(int status, std::string code, const std::string& message, std::string job_id = {},
           int retry_after_s = 0)
      : std::runtime_error(message),
        status(status),
        code(std::move(code)),
        job_id(std::move(job_id)),
        retry_after_s(retry_after_s) {}
  int status;
  std::string code;    // stable, snake_case
  std::string job_id;  // empty when no job is concerned
  int retry_after_s;   // > 0: also sent as Retry-After
};

}  // namespace nonobtuse::server
