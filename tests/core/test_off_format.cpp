// Tests for the OFF reader and writer (core/io/off_format.h): a bit-exact round trip, variants,
// and every bad-input error.
#include "io/off_format.h"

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

TEST(SimpleFormatsOff, RoundTripIsBitExact) {
  const TriangleMesh back = read_off(write_off(spot_obj()), "spot.off");
  expect_bit_equal(back.positions, spot_obj().positions);
  EXPECT_EQ(back.triangles, spot_obj().triangles);
}

TEST(SimpleFormatsOff, ReadsPolygonsCommentsAndVariants) {
  const std::string body =
      "# a square and a triangle\n"
      "\n"
      "4 2 0\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0 # comment\n"
      "4 0 1 2 3\n"
      "3 0 2 3 255 0 0\n";  // a face colour after the indices is ignored
  TriangleMesh mesh = read_off("OFF\n" + body, "a.off");
  EXPECT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {0, 2, 3}}));

  mesh = read_off("OFF 3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n", "b.off");
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}}));

  // COFF carries RGBA after x y z, NOFF a normal; both just add columns.
  mesh = read_off("COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 2 0 0 255 255\n3 0 1 2\n",
                  "c.off");
  EXPECT_EQ(mesh.positions[2], Vec3(0, 1, 2));
  mesh = read_off("NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 2 1 0\n", "n.off");
  EXPECT_EQ(mesh.triangles, tris({{2, 1, 0}}));

  mesh = read_off("OFF\n2 0 0\n1 2 3\n4 5 6\n", "points.off");
  EXPECT_EQ(mesh.positions.size(), 2u);
  EXPECT_TRUE(mesh.empty());
}

TEST(SimpleFormatsOff, BadInput) {
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  expect_error(read_off, head + "0 1 0\n3 0 1 3\n", InputErrorCode::kOutOfRange,
               {":6", "face 0", "'3'"});
  expect_error(read_off, head + "0 1 0\n3 0 -1 2\n", InputErrorCode::kOutOfRange,
               {"face 0", "'-1'"});
  expect_error(read_off, head + "0 1 0\n2 0 1\n", InputErrorCode::kMalformed,
               {":6", "face 0", "2 corners"});
  expect_error(read_off, head + "0 1 0\n4 0 1 2\n", InputErrorCode::kMalformed,
               {"face 0", "declares 4 corners"});
  expect_error(read_off, head + "0 1 0\n3 0 1 y\n", InputErrorCode::kMalformed, {"'y'"});
  expect_error(read_off, head + "0 nan 0\n3 0 1 2\n", InputErrorCode::kNonFinite,
               {":5", "vertex 2"});
  expect_error(read_off, head + "0 1\n3 0 1 2\n", InputErrorCode::kMalformed,
               {":5", "vertex 2", "3 coordinates"});
  expect_error(read_off, head + "0 1 z\n3 0 1 2\n", InputErrorCode::kMalformed, {"'z'"});
  expect_error(read_off, "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", InputErrorCode::kTruncated,
               {":6", "1 of 2 faces"});
  expect_error(read_off, "OFF\n3 1 0\n0 0 0\n1 0 0\n", InputErrorCode::kTruncated,
               {"2 of 3 vertices"});
  expect_error(read_off, "OFF\n3 1 0\n0 0 0\n", InputErrorCode::kTruncated,
               {":2", "3 vertices and 1 faces", "6 bytes"});
  // Huge declared counts are refused before anything is reserved.
  expect_error(read_off, "OFF\n3 1000000000000 0\n0 0 0\n", InputErrorCode::kTruncated,
               {":2", "1000000000000 faces"});
  expect_error(read_off, "OFF\n99999999999 1 0\n", InputErrorCode::kTooLarge, {"99999999999"});
  expect_error(read_off, "OFF\n99999999999999999999999 1 0\n", InputErrorCode::kTooLarge,
               {"vertex count"});
  expect_error(read_off, "OFF\n-3 1 0\n", InputErrorCode::kMalformed, {"vertex count", "-3"});
  expect_error(read_off, "OFF\n3\n", InputErrorCode::kMalformed, {"counts"});
  expect_error(read_off, "OFF\n", InputErrorCode::kTruncated, {"counts"});
  expect_error(read_off, "", InputErrorCode::kBadMagic, {"OFF"});
  expect_error(read_off, "PLY\n3 1 0\n", InputErrorCode::kBadMagic, {"'PLY'"});
  expect_error(read_off, "4OFF\n3 1 0\n", InputErrorCode::kUnsupported, {"4OFF"});
  expect_error(read_off, "OFF BINARY\n", InputErrorCode::kUnsupported, {"binary"});
}

}  // namespace
}  // namespace nonobtuse
