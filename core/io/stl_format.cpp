// STL as 3D Systems' StereoLithography Interface Specification (1989) describes it.
#include "io/stl_format.h"

#include "io/format_support.h"
#include "mesh/weld.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <vector>

namespace nonobtuse {

using namespace io_format;

namespace {

// Welds corners under core/mesh/weld's rule, refusing more vertices than uint32 indices hold.
class Welder {
 public:
  explicit Welder(TriangleMesh& mesh) : positions_(mesh.positions), welder_(mesh.positions) {}

  template <class Where>
  uint32_t add(const Vec3& p, const Where& where) {
    const uint32_t v = welder_.add(p);
    if (positions_.size() > kMaxVertices)
      fail(Code::kTooLarge, where(), "more than 2^32-1 vertices");
    return v;
  }
  void reserve(size_t n) { welder_.reserve(n); }

 private:
  const std::vector<Vec3>& positions_;
  PositionWelder welder_;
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
