// Tests for the STL reader and writer (core/io/stl_format.h): the float32 round trip, ascii and
// binary files, welding under core/mesh/weld's rule, and every bad-input error.
#include "io/stl_format.h"

#include "io/mesh_document.h"
#include "io/obj_format.h"
#include "mesh/weld.h"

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
  ASSERT_EQ(mesh.positions.size(), 4u);              // "0 0 -0" is the point "0 0 0": welded
  EXPECT_EQ(mesh.positions[3], Vec3(0, 1, 0.1));     // ascii values are exact doubles
  EXPECT_FALSE(std::signbit(mesh.positions[0][2]));  // the first occurrence's bits are kept
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {3, 2, 0}}));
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

// One rule for every container: a tetrahedron with a -0.0 coordinate reads to the same mesh from
// an OBJ (shared vertices) and from STLs (corners welded), whichever zero each corner spells.
TEST(SimpleFormatsStl, WeldsLikeTheObjOfTheSameSurfaceWithSignedZeros) {
  const std::string obj =
      "v -0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
      "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";  // corners first seen in vertex order
  const TriangleMesh expected = read_obj(obj, "t.obj");
  ASSERT_TRUE(std::signbit(expected.positions[0][0]));

  // Vertex 1 is spelled "-0 0 0" in its first corner, then "0 -0 0" and "-0 -0 -0".
  const char* const spellings[] = {"-0 0 0", "0 -0 0", "-0 -0 -0", ""};
  const char* const others[] = {"", "1 0 0", "0 1 0", "0 0 1"};
  std::string ascii = "solid t\n";
  std::string header(80, ' ');
  Bytes binary(header);
  binary.put(uint32_t(expected.triangles.size()));
  for (size_t f = 0; f < expected.triangles.size(); ++f) {
    ascii += "facet normal 0 0 0\nouter loop\n";
    binary.put(0.f).put(0.f).put(0.f);
    for (uint32_t v : expected.triangles[f]) {
      ascii += std::string("vertex ") + (v == 0 ? spellings[f] : others[v]) + "\n";
      const Vec3& p = expected.positions[v];
      const float sign = v == 0 && f > 0 && (f % 2) ? -1.f : 1.f;  // -0.0f in every other corner
      binary.put(v == 0 ? sign * 0.f : float(p[0])).put(float(p[1])).put(float(p[2]));
    }
    ascii += "endloop\nendfacet\n";
    binary.put(uint16_t(0));
  }
  ascii += "endsolid t\n";
  std::string first_negative = binary.str();
  const float minus_zero = -0.f;
  std::memcpy(first_negative.data() + 84 + 12, &minus_zero, 4);  // first corner: x = -0.0f

  for (const auto& [name, bytes] :
       {std::pair<const char*, std::string>{"ascii", ascii}, {"binary", first_negative}}) {
    SCOPED_TRACE(name);
    const TriangleMesh stl = read_stl(bytes, "t.stl");
    expect_bit_equal(stl.positions, expected.positions);
    EXPECT_EQ(stl.triangles, expected.triangles);
    // The document readers agree: OBJ keeps its vertices, STL welds to the same mesh.
    const MeshDocument from_stl = read_mesh_bytes(bytes, "t.stl", MeshFormat::kStl);
    const MeshDocument from_obj = read_mesh_bytes(obj, "t.obj", MeshFormat::kObj);
    expect_bit_equal(from_stl.units[0].mesh.positions, from_obj.units[0].mesh.positions);
    EXPECT_EQ(from_stl.units[0].mesh.triangles, from_obj.units[0].mesh.triangles);
  }

  // weld_by_position, which the glTF and Draco readers use, is the same rule.
  TriangleMesh soup;
  for (const Triangle& t : expected.triangles) {
    const uint32_t base = static_cast<uint32_t>(soup.positions.size());
    for (uint32_t v : t) {
      Vec3 p = expected.positions[v];
      if (v == 0 && base > 0) p = Vec3(0.0, -0.0, 0.0);
      soup.positions.push_back(p);
    }
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const TriangleMesh welded = weld_by_position(soup);
  expect_bit_equal(welded.positions, expected.positions);
  EXPECT_EQ(welded.triangles, expected.triangles);
}

}  // namespace
}  // namespace nonobtuse
