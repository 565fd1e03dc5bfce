// Readers and writers for OBJ, OFF, PLY (Bourke's specification) and STL.
//
// Hostile-input policy: every loop either consumes input or ends, a declared count is checked
// against what the remaining bytes could hold before anything is reserved, and every failure is an
// InputError naming the file and the line or byte offset.
#include "io/simple_formats.h"

#include "mesh/input_error.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

using Code = InputErrorCode;

// Indices are uint32, so a mesh can hold at most this many vertices.
constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();

[[noreturn]] void fail(Code code, const std::string& where, const std::string& what) {
  throw InputError(code, where + ": " + what);
}

std::string at_line(const std::string& name, size_t line) {
  return name + ":" + std::to_string(line);
}

std::string at_byte(const std::string& name, size_t offset) {
  return name + ": byte " + std::to_string(offset);
}

// Echoes a token into a message, shortened and printable, so garbage input cannot flood logs or
// break the JSON error body.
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

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

bool iequals(std::string_view a, std::string_view b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](char x, char y) {
    return (x | 0x20) == (y | 0x20);  // ASCII letters only, which is all the keywords hold
  });
}

std::string_view strip_plus(std::string_view s) {
  return s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+' ? s.substr(1) : s;
}

// Whether a decimal number has magnitude >= 1; from_chars reports both overflow and underflow as
// out of range, and only this tells them apart.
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

enum class Number { kOk, kBad, kNonFinite };

// Parses a whole token as the correctly rounded double (like strtod, but locale-independent).
Number parse_double(std::string_view s, double& out) {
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

std::errc parse_int(std::string_view s, int64_t& out) {
  s = strip_plus(s);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (s.empty() || ptr != s.data() + s.size()) return std::errc::invalid_argument;
  return ec;
}

// `where` is a callable returning the position string; it only runs on failure, so the happy path
// builds no strings.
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

// A non-negative count such as "element vertex 12" or OFF's "8 6 0".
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
void split(std::string_view line, std::vector<std::string_view>& out, bool strip_comment) {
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

// ---------------------------------------------------------------------------------------------
// OBJ

// Resolves one OBJ corner ("i", "i/t", "i//n", "i/t/n") to a 0-based index. Positive indices
// above the current count are allowed (forward references) and checked once the file is read.
template <class Where>
uint64_t obj_corner(std::string_view token, uint64_t vertex_count, size_t face,
                    const Where& where) {
  const std::string_view text = token.substr(0, token.find('/'));
  int64_t i = 0;
  const std::errc ec = parse_int(text, i);
  if (ec == std::errc::invalid_argument) {
    fail(Code::kMalformed, where(),
         "face " + std::to_string(face) + ": bad index " + quoted(token));
  }
  const bool too_negative = i < 0 && static_cast<uint64_t>(-(i + 1)) >= vertex_count;
  if (ec != std::errc() || i == 0 || too_negative || (i > 0 && uint64_t(i) > kMaxVertices)) {
    fail(Code::kOutOfRange, where(),
         "face " + std::to_string(face) + ": index " + quoted(text) + " out of range (" +
             std::to_string(vertex_count) + " vertices defined so far)");
  }
  return i > 0 ? uint64_t(i) - 1 : vertex_count - uint64_t(-(i + 1)) - 1;
}

}  // namespace

TriangleMesh read_obj(std::string_view bytes, const std::string& name) {
  TriangleMesh mesh;
  Lines lines(bytes);
  std::vector<std::string_view> tokens;
  std::string_view line;
  size_t face = 0;  // 1-based like OBJ's indices
  uint64_t max_index = 0;
  size_t max_line = 0, max_face = 0;
  while (lines.next(line)) {
    split(line, tokens, true);
    if (tokens.empty()) continue;
    const auto where = [&] { return at_line(name, lines.number()); };
    if (tokens[0] == "v") {
      const uint64_t vertex = mesh.positions.size() + 1;
      if (tokens.size() < 4) {
        fail(Code::kMalformed, where(),
             "vertex " + std::to_string(vertex) + " needs 3 coordinates");
      }
      if (vertex > kMaxVertices) fail(Code::kTooLarge, where(), "more than 2^32-1 vertices");
      Vec3 p;
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] = parse_coordinate(tokens[axis + 1], "vertex", vertex, where);
      }
      mesh.positions.push_back(p);
    } else if (tokens[0] == "f") {
      ++face;
      if (tokens.size() < 4) {
        fail(Code::kMalformed, where(),
             "face " + std::to_string(face) + " has " + std::to_string(tokens.size() - 1) +
                 " corners, needs at least 3");
      }
      Fan fan(mesh.triangles);
      for (size_t k = 1; k < tokens.size(); ++k) {
        const uint64_t v = obj_corner(tokens[k], mesh.positions.size(), face, where);
        if (v >= max_index) max_index = v + 1, max_line = lines.number(), max_face = face;
        fan.add(static_cast<uint32_t>(v));
      }
    }
  }
  if (max_index > mesh.positions.size()) {
    fail(Code::kOutOfRange, at_line(name, max_line),
         "face " + std::to_string(max_face) + ": index " + std::to_string(max_index) +
             " out of range (the file has " + std::to_string(mesh.positions.size()) + " vertices)");
  }
  return mesh;
}

// -----------------------------------------------------------------------------------------------
// OFF

TriangleMesh read_off(std::string_view bytes, const std::string& name) {
  Lines lines(bytes);
  std::vector<std::string_view> tokens;
  std::string_view line;
  const auto next_tokens = [&] {
    while (lines.next(line)) {
      split(line, tokens, true);
      if (!tokens.empty()) return true;
    }
    return false;
  };
  const auto where = [&] { return at_line(name, lines.number()); };
  if (!next_tokens()) fail(Code::kBadMagic, name, "empty file, expected an OFF header");

  // Variants are [ST][C][N][4][n]OFF; texture, colour and normal columns follow x y z and are
  // simply ignored, while 4D and nD vertices would change what the columns mean.
  std::string_view magic = tokens[0];
  if (magic.starts_with("ST")) magic.remove_prefix(2);
  if (magic.starts_with("C")) magic.remove_prefix(1);
  if (magic.starts_with("N")) magic.remove_prefix(1);
  if (magic == "4OFF" || magic == "nOFF" || magic == "4nOFF") {
    fail(Code::kUnsupported, where(), quoted(tokens[0]) + " (4D or nD vertices) is not supported");
  }
  if (magic != "OFF") {
    fail(Code::kBadMagic, where(), "expected an OFF header, found " + quoted(tokens[0]));
  }
  if (tokens.size() > 1 && tokens[1] == "BINARY") {
    fail(Code::kUnsupported, where(), "binary OFF is not supported");
  }
  size_t first = 1;  // the counts may share the header line
  if (tokens.size() == 1) {
    if (!next_tokens()) {
      fail(Code::kTruncated, where(), "file ends before the vertex and face counts");
    }
    first = 0;
  }
  if (tokens.size() < first + 2) fail(Code::kMalformed, where(), "expected vertex and face counts");
  const uint64_t nv = parse_count(tokens[first], where, "vertex count");
  const uint64_t nf = parse_count(tokens[first + 1], where, "face count");
  if (nv > kMaxVertices) fail(Code::kTooLarge, where(), std::to_string(nv) + " vertices declared");
  // Every vertex and face line holds at least one character and a '\n' (the last may lack it);
  // that bounds the reservation by the file size while leaving short lines their own errors.
  const uint64_t remaining = bytes.size() - lines.offset();
  if (nf > remaining || nv + nf > (remaining + 1) / 2) {
    fail(Code::kTruncated, where(),
         "declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
             " faces, more than the remaining " + std::to_string(remaining) + " bytes can hold");
  }

  TriangleMesh mesh;
  mesh.positions.reserve(nv);
  mesh.triangles.reserve(nf);
  for (uint64_t v = 0; v < nv; ++v) {
    if (!next_tokens()) {
      fail(Code::kTruncated, where(),
           "file ends after " + std::to_string(v) + " of " + std::to_string(nv) + " vertices");
    }
    if (tokens.size() < 3) {
      fail(Code::kMalformed, where(), "vertex " + std::to_string(v) + " needs 3 coordinates");
    }
    Vec3 p;
    for (int axis = 0; axis < 3; ++axis) {
      p[axis] = parse_coordinate(tokens[axis], "vertex", v, where);
    }
    mesh.positions.push_back(p);
  }
  for (uint64_t f = 0; f < nf; ++f) {
    if (!next_tokens()) {
      fail(Code::kTruncated, where(),
           "file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    }
    const auto face = [f] { return "face " + std::to_string(f); };
    const uint64_t n = parse_count(tokens[0], where, "corner count");
    if (n < 3) {
      fail(Code::kMalformed, where(),
           face() + " has " + std::to_string(n) + " corners, needs at least 3");
    }
    if (n > tokens.size() - 1) {
      fail(Code::kMalformed, where(),
           face() + " declares " + std::to_string(n) + " corners but lists " +
               std::to_string(tokens.size() - 1));
    }
    Fan fan(mesh.triangles);
    for (size_t k = 1; k <= n; ++k) {
      int64_t i = 0;
      const std::errc ec = parse_int(tokens[k], i);
      if (ec == std::errc::invalid_argument) {
        fail(Code::kMalformed, where(), face() + ": bad index " + quoted(tokens[k]));
      }
      if (ec != std::errc() || i < 0 || uint64_t(i) >= nv) {
        fail(Code::kOutOfRange, where(),
             face() + ": index " + quoted(tokens[k]) + " out of range (" + std::to_string(nv) +
                 " vertices)");
      }
      fan.add(static_cast<uint32_t>(i));
    }
  }
  return mesh;
}

// -----------------------------------------------------------------------------------------------
// PLY

namespace {

// clang-format off
enum class PlyType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
// clang-format on

bool parse_ply_type(std::string_view s, PlyType& type) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (n == s) return type = t, true;
  }
  return false;
}

size_t ply_size(PlyType t) {
  constexpr size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[static_cast<int>(t)];
}

bool is_integer(PlyType t) {
  return t < PlyType::kFloat32;
}

struct PlyProperty {
  std::string_view name;
  PlyType type = PlyType::kFloat32;  // of the value, or of the list entries
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  int axis = -1;  // 0, 1, 2 for vertex x, y, z
  bool is_face_indices = false;
};

struct PlyElement {
  std::string_view name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kLittleEndian, kBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
  size_t body_line = 0;  // line of the first body byte, for ascii messages
  uint64_t vertex_count = 0;
};

PlyHeader parse_ply_header(std::string_view bytes, const std::string& name) {
  PlyHeader h;
  Lines lines(bytes);
  std::vector<std::string_view> t;
  std::string_view line;
  if (lines.next(line)) split(line, t, false);
  if (t.size() != 1 || t[0] != "ply") {
    fail(Code::kBadMagic, name, "not a PLY file (the first line must be 'ply')");
  }
  bool has_format = false, has_end = false;
  while (!has_end && lines.next(line)) {
    split(line, t, false);
    const std::string where = at_line(name, lines.number());
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format" && t.size() >= 2) {
      has_format = true;
      if (t[1] == "ascii") {
        h.format = PlyFormat::kAscii;
      } else if (t[1] == "binary_little_endian") {
        h.format = PlyFormat::kLittleEndian;
      } else if (t[1] == "binary_big_endian") {
        h.format = PlyFormat::kBigEndian;
      } else {
        fail(Code::kUnsupported, where, "unknown PLY format " + quoted(t[1]));
      }
    } else if (t[0] == "element" && t.size() == 3) {
      const uint64_t count = parse_count(
          t[2], [&] { return where; }, "element count");
      h.elements.push_back({t[1], count, {}});
    } else if (t[0] == "property" && !h.elements.empty() &&
               (t.size() == 3 || (t.size() == 5 && t[1] == "list"))) {
      PlyProperty p;
      p.is_list = t.size() == 5;
      p.name = t.back();
      if (!parse_ply_type(t[t.size() - 2], p.type) ||
          (p.is_list && !parse_ply_type(t[2], p.count_type))) {
        fail(Code::kMalformed, where, "unknown property type in " + quoted(line));
      }
      if (p.is_list && !is_integer(p.count_type)) {
        fail(Code::kUnsupported, where, "list count type must be an integer type");
      }
      h.elements.back().properties.push_back(p);
    } else if (t[0] == "end_header" && t.size() == 1) {
      has_end = true;
    } else {
      fail(Code::kMalformed, where, "bad header line " + quoted(line));
    }
  }
  if (!has_end) fail(Code::kTruncated, name, "PLY header has no end_header line");
  if (!has_format) fail(Code::kMalformed, name, "PLY header has no format line");
  h.body_offset = lines.offset();
  h.body_line = lines.number() + 1;
  return h;
}

// Finds x, y, z and the face index list, and checks every declared count against the bytes left
// before anything is reserved.
void lay_out_ply(PlyHeader& h, std::string_view bytes, const std::string& name) {
  bool has_vertex = false, has_face = false;
  for (PlyElement& e : h.elements) {
    if (e.name == "vertex") {
      if (has_vertex) fail(Code::kMalformed, name, "PLY header declares two vertex elements");
      has_vertex = true;
      h.vertex_count = e.count;
      for (int axis = 0; axis < 3; ++axis) {
        const char* axis_name = axis == 0 ? "x" : axis == 1 ? "y" : "z";
        auto it = std::find_if(e.properties.begin(), e.properties.end(),
                               [&](const PlyProperty& p) { return p.name == axis_name; });
        if (it == e.properties.end() || it->is_list) {
          fail(Code::kMalformed, name,
               std::string("vertex element has no scalar property ") + axis_name);
        }
        it->axis = axis;
      }
    } else if (e.name == "face") {
      if (has_face) fail(Code::kMalformed, name, "PLY header declares two face elements");
      has_face = true;
      auto it = std::find_if(e.properties.begin(), e.properties.end(), [](const PlyProperty& p) {
        return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
      });
      if (it == e.properties.end()) {
        fail(Code::kMalformed, name, "face element has no vertex_indices list");
      }
      if (!is_integer(it->type)) {
        fail(Code::kUnsupported, name, "face indices must have an integer type");
      }
      it->is_face_indices = true;
    }
  }
  if (h.vertex_count > kMaxVertices) {
    fail(Code::kTooLarge, name, std::to_string(h.vertex_count) + " vertices declared");
  }
  // An ascii value takes at least a digit and a separator (the last one may lack the separator).
  const bool ascii = h.format == PlyFormat::kAscii;
  uint64_t remaining = bytes.size() - h.body_offset + (ascii ? 1 : 0);
  for (const PlyElement& e : h.elements) {
    uint64_t min_size = 0;
    for (const PlyProperty& p : e.properties) {
      min_size += ascii ? 2 : ply_size(p.is_list ? p.count_type : p.type);
    }
    if (min_size > 0 && e.count > remaining / min_size) {
      fail(Code::kTruncated, name,
           "element '" + std::string(e.name) + "' declares " + std::to_string(e.count) +
               " items of at least " + std::to_string(min_size) + " bytes, but only " +
               std::to_string(bytes.size() - h.body_offset) + " bytes follow the header");
    }
    remaining -= e.count * min_size;
  }
}

class PlyAsciiReader {
 public:
  PlyAsciiReader(std::string_view body, size_t line, const std::string& name)
      : tokens_(body, line), name_(name) {}

  // Ascii values of every type parse as double; all PLY integers are exact in a double.
  double read(PlyType) {
    const std::string_view t = tokens_.next();
    if (t.empty()) fail(Code::kTruncated, where(), "file ends inside the element data");
    double v = 0;
    if (parse_double(t, v) == Number::kBad) {
      fail(Code::kMalformed, where(), "bad number " + quoted(t));
    }
    return v;
  }
  void skip(PlyType type, uint64_t n) {
    for (uint64_t i = 0; i < n; ++i) read(type);
  }
  std::string where() const { return at_line(name_, tokens_.line()); }

 private:
  Tokens tokens_;
  const std::string& name_;
};

class PlyBinaryReader {
 public:
  PlyBinaryReader(std::string_view bytes, size_t offset, bool big_endian, const std::string& name)
      : bytes_(bytes),
        pos_(offset),
        swap_(big_endian != (std::endian::native == std::endian::big)),
        name_(name) {}

  double read(PlyType type) {
    const size_t n = ply_size(type);
    if (bytes_.size() - pos_ < n) {
      fail(Code::kTruncated, where(), "file ends inside the element data");
    }
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, n);
    if (swap_) std::reverse(b, b + n);
    pos_ += n;
    switch (type) {
      case PlyType::kInt8:
        return as<int8_t>(b);
      case PlyType::kUint8:
        return as<uint8_t>(b);
      case PlyType::kInt16:
        return as<int16_t>(b);
      case PlyType::kUint16:
        return as<uint16_t>(b);
      case PlyType::kInt32:
        return as<int32_t>(b);
      case PlyType::kUint32:
        return as<uint32_t>(b);
      case PlyType::kFloat32:
        return as<float>(b);
      case PlyType::kFloat64:
        return as<double>(b);
    }
    return 0;
  }
  void skip(PlyType type, uint64_t n) {
    if (n > (bytes_.size() - pos_) / ply_size(type)) {
      fail(Code::kTruncated, where(),
           "list of " + std::to_string(n) + " entries runs past the end");
    }
    pos_ += n * ply_size(type);
  }
  std::string where() const { return at_byte(name_, pos_); }

 private:
  template <class T>
  static double as(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  }

  std::string_view bytes_;
  size_t pos_;
  bool swap_;
  const std::string& name_;
};

template <class Reader>
void read_ply_body(Reader& in, const PlyHeader& h, TriangleMesh& mesh) {
  for (const PlyElement& e : h.elements) {
    if (e.properties.empty()) continue;  // nothing to read, however large the count
    const bool is_vertex = e.name == "vertex";
    for (uint64_t item = 0; item < e.count; ++item) {
      Vec3 p(0, 0, 0);
      for (const PlyProperty& prop : e.properties) {
        if (!prop.is_list) {
          const double v = in.read(prop.type);
          if (prop.axis < 0) continue;
          if (!std::isfinite(v)) {
            fail(Code::kNonFinite, in.where(),
                 "vertex " + std::to_string(item) + " has a non-finite coordinate");
          }
          p[prop.axis] = v;
          continue;
        }
        const double count = in.read(prop.count_type);
        if (!(count >= 0 && count <= double(kMaxVertices) && count == std::floor(count))) {
          fail(Code::kMalformed, in.where(), "bad list count " + number_text(count));
        }
        const auto n = static_cast<uint64_t>(count);
        if (!prop.is_face_indices) {
          in.skip(prop.type, n);
          continue;
        }
        const auto face = [item] { return "face " + std::to_string(item); };
        if (n < 3) {
          fail(Code::kMalformed, in.where(),
               face() + " has " + std::to_string(n) + " corners, needs at least 3");
        }
        Fan fan(mesh.triangles);
        for (uint64_t k = 0; k < n; ++k) {
          const double v = in.read(prop.type);
          if (v != std::floor(v)) {
            fail(Code::kMalformed, in.where(), face() + ": bad index " + number_text(v));
          }
          if (v < 0 || v >= double(h.vertex_count)) {
            fail(Code::kOutOfRange, in.where(),
                 face() + ": index " + number_text(v) + " out of range (" +
                     std::to_string(h.vertex_count) + " vertices)");
          }
          fan.add(static_cast<uint32_t>(v));
        }
      }
      if (is_vertex) mesh.positions.push_back(p);
    }
  }
}

}  // namespace

TriangleMesh read_ply(std::string_view bytes, const std::string& name) {
  PlyHeader h = parse_ply_header(bytes, name);
  lay_out_ply(h, bytes, name);
  TriangleMesh mesh;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex") mesh.positions.reserve(e.count);
    if (e.name == "face") mesh.triangles.reserve(e.count);
  }
  if (h.format == PlyFormat::kAscii) {
    PlyAsciiReader in(bytes.substr(h.body_offset), h.body_line, name);
    read_ply_body(in, h, mesh);
  } else {
    PlyBinaryReader in(bytes, h.body_offset, h.format == PlyFormat::kBigEndian, name);
    read_ply_body(in, h, mesh);
  }
  return mesh;
}

// -----------------------------------------------------------------------------------------------
// STL

namespace {

// Welds corners by exact bit pattern, in first-seen order; 0.0 and -0.0 stay apart.
class Welder {
 public:
  explicit Welder(TriangleMesh& mesh) : mesh_(mesh) {}

  template <class Where>
  uint32_t add(const Vec3& p, const Where& where) {
    const Key key{std::bit_cast<uint64_t>(p[0]), std::bit_cast<uint64_t>(p[1]),
                  std::bit_cast<uint64_t>(p[2])};
    const auto [it, inserted] =
        map_.try_emplace(key, static_cast<uint32_t>(mesh_.positions.size()));
    if (inserted) {
      if (mesh_.positions.size() >= kMaxVertices) {
        fail(Code::kTooLarge, where(), "more than 2^32-1 vertices");
      }
      mesh_.positions.push_back(p);
    }
    return it->second;
  }
  void reserve(size_t n) { map_.reserve(n); }

 private:
  using Key = std::array<uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0;
      for (uint64_t x : k) h = (h ^ x) * 0x9E3779B97F4A7C15ull, h ^= h >> 29;
      return static_cast<size_t>(h);
    }
  };
  TriangleMesh& mesh_;
  std::unordered_map<Key, uint32_t, Hash> map_;
};

uint32_t load_le32(const char* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

TriangleMesh read_binary_stl(std::string_view bytes, uint32_t n, const std::string& name) {
  TriangleMesh mesh;
  Welder welder(mesh);
  mesh.triangles.reserve(n);
  welder.reserve(n);  // closed meshes have about half as many vertices as triangles
  for (uint32_t t = 0; t < n; ++t) {
    const size_t offset = 84 + 50 * size_t{t};
    Triangle tri;
    for (int c = 0; c < 3; ++c) {
      Vec3 p;
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] = std::bit_cast<float>(load_le32(bytes.data() + offset + 12 * (c + 1) + 4 * axis));
      }
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        fail(Code::kNonFinite, at_byte(name, offset),
             "triangle " + std::to_string(t) + " vertex " + std::to_string(c) +
                 " has a non-finite coordinate");
      }
      tri[c] = welder.add(p, [&] { return at_byte(name, offset); });
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

TriangleMesh read_ascii_stl(std::string_view bytes, const std::string& name) {
  TriangleMesh mesh;
  Welder welder(mesh);
  Tokens in(bytes, 1);
  const auto where = [&] { return at_line(name, in.line()); };
  const auto expect = [&](std::string_view word, std::string_view found) {
    if (!iequals(found, word)) {
      fail(found.empty() ? Code::kTruncated : Code::kMalformed, where(),
           "expected '" + std::string(word) + "', found " +
               (found.empty() ? "the end of the file" : quoted(found)));
    }
  };
  expect("solid", in.next());
  in.skip_line();  // the solid's name
  for (size_t facet = 0;; ++facet) {
    std::string_view t = in.next();
    if (iequals(t, "endsolid")) {
      in.skip_line();
      if ((t = in.next()).empty()) break;
      expect("solid", t);  // another solid follows
      in.skip_line();
      t = in.next();
    }
    if (t.empty()) fail(Code::kTruncated, where(), "file ends without 'endsolid'");
    expect("facet", t);
    expect("normal", in.next());
    for (int k = 0; k < 3; ++k) {
      double unused = 0;
      const std::string_view v = in.next();
      if (parse_double(v, unused) == Number::kBad) {
        fail(Code::kMalformed, where(), "bad normal " + quoted(v));
      }
    }
    expect("outer", in.next());
    expect("loop", in.next());
    Fan fan(mesh.triangles);
    size_t corners = 0;
    while (iequals(t = in.next(), "vertex")) {
      Vec3 p;
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] = parse_coordinate(in.next(), "facet", facet, where);
      }
      fan.add(welder.add(p, where));
      ++corners;
    }
    expect("endloop", t);
    if (corners < 3) {
      fail(Code::kMalformed, where(),
           "facet " + std::to_string(facet) + " has " + std::to_string(corners) +
               " vertices, needs 3");
    }
    expect("endfacet", in.next());
  }
  return mesh;
}

}  // namespace

TriangleMesh read_stl(std::string_view bytes, const std::string& name) {
  const uint32_t n = bytes.size() >= 84 ? load_le32(bytes.data() + 80) : 0;
  const uint64_t expected = 84 + 50 * uint64_t{n};
  if (bytes.size() >= 84 && bytes.size() == expected) return read_binary_stl(bytes, n, name);
  const size_t start = std::find_if_not(bytes.begin(), bytes.end(), is_space) - bytes.begin();
  if (bytes.substr(start).starts_with("solid")) {
    try {
      return read_ascii_stl(bytes, name);
    } catch (const InputError& e) {
      // Many binary STLs start their header with "solid"; say so when the size rules them out.
      if (bytes.size() < 84) throw;
      throw InputError(e.code(), std::string(e.what()) +
                                     " (nor is it a binary STL: " + std::to_string(n) +
                                     " triangles need " + std::to_string(expected) +
                                     " bytes, the file has " + std::to_string(bytes.size()) + ")");
    }
  }
  if (bytes.size() < 84) {
    fail(Code::kTruncated, name, "too short for a binary STL (84-byte header)");
  }
  fail(bytes.size() < expected ? Code::kTruncated : Code::kMalformed, at_byte(name, 80),
       "binary STL declares " + std::to_string(n) + " triangles (" + std::to_string(expected) +
           " bytes) but the file has " + std::to_string(bytes.size()) + " bytes");
}

// -----------------------------------------------------------------------------------------------
// Writers

namespace {

// 17 significant digits always read back to the same double; to_chars ignores the locale.
void append_number(std::string& out, double v) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr);
}

void append_number(std::string& out, uint64_t v) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

void append_le(std::string& out, uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

void append_xyz(std::string& out, const Vec3& p) {
  for (int axis = 0; axis < 3; ++axis) {
    if (axis > 0) out.push_back(' ');
    append_number(out, p[axis]);
  }
  out.push_back('\n');
}

}  // namespace

std::string write_obj(const TriangleMesh& mesh) {
  std::string out;
  out.reserve(mesh.positions.size() * 60 + mesh.triangles.size() * 24);
  for (const Vec3& p : mesh.positions) {
    out += "v ";
    append_xyz(out, p);
  }
  for (const Triangle& t : mesh.triangles) {
    out.push_back('f');
    for (uint32_t v : t) {
      out.push_back(' ');
      append_number(out, uint64_t{v} + 1);
    }
    out.push_back('\n');
  }
  return out;
}

std::string write_off(const TriangleMesh& mesh) {
  std::string out = "OFF\n";
  out.reserve(mesh.positions.size() * 60 + mesh.triangles.size() * 24);
  append_number(out, uint64_t{mesh.positions.size()});
  out.push_back(' ');
  append_number(out, uint64_t{mesh.triangles.size()});
  out += " 0\n";
  for (const Vec3& p : mesh.positions) append_xyz(out, p);
  for (const Triangle& t : mesh.triangles) {
    out.push_back('3');
    for (uint32_t v : t) {
      out.push_back(' ');
      append_number(out, uint64_t{v});
    }
    out.push_back('\n');
  }
  return out;
}

std::string write_ply(const TriangleMesh& mesh) {
  assert(mesh.positions.size() <= uint64_t{std::numeric_limits<int32_t>::max()});
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment written by nonobtuse\nelement vertex " +
      std::to_string(mesh.positions.size()) +
      "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
      std::to_string(mesh.triangles.size()) +
      "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + mesh.positions.size() * 24 + mesh.triangles.size() * 13);
  for (const Vec3& p : mesh.positions) {
    for (int axis = 0; axis < 3; ++axis) append_le(out, std::bit_cast<uint64_t>(p[axis]), 8);
  }
  for (const Triangle& t : mesh.triangles) {
    out.push_back(3);
    for (uint32_t v : t) append_le(out, v, 4);
  }
  return out;
}

std::string write_stl(const TriangleMesh& mesh) {
  assert(mesh.triangles.size() <= uint64_t{std::numeric_limits<uint32_t>::max()});
  std::string out = "binary STL written by nonobtuse";
  out.resize(80, ' ');
  out.reserve(84 + 50 * mesh.triangles.size());
  append_le(out, mesh.triangles.size(), 4);
  const auto put = [&](const Vec3& v) {
    for (int axis = 0; axis < 3; ++axis) {
      append_le(out, std::bit_cast<uint32_t>(static_cast<float>(v[axis])), 4);
    }
  };
  for (const Triangle& t : mesh.triangles) {
    assert(t[0] < mesh.positions.size() && t[1] < mesh.positions.size() &&
           t[2] < mesh.positions.size());
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    Vec3 normal = (b - a) % (c - a);
    const double length = normal.norm();
    put(length > 0 ? normal / length : Vec3(0, 0, 0));
    put(a);
    put(b);
    put(c);
    append_le(out, 0, 2);
  }
  return out;
}

}  // namespace nonobtuse
