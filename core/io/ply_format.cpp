// PLY after Paul Bourke's description of Greg Turk's format.
#include "io/ply_format.h"

#include "io/format_support.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {

using namespace io_format;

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

// The largest value of an unsigned integer type, which a writer that stores -1 in it leaves;
// 0 for the signed and floating-point types.
double unsigned_all_ones(PlyType t) {
  switch (t) {
    case PlyType::kUint8:
      return 255;
    case PlyType::kUint16:
      return 65535;
    case PlyType::kUint32:
      return 4294967295.0;
    default:
      return 0;
  }
}

// What the reader does with a property: nothing (skip it), a vertex coordinate, or the index list
// of a face or of a triangle strip.
enum class PlyRole : uint8_t {
  kSkip,
  kAxis,
  kFaceIndices,
  kStripIndices,
  kNormal,    // axis: 0, 1, 2
  kColour,    // axis: 0..3 for red, green, blue, alpha
  kTexcoord,  // axis: 0, 1 for u, v
};

struct PlyProperty {
  std::string_view name;
  PlyType type = PlyType::kFloat32;  // of the value, or of the list entries
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  PlyRole role = PlyRole::kSkip;
  int axis = -1;  // 0, 1, 2 for vertex x, y, z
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
  bool has_vertex = false, has_face = false, has_strips = false;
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
        it->role = PlyRole::kAxis;
        it->axis = axis;
      }
    } else if (e.name == "face" || e.name == "tristrips") {
      const bool is_face = e.name == "face";
      bool& seen = is_face ? has_face : has_strips;
      if (seen) {
        fail(Code::kMalformed, name,
             "PLY header declares two " + std::string(e.name) + " elements");
      }
      seen = true;
      auto it = std::find_if(e.properties.begin(), e.properties.end(), [](const PlyProperty& p) {
        return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
      });
      if (it == e.properties.end()) {
        fail(Code::kMalformed, name, std::string(e.name) + " element has no vertex_indices list");
      }
      it->role = is_face ? PlyRole::kFaceIndices : PlyRole::kStripIndices;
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

// Decodes one triangle strip entry by entry. Triangle j of a strip is (s[j], s[j+1], s[j+2]) with
// every odd one flipped, so that all keep the first one's orientation; the parity restarts with
// each strip. Triangles with a repeated index are the zero-area joints strippers use to turn
// corners or swap parity: they are skipped, but still count for the parity.
class Strip {
 public:
  explicit Strip(std::vector<Triangle>& out) : out_(out) {}
  void restart() { count_ = 0; }
  void add(uint32_t v) {
    if (count_ >= 2 && a_ != b_ && b_ != v && a_ != v) {
      out_.push_back(count_ % 2 == 0 ? Triangle{a_, b_, v} : Triangle{b_, a_, v});
    }
    a_ = b_;
    b_ = v;
    ++count_;
  }

 private:
  std::vector<Triangle>& out_;
  uint32_t a_ = 0, b_ = 0;
  uint64_t count_ = 0;  // entries of the current strip so far
};

template <class Reader>
void read_ply_body(Reader& in, const PlyHeader& h, TriangleMesh& mesh, PlyVertexData* data) {
  for (const PlyElement& e : h.elements) {
    if (e.properties.empty()) continue;  // nothing to read, however large the count
    const bool is_vertex = e.name == "vertex";
    for (uint64_t item = 0; item < e.count; ++item) {
      Vec3 p(0, 0, 0);
      for (const PlyProperty& prop : e.properties) {
        if (!prop.is_list) {
          const double v = in.read(prop.type);
          if (prop.role == PlyRole::kSkip) continue;
          if (prop.role == PlyRole::kNormal) {
            data->normals[item][prop.axis] = v;
            continue;
          }
          if (prop.role == PlyRole::kColour) {
            data->colours[item][static_cast<size_t>(prop.axis)] = v;
            continue;
          }
          if (prop.role == PlyRole::kTexcoord) {
            data->texcoords[item][static_cast<size_t>(prop.axis)] = v;
            continue;
          }
          if (!std::isfinite(v)) {
            fail(Code::kNonFinite, in.where(),
                 "vertex " + std::to_string(item) + " has a non-finite coordinate");
          }
          p[prop.axis] = v;
          continue;
        }
        // Counts and indices of a floating-point type are fine as long as they are whole.
        const double count = in.read(prop.count_type);
        if (!(count >= 0 && count <= double(kMaxVertices) && count == std::floor(count))) {
          fail(Code::kMalformed, in.where(), "bad list count " + number_text(count));
        }
        const auto n = static_cast<uint64_t>(count);
        if (prop.role == PlyRole::kSkip || prop.role == PlyRole::kAxis) {
          in.skip(prop.type, n);
          continue;
        }
        const bool is_strip = prop.role == PlyRole::kStripIndices;
        const auto what = [&] { return std::string(e.name) + " " + std::to_string(item); };
        if (!is_strip && n < 3) {
          fail(Code::kMalformed, in.where(),
               what() + " has " + std::to_string(n) + " corners, needs at least 3");
        }
        // -1 restarts a strip; a writer that stored it in an unsigned type left the type's
        // largest value, which is a restart too unless it is a real vertex index.
        const double all_ones = unsigned_all_ones(prop.type);
        const bool all_ones_restarts = all_ones > 0 && all_ones >= double(h.vertex_count);
        Fan fan(mesh.triangles);
        Strip strip(mesh.triangles);
        for (uint64_t k = 0; k < n; ++k) {
          const double v = in.read(prop.type);
          if (v != std::floor(v)) {
            fail(Code::kMalformed, in.where(), what() + ": bad index " + number_text(v));
          }
          if (is_strip && (v == -1 || (all_ones_restarts && v == all_ones))) {
            strip.restart();
            continue;
          }
          if (v < 0 || v >= double(h.vertex_count)) {
            fail(Code::kOutOfRange, in.where(),
                 what() + ": index " + number_text(v) + " out of range (" +
                     std::to_string(h.vertex_count) + " vertices)");
          }
          if (is_strip) {
            strip.add(static_cast<uint32_t>(v));
          } else {
            fan.add(static_cast<uint32_t>(v));
          }
        }
      }
      if (is_vertex) mesh.positions.push_back(p);
    }
  }
}

// Per-vertex data by the names writers use (Stanford's tools, MeshLab, Open3D, photogrammetry
// exporters): each set of names is one kind, read only when the element has all of its
// required names (alpha is optional).
struct VertexDataNames {
  PlyRole role;
  std::string_view kind;
  std::vector<std::array<std::string_view, 4>> sets;  // per axis; "" for an optional one absent
  int required;                                       // axes every set must have
};

const std::array<VertexDataNames, 3>& vertex_data_names() {
  static const std::array<VertexDataNames, 3> names = {{
      {PlyRole::kColour,
       "colours",
       {{"red", "green", "blue", "alpha"},
        {"r", "g", "b", "a"},
        {"diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"}},
       3},
      {PlyRole::kNormal,
       "normals",
       {{"nx", "ny", "nz", ""}, {"normal_x", "normal_y", "normal_z", ""}},
       3},
      {PlyRole::kTexcoord,
       "texture coordinates",
       {{"u", "v", "", ""},
        {"s", "t", "", ""},
        {"texture_u", "texture_v", "", ""},
        {"texture_s", "texture_t", "", ""},
        {"texcoord_u", "texcoord_v", "", ""}},
       2},
  }};
  return names;
}

// Marks the vertex element's scalar properties that hold data `data` asks for, and returns the
// kinds it has but does not read (a set with an axis missing, or no `data`).
std::vector<std::string> lay_out_vertex_data(PlyHeader& h, PlyVertexData* data) {
  std::vector<std::string> unread;
  for (PlyElement& e : h.elements) {
    if (e.name != "vertex") continue;
    auto find = [&](std::string_view n) {
      return std::find_if(e.properties.begin(), e.properties.end(), [&](const PlyProperty& p) {
        return !n.empty() && !p.is_list && p.name == n && p.role == PlyRole::kSkip;
      });
    };
    for (const VertexDataNames& kind : vertex_data_names()) {
      bool read = false, seen = false;
      for (const auto& set : kind.sets) {
        int found = 0;
        for (int a = 0; a < kind.required; ++a) found += find(set[a]) != e.properties.end();
        seen |= found > 0;
        if (read || found < kind.required || !data) continue;
        for (int a = 0; a < 4; ++a) {
          auto it = find(set[a]);
          if (it == e.properties.end()) continue;
          it->role = kind.role;
          it->axis = a;
          if (kind.role == PlyRole::kColour)
            data->colour_components = std::max(data->colour_components, a + 1);
        }
        read = true;
      }
      if (seen && !read) unread.emplace_back(kind.kind);
      if (read) {
        if (kind.role == PlyRole::kColour) data->colours.resize(e.count, {0, 0, 0, 1});
        if (kind.role == PlyRole::kNormal) data->normals.resize(e.count, Vec3(0, 0, 0));
        if (kind.role == PlyRole::kTexcoord) data->texcoords.resize(e.count, {0, 0, 0});
      }
    }
  }
  return unread;
}

// The largest value of an integer type (what full intensity is in it).
double colour_range(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
      return 127;
    case PlyType::kInt16:
      return 32767;
    case PlyType::kInt32:
      return 2147483647.0;
    default:
      return unsigned_all_ones(t);
  }
}

// Integer colours as the fraction of their type's range (0-255 for uchar, 0-65535 for ushort);
// float colours as they are, unless a value over 1 says the file wrote 0-255 in floats.
void normalise_colours(const PlyHeader& h, PlyVertexData& data) {
  if (data.colours.empty()) return;
  for (const PlyElement& e : h.elements) {
    if (e.name != "vertex") continue;
    bool any_float = false;
    double float_max = 0;
    for (const PlyProperty& p : e.properties) {
      if (p.role != PlyRole::kColour) continue;
      const double range = colour_range(p.type);
      const bool is_float = p.type == PlyType::kFloat32 || p.type == PlyType::kFloat64;
      any_float |= is_float;
      for (auto& c : data.colours) {
        double& v = c[static_cast<size_t>(p.axis)];
        if (is_float) {
          float_max = std::max(float_max, v);
        } else {
          v /= range;
        }
      }
    }
    if (any_float && float_max > 1) {
      for (const PlyProperty& p : e.properties) {
        if (p.role != PlyRole::kColour) continue;
        if (p.type != PlyType::kFloat32 && p.type != PlyType::kFloat64) continue;
        for (auto& c : data.colours) c[static_cast<size_t>(p.axis)] /= 255.0;
      }
    }
    for (auto& c : data.colours)
      for (double& v : c) v = std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0);
  }
}

TriangleMesh read_ply_impl(std::string_view bytes, const std::string& name, PlyVertexData* data) {
  PlyHeader h = parse_ply_header(bytes, name);
  lay_out_ply(h, bytes, name);
  if (data) *data = {};
  std::vector<std::string> unread = lay_out_vertex_data(h, data);
  if (data) data->unread = std::move(unread);
  TriangleMesh mesh;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex") mesh.positions.reserve(e.count);
    if (e.name == "face") mesh.triangles.reserve(e.count);
  }
  if (h.format == PlyFormat::kAscii) {
    PlyAsciiReader in(bytes.substr(h.body_offset), h.body_line, name);
    read_ply_body(in, h, mesh, data);
  } else {
    PlyBinaryReader in(bytes, h.body_offset, h.format == PlyFormat::kBigEndian, name);
    read_ply_body(in, h, mesh, data);
  }
  if (data) normalise_colours(h, *data);
  return mesh;
}

}  // namespace

TriangleMesh read_ply(std::string_view bytes, const std::string& name) {
  return read_ply_impl(bytes, name, nullptr);
}

TriangleMesh read_ply(std::string_view bytes, const std::string& name, PlyVertexData& data) {
  return read_ply_impl(bytes, name, &data);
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

}  // namespace nonobtuse
