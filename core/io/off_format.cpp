// OFF as Geomview's OFF(5) manual page describes it.
#include "io/off_format.h"

#include "io/format_support.h"

#include <vector>

namespace nonobtuse {

using namespace io_format;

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

}  // namespace nonobtuse
