// Tests for the PLY reader and writer (core/io/ply_format.h): a bit-exact round trip, ascii and
// binary files of both byte orders, and every bad-input error.
#include "io/ply_format.h"

#include "format_test_support.h"
#include "io/mesh_document.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <type_traits>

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
  // A red without green and blue is no colour: skipped, and said to be.
  PlyVertexData data;
  read_ply(ply, "a.ply", data);
  EXPECT_TRUE(data.colours.empty() && data.normals.empty() && data.texcoords.empty());
  EXPECT_EQ(data.unread, std::vector<std::string>{"colours"});
}

// A scan's per-vertex normals, texture coordinates and colours (names as MeshLab and
// photogrammetry tools write them) reach the document as NORMAL, TEXCOORD_0 (v flipped, as
// OBJ's) and COLOR_0; a kind given in part is said and skipped.
TEST(SimpleFormatsPly, VertexNormalsTexcoordsAndColoursAreRead) {
  const std::string scan =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property float s\nproperty float t\nproperty float red\nproperty float green\n"
      "property float blue\nproperty float alpha\nproperty uchar diffuse_red\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0 2 0 0 255 0 0 255 7\n"
      "1 0 0 0 0 1 1 0 0 255 0 127.5 7\n"
      "0 1 0 0 0 1 0 1 0 0 255 255 7\n"
      "3 0 1 2\n";
  PlyVertexData data;
  read_ply(scan, "scan.ply", data);
  ASSERT_EQ(data.colours.size(), 3u);
  EXPECT_EQ(data.colour_components, 4);
  EXPECT_EQ(data.colours[0], (std::array<double, 4>{1, 0, 0, 1}));  // floats over 1: 0-255
  EXPECT_EQ(data.colours[1][3], 0.5);
  ASSERT_EQ(data.normals.size(), 3u);
  EXPECT_EQ(data.normals[0], Vec3(0, 0, 2));  // as written
  ASSERT_EQ(data.texcoords.size(), 3u);
  EXPECT_EQ(data.texcoords[2][1], 1.0);

  const MeshDocument doc = read_mesh_bytes(scan, "scan.ply");
  const VertexAttributes& a = doc.units[0].vertex_attributes;
  ASSERT_TRUE(a.find("COLOR_0") && a.find("NORMAL") && a.find("TEXCOORD_0"));
  EXPECT_EQ(a.find("COLOR_0")->components, 4);
  EXPECT_EQ(a.size(), 3u);
  for (uint32_t v = 0; v < a.size(); ++v) {
    const uint32_t p = a.position_of[v];
    EXPECT_EQ(a.find("NORMAL")->values[3 * v + 2], 1.0);  // normalised
    EXPECT_EQ(a.find("TEXCOORD_0")->values[2 * v + 1], 1 - data.texcoords[p][1]);
  }
  EXPECT_TRUE(doc.warnings.empty()) << doc.warnings[0];

  // Red and green without blue: the colours are skipped, and said to be.
  const std::string partial =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0 1 2\n1 0 0 1 2\n0 1 0 1 2\n"
      "3 0 1 2\n";
  const MeshDocument part = read_mesh_bytes(partial, "partial.ply");
  EXPECT_TRUE(part.units[0].vertex_attributes.empty());
  ASSERT_EQ(part.warnings.size(), 1u);
  EXPECT_NE(part.warnings[0].find("vertex colours lack a component"), std::string::npos)
      << part.warnings[0];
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
  expect_error(read_ply, ply_header("ascii", "element tristrips 1\nproperty list int int other\n"),
               InputErrorCode::kMalformed, {"tristrips element has no vertex_indices"});
  expect_error(read_ply,
               ply_header("ascii",
                          "element tristrips 0\nproperty list int int vertex_indices\n"
                          "element tristrips 0\nproperty list int int vertex_indices\n"),
               InputErrorCode::kMalformed, {"two tristrips elements"});
  // A strip index outside the vertices other than a restart, and a fractional one.
  const std::string strips =
      ply_header("ascii", "element vertex 3\n" + xyz +
                              "element tristrips 1\nproperty list int int vertex_indices\n");
  expect_error(read_ply, strips + "0 0 0\n1 0 0\n0 1 0\n4 0 1 2 3\n", InputErrorCode::kOutOfRange,
               {":13", "tristrips 0", "index 3"});
  expect_error(read_ply, strips + "0 0 0\n1 0 0\n0 1 0\n4 0 1 2 -2\n", InputErrorCode::kOutOfRange,
               {"tristrips 0", "index -2"});
  const std::string float_strips =
      ply_header("ascii", "element vertex 3\n" + xyz +
                              "element tristrips 1\nproperty list float float vertex_indices\n");
  expect_error(read_ply, float_strips + "0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n",
               InputErrorCode::kMalformed, {"tristrips 0", "bad index 1.5"});
  expect_error(read_ply, float_strips + "0 0 0\n1 0 0\n0 1 0\n2.5 0 1 2\n",
               InputErrorCode::kMalformed, {"bad list count 2.5"});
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

// Writes one PLY body value by value in any of the three formats, each value as its declared
// type (ascii: the shortest text that reads back exactly).
class PlyWriter {
 public:
  PlyWriter(const std::string& format, const std::string& elements)
      : ascii_(format == "ascii"),
        bytes_(ply_header(format, elements), format == "binary_big_endian") {}
  template <class T>
  PlyWriter& put(T v) {
    if (!ascii_) {
      bytes_.put(v);
      return *this;
    }
    char buf[32];
    const auto end = std::is_floating_point_v<T>
                         ? std::to_chars(buf, buf + sizeof buf, v).ptr
                         : std::to_chars(buf, buf + sizeof buf, static_cast<int64_t>(v)).ptr;
    text_.append(buf, end);
    text_.push_back(' ');
    return *this;
  }
  // Ends an element item (a line in ascii).
  PlyWriter& end() {
    if (ascii_) text_.push_back('\n');
    return *this;
  }
  std::string str() const { return bytes_.str() + text_; }

 private:
  bool ascii_;
  Bytes bytes_;
  std::string text_;
};

const char* const kPlyFormats[] = {"ascii", "binary_little_endian", "binary_big_endian"};

// z of the normal of triangle t: the sign says which way it faces.
double normal_z(const TriangleMesh& m, const Triangle& t) {
  const Vec3 n = (m.positions[t[1]] - m.positions[t[0]]) % (m.positions[t[2]] - m.positions[t[0]]);
  return n[2];
}

// A zigzag of 8 vertices in the z = 0 plane (even ones on y = 0, odd ones on y = 1), stored as
// three strips separated by restarts: 0..4; 4 4 4 5 6 7, whose two leading joints (repeated
// indices) are skipped but keep the parity; 1 1 2 3, whose one joint makes (1, 2, 3) an odd
// triangle. Every strip triangle must face the same way as the first, whatever the index type.
TEST(SimpleFormatsPly, TristripsWithRestartsAndAlternatingWinding) {
  struct IndexType {
    const char* name;
    int64_t restart;  // as the writer stores -1 in this type
  };
  for (const IndexType type :
       {IndexType{"int", -1}, IndexType{"uint", 4294967295}, IndexType{"int16", -1},
        IndexType{"uchar", 255}, IndexType{"ushort", 65535}, IndexType{"float", -1},
        IndexType{"float64", -1}, IndexType{"char", -1}}) {
    for (const char* format : kPlyFormats) {
      SCOPED_TRACE(std::string(format) + ", index type " + type.name);
      PlyWriter w(format,
                  "element vertex 8\nproperty float x\nproperty float y\n"
                  "property float z\nproperty uchar confidence\n"
                  "element tristrips 1\nproperty list int " +
                      std::string(type.name) + " vertex_indices\n");
      for (int v = 0; v < 8; ++v)
        w.put(float(v / 2 + 0.5f * (v % 2))).put(float(v % 2)).put(0.f).put(uint8_t(7)).end();
      const std::vector<int64_t> strip = {
          0, 1, 2, 3, 4, type.restart, 4, 4, 4, 5, 6, 7, type.restart, 1, 1, 2, 3};
      w.put(int32_t(strip.size()));
      for (int64_t i : strip) {
        const std::string t = type.name;
        if (t == "int") w.put(int32_t(i));
        if (t == "uint") w.put(uint32_t(i));
        if (t == "int16") w.put(int16_t(i));
        if (t == "uchar") w.put(uint8_t(i));
        if (t == "ushort") w.put(uint16_t(i));
        if (t == "float") w.put(float(i));
        if (t == "float64") w.put(double(i));
        if (t == "char") w.put(int8_t(i));
      }
      const TriangleMesh mesh = read_ply(w.end().str(), "strips.ply");
      ASSERT_EQ(mesh.positions.size(), 8u);
      EXPECT_EQ(mesh.triangles,
                tris({{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {4, 5, 6}, {6, 5, 7}, {2, 1, 3}}));
      for (const Triangle& t : mesh.triangles) {
        EXPECT_GT(normal_z(mesh, t) * normal_z(mesh, mesh.triangles[0]), 0) << t[0] << t[1] << t[2];
      }
    }
  }
}

// Stanford's scans (vrip's output) store tristrips after a vertex element with extra scalar
// properties and no face element, in big-endian binary: they once read as "no triangles".
TEST(SimpleFormatsPly, StanfordStyleBinaryTristrips) {
  Bytes b(ply_header("binary_big_endian",
                     "obj_info num_cols 2\nelement vertex 4\nproperty float x\nproperty float y\n"
                     "property float z\nproperty float confidence\nproperty float intensity\n"
                     "element range_grid 2\nproperty list uchar int vertex_indices\n"
                     "element tristrips 1\nproperty list int int vertex_indices\n"),
          true);
  const float xy[4][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  for (const auto& p : xy) b.put(p[0]).put(p[1]).put(0.f).put(0.5f).put(0.25f);
  b.put(uint8_t(1)).put(int32_t(0)).put(uint8_t(0));  // range_grid: a list on another element
  b.put(int32_t(5))
      .put(int32_t(0))
      .put(int32_t(1))
      .put(int32_t(2))
      .put(int32_t(3))
      .put(int32_t(-1));
  const TriangleMesh mesh = read_ply(b.str(), "scan.ply");
  EXPECT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {2, 1, 3}}));
}

// Hostile strips: a list count far beyond the file, a strip cut off mid-way, a header that
// declares more strips than the bytes can hold; each is a clear error before any large
// allocation. Strips too short for a triangle, and a restart at either end, give no triangle.
TEST(SimpleFormatsPly, HostileTristrips) {
  const std::string header =
      ply_header("binary_little_endian",
                 "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element tristrips 1\nproperty list uint int vertex_indices\n");
  auto body = [&](std::initializer_list<int32_t> entries, uint32_t count) {
    Bytes b(header);
    for (int v = 0; v < 3; ++v) b.put(float(v == 1)).put(float(v == 2)).put(0.f);
    b.put(count);
    for (int32_t i : entries) b.put(i);
    return b.str();
  };
  expect_error(read_ply, body({0, 1, 2}, 4'000'000'000u), InputErrorCode::kTruncated,
               {"ends inside"});
  expect_error(read_ply, body({0, 1}, 3), InputErrorCode::kTruncated, {"ends inside"});
  expect_error(
      read_ply,
      ply_header("binary_little_endian",
                 "element vertex 0\nproperty float x\nproperty float y\nproperty float "
                 "z\nelement tristrips 4000000000\nproperty list uint int vertex_indices\n"),
      InputErrorCode::kTruncated, {"tristrips", "4000000000 items"});
  EXPECT_TRUE(read_ply(body({-1, 0, 1, -1, 2, -1}, 6), "strips.ply").triangles.empty());
  EXPECT_TRUE(read_ply(body({}, 0), "strips.ply").triangles.empty());
  EXPECT_EQ(read_ply(body({-1, 0, 1, 2, -1}, 5), "strips.ply").triangles, tris({{0, 1, 2}}));
}

// Face lists whose count and index types are any PLY scalar type, next to lists of other types
// on other elements that must be skipped by their own sizes.
TEST(SimpleFormatsPly, FaceListsOfEveryScalarType) {
  struct Types {
    const char* count;
    const char* index;
  };
  for (const Types types :
       {Types{"char", "short"}, Types{"ushort", "uint16"}, Types{"float", "float32"},
        Types{"double", "float64"}, Types{"int8", "int8"}, Types{"uint32", "uint"},
        Types{"float32", "int"}, Types{"int16", "uchar"}}) {
    for (const char* format : kPlyFormats) {
      SCOPED_TRACE(std::string(format) + ": list " + types.count + " " + types.index);
      PlyWriter w(format,
                  "element vertex 4\nproperty double x\nproperty double y\n"
                  "property double z\nproperty list float double normal_list\n"
                  "element face 2\nproperty list " +
                      std::string(types.count) + " " + types.index +
                      " vertex_indices\n"
                      "property list uint16 float texcoord\n"
                      "element extra 1\nproperty list double int8 junk\n");
      const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.125}};
      for (const auto& p : xyz) w.put(p[0]).put(p[1]).put(p[2]).put(2.f).put(0.5).put(-0.5).end();
      auto value = [&](const std::string& type, double v) {
        if (type == "char" || type == "int8") w.put(int8_t(v));
        if (type == "uchar") w.put(uint8_t(v));
        if (type == "short" || type == "int16") w.put(int16_t(v));
        if (type == "ushort" || type == "uint16") w.put(uint16_t(v));
        if (type == "int") w.put(int32_t(v));
        if (type == "uint" || type == "uint32") w.put(uint32_t(v));
        if (type == "float" || type == "float32") w.put(float(v));
        if (type == "double" || type == "float64") w.put(double(v));
      };
      value(types.count, 4);
      for (double i : {0, 1, 2, 3}) value(types.index, i);
      w.put(uint16_t(2)).put(0.25f).put(0.75f).end();
      value(types.count, 3);
      for (double i : {3, 2, 0}) value(types.index, i);
      w.put(uint16_t(0)).end();
      w.put(3.0).put(int8_t(1)).put(int8_t(2)).put(int8_t(3)).end();
      const TriangleMesh mesh = read_ply(w.str(), "f.ply");
      ASSERT_EQ(mesh.positions.size(), 4u);
      EXPECT_EQ(mesh.positions[3], Vec3(0, 1, 0.125));
      EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {3, 2, 0}}));
    }
  }
}

}  // namespace
}  // namespace nonobtuse
