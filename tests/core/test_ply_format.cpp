// Tests for the PLY reader and writer (core/io/ply_format.h): a bit-exact round trip, ascii and
// binary files of both byte orders, and every bad-input error.
#include "io/ply_format.h"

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

TEST(SimpleFormatsPly, RoundTripIsBitExact) {
  const std::string bytes = write_ply(spot_obj());
  EXPECT_TRUE(bytes.starts_with("ply\nformat binary_little_endian 1.0\n"));
  const TriangleMesh back = read_ply(bytes, "spot.ply");
  expect_bit_equal(back.positions, spot_obj().positions);
  EXPECT_EQ(back.triangles, spot_obj().triangles);
}

TEST(SimpleFormatsPly, AsciiWithExtraPropertiesAndElements) {
  const std::string ply =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment made by hand\r\n"
      "obj_info nothing\r\n"
      "element vertex 4\r\n"
      "property uchar red\r\n"
      "property float32 z\r\n"  // order differs from x y z on purpose
      "property list uchar int extra\r\n"
      "property double x\r\n"
      "property int16 y\r\n"
      "element edge 1\r\n"
      "property list uint8 uint32 ends\r\n"
      "element face 2\r\n"
      "property uchar flags\r\n"
      "property list uchar uint vertex_index\r\n"
      "property float quality\r\n"
      "end_header\r\n"
      "255 0.5 2 7 8 0.1 1\r\n"
      "0 -1 0 0.25 -3\r\n"
      "1 1e3 1 9 2 7\r\n"
      "2 0 3 1 2 3 3 4\r\n"
      "2 0 1\r\n"
      "9 4 0 1 2 3 0.5\r\n"
      "9 3 3 2 1 1.5\r\n";
  const TriangleMesh mesh = read_ply(ply, "a.ply");
  ASSERT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.positions[0], Vec3(0.1, 1, 0.5));  // ascii doubles stay exact
  EXPECT_EQ(mesh.positions[1], Vec3(0.25, -3, -1));
  EXPECT_EQ(mesh.positions[2], Vec3(2, 7, 1000));
  EXPECT_EQ(mesh.positions[3], Vec3(3, 4, 0));
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {3, 2, 1}}));
}

TEST(SimpleFormatsPly, BinaryLittleAndBigEndian) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    const TriangleMesh mesh = read_ply(binary_ply(big), "b.ply");
    ASSERT_EQ(mesh.positions.size(), 4u);
    EXPECT_EQ(mesh.positions[0][0], double(0.1f));  // float32 widened exactly
    EXPECT_EQ(mesh.positions[2], Vec3(1, 1, 0));
    EXPECT_TRUE(std::signbit(mesh.positions[2][2]));
    EXPECT_EQ(mesh.positions[3][2], double(3.25e-20f));
    EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {3, 3, 1}}));
  }
}

std::string ply_header(const std::string& format, const std::string& elements) {
  return "ply\nformat " + format + " 1.0\n" + elements + "end_header\n";
}

TEST(SimpleFormatsPly, BadInput) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string le = "binary_little_endian";

  // A huge declared count in a tiny file is refused before reserving.
  std::string huge = ply_header(le, "element vertex 4000000000\n" + xyz + face);
  huge.resize(1024, '\0');
  expect_error(read_ply, huge, InputErrorCode::kTruncated, {"vertex", "4000000000"});
  expect_error(read_ply, ply_header(le, "element vertex 5000000000\n" + xyz),
               InputErrorCode::kTooLarge, {"5000000000"});
  expect_error(read_ply, ply_header("ascii", "element vertex 1000\n" + xyz) + "0 0 0\n",
               InputErrorCode::kTruncated, {"1000"});
  expect_error(read_ply, ply_header(le, face) + std::string(1, '\xff') + std::string(2, '\0'),
               InputErrorCode::kTruncated, {"byte"});

  Bytes ok(ply_header(le, "element vertex 3\n" + xyz + face));
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) ok.put(v);
  const std::string vertices = ok.str();
  expect_error(read_ply, Bytes(vertices).put(uint8_t(3)).put(0).put(1).put(3).str(),
               InputErrorCode::kOutOfRange, {"face 0", "index 3", "3 vertices", "byte"});
  expect_error(read_ply, Bytes(vertices).put(uint8_t(3)).put(0).put(-1).put(2).str(),
               InputErrorCode::kOutOfRange, {"face 0", "index -1"});
  expect_error(read_ply, Bytes(vertices).put(uint8_t(2)).put(0).put(1).put(0).str(),
               InputErrorCode::kMalformed, {"face 0", "2 corners"});
  expect_error(read_ply, Bytes(vertices).put(uint8_t(3)).put(0).put(1).str(),
               InputErrorCode::kTruncated, {"byte"});
  std::string nan_vertex = Bytes(vertices).put(uint8_t(3)).put(0).put(1).put(2).str();
  const size_t y_of_vertex_1 = vertices.size() - 6 * sizeof(float) + sizeof(float);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_vertex.data() + y_of_vertex_1, &nan, sizeof nan);
  expect_error(read_ply, nan_vertex, InputErrorCode::kNonFinite, {"vertex 1"});

  const std::string ascii = ply_header("ascii", "element vertex 3\n" + xyz + face);
  expect_error(read_ply, ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", InputErrorCode::kOutOfRange,
               {":13", "face 0", "index 5"});
  expect_error(read_ply, ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", InputErrorCode::kMalformed,
               {"face 0", "1.5"});
  expect_error(read_ply, ascii + "0 0 0\n1 q 0\n0 1 0\n3 0 1 2\n", InputErrorCode::kMalformed,
               {":11", "'q'"});
  expect_error(read_ply, ascii + "0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", InputErrorCode::kNonFinite,
               {":11", "vertex 1"});
  expect_error(read_ply, ascii + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", InputErrorCode::kMalformed,
               {"list count"});
  expect_error(read_ply, ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1", InputErrorCode::kTruncated,
               {":13", "ends"});
  expect_error(read_ply, ascii + "0 0 0\n1 0 0\n", InputErrorCode::kTruncated,
               {"element 'vertex' declares 3"});

  expect_error(read_ply, "plyx\n", InputErrorCode::kBadMagic, {"ply"});
  expect_error(read_ply, "ply\nformat ascii 1.0\nelement vertex 0\n", InputErrorCode::kTruncated,
               {"end_header"});
  expect_error(read_ply, "ply\nelement vertex 0\nend_header\n", InputErrorCode::kMalformed,
               {"format"});
  expect_error(read_ply, ply_header("binary_middle_endian", ""), InputErrorCode::kUnsupported,
               {"binary_middle_endian"});
  expect_error(read_ply,
               ply_header("ascii", "element vertex 1\nproperty float x\nproperty float y\n"),
               InputErrorCode::kMalformed, {"property z"});
  expect_error(read_ply, ply_header("ascii", "element vertex 1\nproperty real x\n"),
               InputErrorCode::kMalformed, {":4", "type"});
  expect_error(read_ply, ply_header("ascii", "property float x\n"), InputErrorCode::kMalformed,
               {":3", "header line"});
  expect_error(read_ply, ply_header("ascii", "element face 0\nproperty list uchar int other\n"),
               InputErrorCode::kMalformed, {"vertex_indices"});
  expect_error(read_ply,
               ply_header("ascii", "element face 0\nproperty list uchar float vertex_indices\n"),
               InputErrorCode::kUnsupported, {"integer"});
  expect_error(read_ply, ply_header("ascii", "element vertex -1\n"), InputErrorCode::kMalformed,
               {"element count"});
  expect_error(read_ply,
               ply_header("ascii", "element vertex 0\n" + xyz + "element vertex 0\n" + xyz),
               InputErrorCode::kMalformed, {"two vertex elements"});
}

TEST(SimpleFormatsPly, EmptyElementsAndZeroPropertyElements) {
  // An element without properties takes no bytes, whatever its count.
  const TriangleMesh mesh =
      read_ply(ply_header("binary_little_endian",
                          "element nothing 4000000000\nelement vertex 0\n"
                          "property double x\nproperty double y\nproperty double z\n"),
               "e.ply");
  EXPECT_TRUE(mesh.positions.empty());
  EXPECT_TRUE(mesh.empty());
}

}  // namespace
}  // namespace nonobtuse
