// Tests for the STL reader and writer (core/io/stl_format.h): the float32 round trip, ascii and
// binary files, welding under core/mesh/weld's rule, and every bad-input error.
#include "io/stl_format.h"

#include "format_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>

namespace nonobtuse {
namespace {

using namespace test;

TEST(SimpleFormatsStl, RoundTripIsFloat32AndWelded) {
  const std::string bytes = write_stl(spot_obj());
  ASSERT_EQ(bytes.size(), 84 + 50 * spot_obj().triangles.size());
  EXPECT_FALSE(bytes.starts_with("solid"));
  const TriangleMesh back = read_stl(bytes, "spot.stl");

  // Independent expectation: round corners to float32, weld equal ones in first-seen order.
  std::map<std::array<float, 3>, uint32_t> index;
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  for (const Triangle& t : spot_obj().triangles) {
    Triangle out;
    for (int c = 0; c < 3; ++c) {
      const Vec3& p = spot_obj().positions[t[c]];
      const std::array<float, 3> key = {float(p[0]), float(p[1]), float(p[2])};
      auto [it, inserted] = index.try_emplace(key, uint32_t(positions.size()));
      if (inserted) positions.push_back(Vec3(key[0], key[1], key[2]));
      out[c] = it->second;
    }
    triangles.push_back(out);
  }
  expect_bit_equal(back.positions, positions);
  EXPECT_EQ(back.triangles, triangles);
  EXPECT_EQ(back.positions.size(), 2930u);  // spot: every vertex used, no float32 collisions
}

TEST(SimpleFormatsStl, AsciiWeldsAndAcceptsSeveralSolids) {
  const std::string stl =
      "solid square made by hand\n"
      "  facet normal 0 0 1\n    outer loop\n"
      "      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 1 0\n"
      "    endloop\n  endfacet\n"
      "  FACET NORMAL 0 0 1\n    OUTER LOOP\n"
      "      VERTEX 0 0 0\n      VERTEX 1 1 0\n      VERTEX 0 1 0.1\n"
      "    ENDLOOP\n  ENDFACET\n"
      "endsolid square\n"
      "solid second\n"
      "facet normal nan nan nan\nouter loop\n"
      "vertex 0 1 0.1\nvertex 1 1 0\nvertex 0 0 -0\n"
      "endloop\nendfacet\nendsolid\n";
  const TriangleMesh mesh = read_stl(stl, "a.stl");
  ASSERT_EQ(mesh.positions.size(), 5u);  // -0 is a different bit pattern from 0: not welded
  EXPECT_EQ(mesh.positions[3], Vec3(0, 1, 0.1));  // ascii values are exact doubles
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {3, 2, 4}}));
}

TEST(SimpleFormatsStl, BinaryEvenWhenTheHeaderSaysSolid) {
  std::string header = "solid but actually binary";
  header.resize(80, ' ');
  Bytes b(header);
  b.put(uint32_t(2));
  const float corners[2][3][3] = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}},
                                  {{0, 0, 0}, {1, 1, 0}, {0, 1, 0.1f}}};
  for (const auto& tri : corners) {
    b.put(0.f).put(0.f).put(1.f);
    for (const auto& c : tri) b.put(c[0]).put(c[1]).put(c[2]);
    b.put(uint16_t(0xBEEF));
  }
  const TriangleMesh mesh = read_stl(b.str(), "b.stl");
  ASSERT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.positions[3][2], double(0.1f));
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}}));

  std::string empty(80, ' ');
  EXPECT_TRUE(read_stl(Bytes(empty).put(uint32_t(0)).str(), "e.stl").empty());
}

TEST(SimpleFormatsStl, BadInput) {
  std::string header(80, 'x');
  Bytes one(header);
  one.put(uint32_t(1));
  for (int k = 0; k < 12; ++k) one.put(k == 7 ? std::numeric_limits<float>::infinity() : 0.f);
  one.put(uint16_t(0));
  expect_error(read_stl, one.str(), InputErrorCode::kNonFinite, {"byte 84", "triangle 0"});
  expect_error(read_stl, one.str().substr(0, 100), InputErrorCode::kTruncated,
               {"1 triangles", "134 bytes"});
  expect_error(read_stl, one.str() + "extra", InputErrorCode::kMalformed, {"1 triangles"});
  expect_error(read_stl, "abc", InputErrorCode::kTruncated, {"84"});

  std::string solid_binary = "solid";
  solid_binary.resize(80, ' ');
  solid_binary = Bytes(solid_binary).put(uint32_t(3)).str() + std::string(60, '\0');
  expect_error(read_stl, solid_binary, InputErrorCode::kTruncated,
               {"endsolid", "binary STL", "3 triangles need 234 bytes"});

  const std::string facet = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  expect_error(read_stl, facet, InputErrorCode::kTruncated, {":6", "endloop"});
  expect_error(read_stl, facet + "endloop\nendfacet\n", InputErrorCode::kMalformed,
               {":6", "facet 0", "2 vertices"});
  expect_error(read_stl, facet + "vertex 0 1 nan\nendloop\nendfacet\nendsolid\n",
               InputErrorCode::kNonFinite, {":6", "facet 0"});
  expect_error(read_stl, facet + "vertex 0 1\nendloop\nendfacet\nendsolid\n",
               InputErrorCode::kMalformed, {":7", "'endloop'"});
  expect_error(read_stl, facet + "vertex 0 1 0\nendloop\nendfacet\n", InputErrorCode::kTruncated,
               {"endsolid"});
  expect_error(read_stl, "solid s\nfacet normal 0 0 1\nouter loop\nendloop\nendfacet\nendsolid\n",
               InputErrorCode::kMalformed, {"0 vertices"});
  expect_error(read_stl, "solid s\nfacet normal a b c\n", InputErrorCode::kMalformed, {"'a'"});
}

}  // namespace
}  // namespace nonobtuse
