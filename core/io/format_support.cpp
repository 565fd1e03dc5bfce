#include "io/format_support.h"

namespace nonobtuse::io_format {

void fail(Code code, const std::string& where, const std::string& what) {
  throw InputError(code, where + ": " + what);
}

std::string at_line(const std::string& name, size_t line) {
  return name + ":" + std::to_string(line);
}

std::string at_byte(const std::string& name, size_t offset) {
  return name + ": byte " + std::to_string(offset);
}

// Tokens come from untrusted files: shortened and printable, garbage input can neither flood the
// logs nor break the JSON error body.
std::string quoted(std::string_view token) {
  constexpr size_t kMax = 40;
  std::string s = "'";
  for (char c : token.substr(0, kMax)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
  return s + (token.size() > kMax ? "...'" : "'");
}

std::string number_text(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// from_chars reports both overflow and underflow as out of range; only the decimal exponent of
// the first significant digit tells them apart.
bool magnitude_at_least_one(std::string_view s) {
  size_t i = (!s.empty() && s[0] == '-') ? 1 : 0;
  int64_t power = 0, frac_digits = 0;
  bool found = false, after_point = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '.') {
      after_point = true;
    } else if (c < '0' || c > '9') {
      break;
    } else if (after_point) {
      ++frac_digits;
      if (!found && c != '0') found = true, power = -frac_digits;
    } else if (found) {
      ++power;
    } else if (c != '0') {
      found = true;
    }
  }
  int64_t exponent = 0;
  if (i + 1 < s.size()) {
    const std::string_view e = strip_plus(s.substr(i + 1));
    if (std::from_chars(e.data(), e.data() + e.size(), exponent).ec != std::errc()) {
      exponent = e[0] == '-' ? -(int64_t{1} << 40) : (int64_t{1} << 40);  // saturate
    }
  }
  return found && power + exponent >= 0;
}

}  // namespace nonobtuse::io_format
