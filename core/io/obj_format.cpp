// OBJ as written by most tools; there is no formal specification beyond Wavefront's appendix.
//
// Hostile-input policy (all simple formats): every loop either consumes input or ends, and every
// failure is an InputError naming the file and the line.
#include "io/obj_format.h"

#include "io/format_support.h"

#include <vector>

namespace nonobtuse {

using namespace io_format;

namespace {

// Resolves the vertex part of one OBJ corner ("i", "i/t", "i//n", "i/t/n") to a 0-based index.
// Positive indices above the current count are allowed (forward references) and checked once the
// file is read.
template <class Where>
uint64_t obj_vertex(std::string_view text, std::string_view token, uint64_t vertex_count,
                    size_t face, const Where& where) {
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

// The texcoord or normal references of the corners, kept per triangle corner. Unlike a bad vertex
// index, a bad reference or value leaves the geometry intact: it drops that kind (values and
// references, with a warning) instead of refusing the file.
class CornerRefs {
 public:
  CornerRefs(const char* kind, const std::string& name, std::vector<uint32_t>* out)
      : kind_(kind), name_(name), out_(out) {}

  // The 0-based index that `text` (the t or n part of a corner) names, or CornerAttributes::kNone
  // for an empty part, when not keeping this kind, or after dropping it for a bad index.
  uint32_t resolve(std::string_view text, uint64_t defined, size_t face, size_t line) {
    if (text.empty() || !out_) return CornerAttributes::kNone;
    int64_t i = 0;
    if (parse_int(text, i) == std::errc()) {
      uint64_t v = kBad;
      if (i > 0 && uint64_t(i) < kMaxVertices) v = uint64_t(i) - 1;
      if (i < 0 && uint64_t(-(i + 1)) < defined) v = defined - uint64_t(-(i + 1)) - 1;
      if (v != kBad) {
        if (v >= max_) max_ = v + 1, max_line_ = line, max_face_ = face;
        return static_cast<uint32_t>(v);
      }
    }
    drop(line, "face " + std::to_string(face) + ": " + kind_ + " index " + quoted(text) +
                   " is no valid index (" + std::to_string(defined) + " defined so far)");
    return CornerAttributes::kNone;
  }

  // Appends one triangle's references; the list starts (filled with kNone for the triangles
  // before) at the first triangle that has one.
  void add(uint32_t a, uint32_t b, uint32_t c, size_t triangles_before) {
    if (!out_) return;
    if (out_->empty()) {
      constexpr uint32_t kNone = CornerAttributes::kNone;
      if (a == kNone && b == kNone && c == kNone) return;
      out_->assign(3 * triangles_before, kNone);
    }
    out_->insert(out_->end(), {a, b, c});
  }

  // Forward references must exist once the file is read.
  void finish(uint64_t defined) {
    if (out_ && max_ > defined) {
      drop(max_line_, "face " + std::to_string(max_face_) + ": " + kind_ + " index " +
                          std::to_string(max_) + " out of range (the file has " +
                          std::to_string(defined) + ")");
    }
  }

  void drop(size_t line, const std::string& why) {
    if (!out_) return;
    out_->clear();
    out_ = nullptr;
    warning = at_line(name_, line) + ": " + why + "; the " + kind_ + "s are dropped";
  }
  bool is_kept() const { return out_ != nullptr; }

  std::string warning;  // why this kind was dropped, if it was

 private:
  static constexpr uint64_t kBad = ~uint64_t{0};

  const char* kind_;
  const std::string& name_;
  std::vector<uint32_t>* out_;
  uint64_t max_ = 0;  // 1 + the largest index referenced
  size_t max_line_ = 0, max_face_ = 0;
};

// The values of a `vt u [v [w]]` or `vn x y z` line, as written (missing ones stay 0); false
// unless they are all finite numbers and as many as the statement needs.
bool parse_corner_value(const std::vector<std::string_view>& tokens, bool is_texcoord,
                        double (&value)[3]) {
  const size_t given = std::min<size_t>(tokens.size() - 1, 3);
  bool ok = is_texcoord ? given >= 1 : given == 3;
  for (size_t i = 0; ok && i < given; ++i) {
    ok = parse_double(tokens[i + 1], value[i]) == Number::kOk;
  }
  return ok;
}

// One corner of the face being read.
struct ObjCorner {
  uint32_t v, t, n;
};

TriangleMesh read_obj_impl(std::string_view bytes, const std::string& name,
                           CornerAttributes* attributes, std::vector<std::string>* warnings) {
  TriangleMesh mesh;
  Lines lines(bytes);
  std::vector<std::string_view> tokens;
  std::vector<ObjCorner> corners;  // of one face, reused
  std::string_view line;
  size_t face = 0;  // 1-based like OBJ's indices
  uint64_t max_index = 0;
  size_t max_line = 0, max_face = 0;
  CornerRefs texcoord_refs("texcoord", name, attributes ? &attributes->corner_texcoords : nullptr);
  CornerRefs normal_refs("normal", name, attributes ? &attributes->corner_normals : nullptr);
  uint64_t texcoords = 0, normals = 0;  // defined so far, also when not kept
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
      corners.clear();
      for (size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view token = tokens[k];
        const size_t slash = token.find('/');
        const std::string_view vertex_text = token.substr(0, slash);
        const uint64_t v = obj_vertex(vertex_text, token, mesh.positions.size(), face, where);
        if (v >= max_index) max_index = v + 1, max_line = lines.number(), max_face = face;
        ObjCorner c{static_cast<uint32_t>(v), CornerAttributes::kNone, CornerAttributes::kNone};
        if (slash != std::string_view::npos) {
          const std::string_view rest = token.substr(slash + 1);
          const size_t second = rest.find('/');
          c.t = texcoord_refs.resolve(rest.substr(0, second), texcoords, face, lines.number());
          if (second != std::string_view::npos) {
            c.n = normal_refs.resolve(rest.substr(second + 1), normals, face, lines.number());
          }
        }
        corners.push_back(c);
      }
      // Fan (corner 0, k, k+1), the same split for positions and their references.
      for (size_t k = 1; k + 1 < corners.size(); ++k) {
        const ObjCorner &a = corners[0], &b = corners[k], &c = corners[k + 1];
        texcoord_refs.add(a.t, b.t, c.t, mesh.triangles.size());
        normal_refs.add(a.n, b.n, c.n, mesh.triangles.size());
        mesh.triangles.push_back({a.v, b.v, c.v});
      }
    } else if (tokens[0] == "vt" || tokens[0] == "vn") {
      const bool is_texcoord = tokens[0] == "vt";
      uint64_t& defined = is_texcoord ? texcoords : normals;
      ++defined;
      CornerRefs& refs = is_texcoord ? texcoord_refs : normal_refs;
      if (!refs.is_kept()) continue;
      double value[3] = {0, 0, 0};
      if (!parse_corner_value(tokens, is_texcoord, value)) {
        refs.drop(lines.number(), std::string(is_texcoord ? "texcoord " : "normal ") +
                                      std::to_string(defined) + " is no " +
                                      (is_texcoord ? "1 to 3" : "3") + " finite numbers");
      } else if (is_texcoord) {
        attributes->texcoords.push_back({value[0], value[1], value[2]});
      } else {
        attributes->normals.emplace_back(value[0], value[1], value[2]);
      }
    }
  }
  if (max_index > mesh.positions.size()) {
    fail(Code::kOutOfRange, at_line(name, max_line),
         "face " + std::to_string(max_face) + ": index " + std::to_string(max_index) +
             " out of range (the file has " + std::to_string(mesh.positions.size()) + " vertices)");
  }
  if (attributes) {
    texcoord_refs.finish(texcoords);
    normal_refs.finish(normals);
    if (!texcoord_refs.is_kept()) attributes->texcoords.clear();
    if (!normal_refs.is_kept()) attributes->normals.clear();
    for (const CornerRefs* refs : {&texcoord_refs, &normal_refs}) {
      if (!refs->warning.empty()) warnings->push_back(refs->warning);
    }
  }
  return mesh;
}

}  // namespace

TriangleMesh read_obj(std::string_view bytes, const std::string& name) {
  return read_obj_impl(bytes, name, nullptr, nullptr);
}

TriangleMesh read_obj_with_attributes(std::string_view bytes, const std::string& name,
                                      CornerAttributes& attributes,
                                      std::vector<std::string>& warnings) {
  attributes = {};
  return read_obj_impl(bytes, name, &attributes, &warnings);
}

std::string write_obj(const TriangleMesh& mesh) {
  return write_obj(mesh, VertexAttributes{});
}

std::string write_obj(const TriangleMesh& mesh, const VertexAttributes& attributes) {
  const AttributeChannel* uv = attributes.find("TEXCOORD_0");
  const AttributeChannel* normal = attributes.find("NORMAL");
  if (uv && uv->components != 2) uv = nullptr;
  if (normal && normal->components != 3) normal = nullptr;
  if (attributes.corners.size() != mesh.triangles.size()) uv = normal = nullptr;
  std::string out;
  out.reserve(mesh.positions.size() * 60 + mesh.triangles.size() * 24 +
              attributes.size() * ((uv ? 40 : 0) + (normal ? 60 : 0)));
  for (const Vec3& p : mesh.positions) {
    out += "v ";
    append_xyz(out, p);
  }
  for (size_t a = 0; uv && a < attributes.size(); ++a) {
    out += "vt ";
    append_number(out, uv->values[2 * a]);
    out.push_back(' ');
    append_number(out, 1 - uv->values[2 * a + 1]);
    out.push_back('\n');
  }
  for (size_t a = 0; normal && a < attributes.size(); ++a) {
    out += "vn ";
    append_xyz(out, {normal->values[3 * a], normal->values[3 * a + 1], normal->values[3 * a + 2]});
  }
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    out.push_back('f');
    for (int k = 0; k < 3; ++k) {
      out.push_back(' ');
      append_number(out, uint64_t{mesh.triangles[f][k]} + 1);
      if (!uv && !normal) continue;
      const uint64_t a = uint64_t{attributes.corners[f][k]} + 1;
      out.push_back('/');
      if (uv) append_number(out, a);
      if (normal) {
        out.push_back('/');
        append_number(out, a);
      }
    }
    out.push_back('\n');
  }
  return out;
}

}  // namespace nonobtuse
