// Helpers shared by the tests of the simple formats (test_obj_format.cpp, test_off_format.cpp,
// test_ply_format.cpp, test_stl_format.cpp, test_simple_formats.cpp).
#pragma once

#include "fixtures.h"
#include "io/obj_format.h"
#include "mesh/input_error.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse::test {

using Reader = TriangleMesh (*)(std::string_view, const std::string&);

// Positions compared by bit pattern, so -0.0 vs 0.0 or a rounding difference fails.
inline void expect_bit_equal(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(std::bit_cast<uint64_t>(a[i][k]), std::bit_cast<uint64_t>(b[i][k]))
          << "vertex " << i << " axis " << k << ": " << a[i][k] << " vs " << b[i][k];
    }
  }
}

inline std::vector<Triangle> tris(std::initializer_list<Triangle> list) {
  return list;
}

// Reads `bytes` expecting an InputError with `code` whose message holds every needle.
inline void expect_error(Reader read, std::string_view bytes, InputErrorCode code,
                         std::initializer_list<std::string_view> needles) {
  try {
    const TriangleMesh mesh = read(bytes, "bad.file");
    ADD_FAILURE() << "no error; got " << mesh.positions.size() << " vertices, "
                  << mesh.triangles.size() << " triangles";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(to_string(e.code()), std::string(to_string(code))) << message;
    EXPECT_NE(message.find("bad.file"), std::string::npos) << message;
    for (std::string_view needle : needles) {
      EXPECT_NE(message.find(needle), std::string::npos)
          << "'" << needle << "' not in: " << message;
    }
  }
}

// Builds binary files with a chosen byte order.
class Bytes {
 public:
  explicit Bytes(std::string header, bool big_endian = false)
      : out_(std::move(header)), swap_(big_endian != (std::endian::native == std::endian::big)) {}
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    if (swap_) std::reverse(b, b + sizeof b);
    out_.append(b, sizeof b);
    return *this;
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
  bool swap_;
};

// spot.obj as read_obj reads it, loaded once for all round trips.
inline const TriangleMesh& spot_obj() {
  static const TriangleMesh spot = read_obj(slurp(shared_mesh("spot.obj")), "spot.obj");
  return spot;
}

// A binary file with float32 positions, a vertex list property, a skipped element and a face
// property after the index list.
inline std::string binary_ply(bool big_endian) {
  const std::string header = std::string("ply\nformat ") +
                             (big_endian ? "binary_big_endian" : "binary_little_endian") +
                             " 1.0\n"
                             "element vertex 4\n"
                             "property float x\nproperty float y\nproperty float z\n"
                             "property list uchar short taglist\n"
                             "property uint16 tag\n"
                             "element material 2\nproperty list int double values\n"
                             "element face 2\n"
                             "property list uchar int vertex_indices\n"
                             "property double weight\n"
                             "end_header\n";
  Bytes b(header, big_endian);
  const float xyz[4][3] = {{0.1f, 0, 0}, {1, 0, 0}, {1, 1, -0.0f}, {0, 1, 3.25e-20f}};
  for (int v = 0; v < 4; ++v) {
    b.put(xyz[v][0]).put(xyz[v][1]).put(xyz[v][2]);
    b.put(uint8_t(v % 2));
    if (v % 2) b.put(int16_t(-7));
    b.put(uint16_t(1000 + v));
  }
  b.put(int32_t(1)).put(2.5).put(int32_t(0));
  b.put(uint8_t(4)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2)).put(int32_t(3)).put(0.5);
  b.put(uint8_t(3)).put(int32_t(3)).put(int32_t(3)).put(int32_t(1)).put(1.5);  // degenerate kept
  return b.str();
}

}  // namespace nonobtuse::test
