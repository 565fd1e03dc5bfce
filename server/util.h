// Small helpers of the service: unguessable ids, digests, time stamps.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace nonobtuse::server {

using WallClock = std::chrono::system_clock;
using SteadyClock = std::chrono::steady_clock;

// 128 bits from the kernel's CSPRNG (getrandom), as 32 lowercase hex digits.
// Throws std::runtime_error if the kernel gives no randomness.
std::string random_id();
// 64 random bits as 16 hex digits, for request ids (need not be secret).
std::string random_request_id();

// Incremental SHA-256, hex digest; used to recognise the same upload again.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(std::string_view data);
  std::string hex_digest();

 private:
  void* ctx_;  // EVP_MD_CTX, kept opaque so OpenSSL headers stay out of this header
};

// Compares secrets in time independent of where they differ.
bool constant_time_equal(std::string_view a, std::string_view b);

// RFC 3339 UTC with milliseconds, e.g. 2026-11-02T10:15:02.113Z.
std::string iso8601(WallClock::time_point t);

}  // namespace nonobtuse::server
