// Tests for the OBJ reader and writer (core/io/obj_format.h): the shared meshes, a bit-exact
// round trip, hand-made files and every bad-input error.
#include "io/obj_format.h"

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

TEST(SimpleFormatsShared, ObjCountsMatchTheFiles) {
  const std::map<std::string, std::pair<size_t, size_t>> expected = {
      {"stanford-bunny", {35947, 69451}}, {"spot", {2930, 5856}},   {"fandisk", {6475, 12946}},
      {"rocker-arm", {10044, 20088}},     {"homer", {6002, 12000}}, {"cheburashka", {6669, 13334}}};
  for (const char* model : test::kSharedModels) {
    SCOPED_TRACE(model);
    const std::string path = test::shared_mesh(std::string(model) + ".obj");
    const TriangleMesh mesh = read_obj(slurp(path), path);
    EXPECT_EQ(mesh.positions.size(), expected.at(model).first);
    EXPECT_EQ(mesh.triangles.size(), expected.at(model).second);
    std::vector<bool> used(mesh.positions.size(), false);
    for (const Triangle& t : mesh.triangles) {
      for (uint32_t v : t) {
        ASSERT_LT(v, mesh.positions.size());
        used[v] = true;
      }
    }
    if (std::string(model) == "stanford-bunny") {
      EXPECT_EQ(std::count(used.begin(), used.end(), false), 1113);  // kept, not compacted
    }
  }
}

TEST(SimpleFormatsShared, ObjKeepsExactDecimalValues) {
  const TriangleMesh mesh = read_obj(slurp(test::shared_mesh("cheburashka.obj")), "c.obj");
  // First line: "v 0.851847 0.663643 0.5094649999999999".
  EXPECT_EQ(mesh.positions[0][0], 0.851847);
  EXPECT_EQ(mesh.positions[0][2], 0.5094649999999999);
}

TEST(SimpleFormatsObj, RoundTripIsBitExact) {
  const TriangleMesh back = read_obj(write_obj(spot_obj()), "spot.obj");
  expect_bit_equal(back.positions, spot_obj().positions);
  EXPECT_EQ(back.triangles, spot_obj().triangles);
}

TEST(SimpleFormatsObj, CornerFormsNegativeIndicesAndIgnoredStatements) {
  const std::string obj =
      "# comment\r\n"
      "mtllib a.mtl\r\n"
      "o thing\r\n"
      "v 0 0 0 1.0 0.5 0.5 0.5\r\n"  // w and colour values ignored
      "v +1 0 0\r\n"
      "v 1 1 0 # trailing comment\r\n"
      "v 0 1 0\r\n"
      "vt 0 0\r\nvn 0 0 1\r\ng group\r\ns off\r\nusemtl m\r\nl 1 2\r\np 1\r\n"
      "\r\n"
      "f 1/1 2/1 3/1\r\n"
      "f 1//1 3//1 4//1\r\n"
      "f 1/1/1 2/1/1 3/1/1\r\n"
      "f -4 -3 -1\r\n"
      "\tf  -4/1/1   -2//1 -1 \r\n";
  const TriangleMesh mesh = read_obj(obj, "a.obj");
  ASSERT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.positions[1], Vec3(1, 0, 0));
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 1, 3}, {0, 2, 3}}));
}

TEST(SimpleFormatsObj, PolygonsAreFanTriangulated) {
  const TriangleMesh mesh =
      read_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0 0\nf 1 2 3 4\nf 5 1 2 3 4", "p.obj");
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {4, 0, 1}, {4, 1, 2}, {4, 2, 3}}));
}

TEST(SimpleFormatsObj, KeepsUnreferencedVerticesAndForwardReferences) {
  const TriangleMesh mesh = read_obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\n", "f.obj");
  EXPECT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}}));
}

TEST(SimpleFormatsObj, EmptyMeshIsNotAnError) {
  EXPECT_TRUE(read_obj("", "e.obj").empty());
  const TriangleMesh points = read_obj("v 1 2 3\n", "e.obj");
  EXPECT_EQ(points.positions.size(), 1u);
  EXPECT_TRUE(points.empty());
}

TEST(SimpleFormatsObj, ParsesEdgeCaseNumbers) {
  const TriangleMesh mesh = read_obj("v 1e-400 -1e-400 4.9e-324\nv .5 5. -0\n", "n.obj");
  EXPECT_EQ(mesh.positions[0][0], 0.0);  // underflow rounds to zero, it is not an error
  EXPECT_TRUE(std::signbit(mesh.positions[0][1]));
  EXPECT_EQ(mesh.positions[0][2], std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(mesh.positions[1], Vec3(0.5, 5.0, 0.0));
  EXPECT_TRUE(std::signbit(mesh.positions[1][2]));
}

TEST(SimpleFormatsObj, BadInput) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_error(read_obj, tri + "v 1 x 3\n", InputErrorCode::kMalformed, {":4", "vertex 4", "'x'"});
  expect_error(read_obj, tri + "v 1 2\n", InputErrorCode::kMalformed, {":4", "3 coordinates"});
  expect_error(read_obj, tri + "v 1 nan 3\n", InputErrorCode::kNonFinite, {":4", "vertex 4"});
  expect_error(read_obj, tri + "v 1 2 -inf\n", InputErrorCode::kNonFinite, {"vertex 4"});
  expect_error(read_obj, tri + "v 1e400 2 3\n", InputErrorCode::kNonFinite, {"vertex 4"});
  expect_error(read_obj, tri + "f 1 2 9\n", InputErrorCode::kOutOfRange, {":4", "face 1", "9"});
  expect_error(read_obj, tri + "f 1 2 3\nf 3 2 1\nf 1 0 2\n", InputErrorCode::kOutOfRange,
               {":6", "face 3", "index '0'"});
  expect_error(read_obj, tri + "f -1 -2 -4\n", InputErrorCode::kOutOfRange, {"face 1", "-4"});
  expect_error(read_obj, tri + "f 1 2 99999999999999999999\n", InputErrorCode::kOutOfRange,
               {"face 1", "99999999999999999999"});
  expect_error(read_obj, tri + "f 1 2\n", InputErrorCode::kMalformed,
               {":4", "face 1", "2 corners"});
  expect_error(read_obj, tri + "f 1 2 x\n", InputErrorCode::kMalformed, {"face 1", "'x'"});
  expect_error(read_obj, tri + "f 1 2 /3\n", InputErrorCode::kMalformed, {"face 1", "'/3'"});
  // A forward reference that the rest of the file never defines.
  expect_error(read_obj, "f 1 2 7\n" + tri, InputErrorCode::kOutOfRange,
               {":1", "face 1", "index 7", "3 vertices"});
}

}  // namespace
}  // namespace nonobtuse
