// Tests for the OBJ / OFF / PLY / STL readers and writers: real meshes, round trips, hand-made
// small files, every bad-input error, and bounded garbage / truncation fuzzing.
#include "io/simple_formats.h"

#include "fixtures.h"
#include "mesh/input_error.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>

namespace nonobtuse {
namespace {

using namespace test;

using Reader = TriangleMesh (*)(std::string_view, const std::string&);

// Positions compared by bit pattern, so -0.0 vs 0.0 or a rounding difference fails.
void expect_bit_equal(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(std::bit_cast<uint64_t>(a[i][k]), std::bit_cast<uint64_t>(b[i][k]))
          << "vertex " << i << " axis " << k << ": " << a[i][k] << " vs " << b[i][k];
    }
  }
}

std::vector<Triangle> tris(std::initializer_list<Triangle> list) {
  return list;
}

// Reads `bytes` expecting an InputError with `code` whose message holds every needle.
void expect_error(Reader read, std::string_view bytes, InputErrorCode code,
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

// ------------------------------------------------------------------------------------------------
// Real meshes and round trips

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

class SimpleFormatsRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spot_ = new TriangleMesh(read_obj(slurp(test::shared_mesh("spot.obj")), "spot.obj"));
  }
  static void TearDownTestSuite() { delete spot_; }
  static TriangleMesh* spot_;
};
TriangleMesh* SimpleFormatsRoundTrip::spot_ = nullptr;

TEST_F(SimpleFormatsRoundTrip, ObjIsBitExact) {
  const TriangleMesh back = read_obj(write_obj(*spot_), "spot.obj");
  expect_bit_equal(back.positions, spot_->positions);
  EXPECT_EQ(back.triangles, spot_->triangles);
}

TEST_F(SimpleFormatsRoundTrip, OffIsBitExact) {
  const TriangleMesh back = read_off(write_off(*spot_), "spot.off");
  expect_bit_equal(back.positions, spot_->positions);
  EXPECT_EQ(back.triangles, spot_->triangles);
}

TEST_F(SimpleFormatsRoundTrip, PlyIsBitExact) {
  const std::string bytes = write_ply(*spot_);
  EXPECT_TRUE(bytes.starts_with("ply\nformat binary_little_endian 1.0\n"));
  const TriangleMesh back = read_ply(bytes, "spot.ply");
  expect_bit_equal(back.positions, spot_->positions);
  EXPECT_EQ(back.triangles, spot_->triangles);
}

TEST_F(SimpleFormatsRoundTrip, ExtremeValuesSurviveText) {
  TriangleMesh mesh;
  mesh.positions = {{-0.0, std::numeric_limits<double>::denorm_min(), 1e308},
                    {0.1, 1.0 / 3.0, -std::numeric_limits<double>::max()},
                    {std::numeric_limits<double>::min(), 123456789.123456789, -1e-300}};
  mesh.triangles = {{0, 1, 2}, {2, 2, 1}};  // a degenerate face is kept as it is
  for (Reader read : {read_obj, read_off, read_ply}) {
    const std::string bytes = read == read_obj   ? write_obj(mesh)
                              : read == read_off ? write_off(mesh)
                                                 : write_ply(mesh);
    const TriangleMesh back = read(bytes, "x");
    expect_bit_equal(back.positions, mesh.positions);
    EXPECT_EQ(back.triangles, mesh.triangles);
  }
}

TEST_F(SimpleFormatsRoundTrip, StlIsFloat32AndWelded) {
  const std::string bytes = write_stl(*spot_);
  ASSERT_EQ(bytes.size(), 84 + 50 * spot_->triangles.size());
  EXPECT_FALSE(bytes.starts_with("solid"));
  const TriangleMesh back = read_stl(bytes, "spot.stl");

  // Independent expectation: round corners to float32, weld equal ones in first-seen order.
  std::map<std::array<float, 3>, uint32_t> index;
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  for (const Triangle& t : spot_->triangles) {
    Triangle out;
    for (int c = 0; c < 3; ++c) {
      const Vec3& p = spot_->positions[t[c]];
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

// ------------------------------------------------------------------------------------------------
// OBJ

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

// ------------------------------------------------------------------------------------------------
// OFF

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

// ------------------------------------------------------------------------------------------------
// PLY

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

// A binary file with float32 positions, a vertex list property, a skipped element and a face
// property after the index list.
std::string binary_ply(bool big_endian) {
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

// ------------------------------------------------------------------------------------------------
// STL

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

// ------------------------------------------------------------------------------------------------
// Garbage and truncation: every reader either returns or throws InputError, on every input.

void read_all(std::string_view bytes) {
  for (Reader read : {read_obj, read_off, read_ply, read_stl}) {
    try {
      read(bytes, "fuzz");
    } catch (const InputError&) {
    }
  }
}

std::vector<std::string> fuzz_seeds() {
  TriangleMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, -1e-3}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  return {
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//2 3 4\nf -1 -2 -3\n",
      "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3\n",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
      "float z\nproperty list uchar int n\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n0 0 0 1 5\n1 0 0 0\n0 1 0 2 1 2\n3 0 1 2\n",
      binary_ply(false),
      binary_ply(true),
      write_ply(quad),
      write_stl(quad),
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 "
      "0\nendloop\nendfacet\nendsolid a\n",
  };
}

TEST(SimpleFormatsFuzz, EveryPrefixOfValidFiles) {
  for (const std::string& seed : fuzz_seeds()) {
    for (size_t n = 0; n <= seed.size(); ++n) read_all(std::string_view(seed).substr(0, n));
  }
}

TEST(SimpleFormatsFuzz, RandomMutationsAndGarbage) {
  std::mt19937 rng(20240611);
  const char interesting[] = {'0', '9', '-', ' ', '\n', '/', '.', 'e', '\0', '\xff', '\x7f'};
  for (const std::string& seed : fuzz_seeds()) {
    for (int round = 0; round < 200; ++round) {
      std::string bytes = seed;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits && !bytes.empty(); ++e) {
        const size_t at = rng() % bytes.size();
        switch (rng() % 4) {
          case 0:
            bytes[at] = static_cast<char>(rng());
            break;
          case 1:
            bytes[at] = interesting[rng() % sizeof interesting];
            break;
          case 2:
            bytes.insert(at, std::string(1 + rng() % 12, '9'));
            break;
          default:
            bytes.erase(at, 1 + rng() % 8);
            break;
        }
      }
      read_all(bytes);
    }
  }
  for (int round = 0; round < 200; ++round) {
    std::string garbage(rng() % 400, '\0');
    for (char& c : garbage) c = static_cast<char>(rng());
    read_all(garbage);
  }
}

}  // namespace
}  // namespace nonobtuse
