// Internal to core/io: what the OBJ, OFF, PLY and STL readers and writers share. Error messages
// (`name:line` or `name: byte N`, then what is wrong), locale-independent number parsing and
// printing, line and token scanning that never allocates per line, and fan triangulation.
//
// The scanning and number helpers are inline: they run once per token of multi-megabyte files.
#pragma once

#include "mesh/input_error.h"
#include "mesh/triangle_mesh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace nonobtuse::io_format {

using Code = InputErrorCode;

// Indices are uint32, so a mesh can hold at most this many vertices.
constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();

// Throws InputError(code, "where: what").
[[noreturn]] void fail(Code code, const std::string& where, const std::string& what);

std::string at_line(const std::string& name, size_t line);    // "name:line"
std::string at_byte(const std::string& name, size_t offset);  // "name: byte offset"
std::string quoted(std::string_view token);  // 'token', cut at 40 characters, printable only
std::string number_text(double v);           // shortest round-trip text, for messages

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Case-insensitive for ASCII letters, which is all the keywords hold.
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if ((a[i] | 0x20) != (b[i] | 0x20)) return false;
  }
  return true;
}

// A leading '+' that from_chars does not accept ("+1" but not "+-1" or "++1").
inline std::string_view strip_plus(std::string_view s) {
  return s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+' ? s.substr(1) : s;
}

// Whether decimal text has magnitude >= 1 (tells overflow from underflow after from_chars).
bool magnitude_at_least_one(std::string_view s);

enum class Number { kOk, kBad, kNonFinite };

// Parses a whole token as the correctly rounded double (like strtod, but locale-independent);
// overflow gives ±inf (kNonFinite), underflow ±0.
inline Number parse_double(std::string_view s, double& out) {
  s = strip_plus(s);
  if (s.empty()) return Number::kBad;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ptr != s.data() + s.size()) return Number::kBad;
  if (ec == std::errc::result_out_of_range) {
    const double sign = s[0] == '-' ? -1.0 : 1.0;
    out = magnitude_at_least_one(s) ? sign * HUGE_VAL : sign * 0.0;
  } else if (ec != std::errc()) {
    return Number::kBad;
  }
  return std::isfinite(out) ? Number::kOk : Number::kNonFinite;
}

// A whole token as int64: invalid_argument for no number, result_out_of_range beyond int64.
inline std::errc parse_int(std::string_view s, int64_t& out) {
  s = strip_plus(s);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (s.empty() || ptr != s.data() + s.size()) return std::errc::invalid_argument;
  return ec;
}

// One coordinate of item `number` of `kind` ("vertex", "facet"): kNonFinite for NaN/Inf,
// kMalformed for anything else that is no number. `where` is a callable returning the position
// string; it only runs on failure, so the happy path builds no strings.
template <class Where>
double parse_coordinate(std::string_view token, const char* kind, uint64_t number,
                        const Where& where) {
  double v = 0;
  const Number status = parse_double(token, v);
  if (status == Number::kOk) return v;
  const std::string item = std::string(kind) + " " + std::to_string(number);
  if (status == Number::kNonFinite) {
    fail(Code::kNonFinite, where(), item + " has a non-finite coordinate " + quoted(token));
  }
  fail(Code::kMalformed, where(),
       item + ": bad coordinate " + (token.empty() ? "(missing)" : quoted(token)));
}

// A non-negative count such as "element vertex 12" or OFF's "8 6 0": kTooLarge beyond int64,
// kMalformed for negative or no numbers.
template <class Where>
uint64_t parse_count(std::string_view token, const Where& where, const char* what) {
  int64_t v = 0;
  const std::errc ec = parse_int(token, v);
  if (ec == std::errc() && v >= 0) return static_cast<uint64_t>(v);
  if (ec == std::errc::result_out_of_range && token[0] != '-') {
    fail(Code::kTooLarge, where(), std::string(what) + " " + quoted(token) + " too large");
  }
  fail(Code::kMalformed, where(), std::string("bad ") + what + " " + quoted(token));
}

// Lines of a text, with the end of line removed; line numbers count from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    pos_ = std::min(end + 1, text_.size());
    ++number_;
    return true;
  }
  size_t number() const { return number_; }
  size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

// Splits a line into whitespace-separated tokens (dropping a '#' comment if asked), reusing the
// vector's storage so big files do not allocate per line.
inline void split(std::string_view line, std::vector<std::string_view>& out, bool strip_comment) {
  if (strip_comment) line = line.substr(0, line.find('#'));
  out.clear();
  size_t i = 0;
  while (true) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i == line.size()) return;
    const size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    out.push_back(line.substr(start, i - start));
  }
}

// Whitespace-separated tokens across lines, for PLY ascii bodies and ascii STL.
class Tokens {
 public:
  Tokens(std::string_view text, size_t first_line) : text_(text), line_(first_line) {}

  // The next token, or an empty view at the end of the text.
  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_++] == '\n') ++line_;
    }
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  void skip_line() { pos_ = std::min(text_.find('\n', pos_), text_.size()); }
  size_t line() const { return line_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_;
};

// Fan-triangulates a polygon corner by corner (0, k, k+1), so no polygon-sized buffer is needed.
class Fan {
 public:
  explicit Fan(std::vector<Triangle>& out) : out_(out) {}
  void add(uint32_t v) {
    if (count_ == 0) first_ = v;
    if (count_ >= 2) out_.push_back({first_, prev_, v});
    prev_ = v;
    ++count_;
  }

 private:
  std::vector<Triangle>& out_;
  uint32_t first_ = 0, prev_ = 0;
  size_t count_ = 0;
};

// Writers: 17 significant digits always read back to the same double; to_chars ignores the
// locale.
inline void append_number(std::string& out, double v) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr);
}

inline void append_number(std::string& out, uint64_t v) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// "x y z\n" with 17 significant digits.
inline void append_xyz(std::string& out, const Vec3& p) {
  for (int axis = 0; axis < 3; ++axis) {
    if (axis > 0) out.push_back(' ');
    append_number(out, p[axis]);
  }
  out.push_back('\n');
}

// The low `bytes` bytes of `bits`, little-endian.
inline void append_le(std::string& out, uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

}  // namespace nonobtuse::io_format
