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

}  // namespace nonobtuse
