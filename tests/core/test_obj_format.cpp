// Tests for the OBJ reader and writer (core/io/obj_format.h): the shared meshes, a bit-exact
// round trip, hand-made files and every bad-input error.
#include "io/obj_format.h"

#include "format_test_support.h"
#include "io/mesh_document.h"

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

constexpr uint32_t kNone = CornerAttributes::kNone;

// Texcoords and normals with every corner form, negative (relative) references and a quad: the
// document keeps the values and each triangle corner's references, split like the positions,
// while the geometry is what read_obj alone reads.
TEST(SimpleFormatsObj, CornerReferencesSurviveIntoTheDocument) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1 0.5\nvt 0.25\n"
      "vn 0 0 1\nvn 0 0 -1\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"  // a quad: corners (0 1 2) and (0 2 3)
      "f -4//-1 -2//-2 -1//-1\n"     // relative: vertices 1 3 4, normals 2 1 2
      "f 1 2/-3 3\n"                 // a texcoord on one corner only
      "vt 0.5 0.5\n"
      "f 1/5 2/5 3/5\n";  // a forward-looking file: vt 5 is defined before its face
  CornerAttributes attributes;
  std::vector<std::string> warnings;
  const TriangleMesh mesh = read_obj_with_attributes(obj, "a.obj", attributes, warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(mesh.triangles, read_obj(obj, "a.obj").triangles);
  EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}, {0, 2, 3}, {0, 2, 3}, {0, 1, 2}, {0, 1, 2}}));
  ASSERT_EQ(attributes.texcoords.size(), 5u);
  EXPECT_EQ(attributes.texcoords[2], (std::array<double, 3>{1, 1, 0.5}));
  EXPECT_EQ(attributes.texcoords[3], (std::array<double, 3>{0.25, 0, 0}));
  ASSERT_EQ(attributes.normals.size(), 2u);
  EXPECT_EQ(attributes.normals[1], Vec3(0, 0, -1));
  EXPECT_EQ(attributes.corner_texcoords, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, kNone, kNone,
                                                                kNone, kNone, 1, kNone, 4, 4, 4}));
  EXPECT_EQ(attributes.corner_normals, (std::vector<uint32_t>{0, 0, 0, 0, 0, 0, 1, 0, 1, kNone,
                                                              kNone, kNone, kNone, kNone, kNone}));

  // Through read_mesh_bytes: some corners lack a texcoord and some a normal, so the unit carries
  // neither (with a warning naming each), and nothing else changes.
  const MeshDocument doc = read_mesh_bytes(obj, "a.obj");
  ASSERT_EQ(doc.units.size(), 1u);
  EXPECT_TRUE(doc.units[0].vertex_attributes.empty());
  EXPECT_EQ(doc.units[0].mesh.triangles, mesh.triangles);
  ASSERT_EQ(doc.warnings.size(), 2u);
  EXPECT_NE(doc.warnings[0].find("5 of 15 triangle corners have no texture coordinate"),
            std::string::npos)
      << doc.warnings[0];
  EXPECT_NE(doc.warnings[1].find("6 of 15 triangle corners have no normal"), std::string::npos)
      << doc.warnings[1];
  // A file without vt / vn has no attributes; normals only give NORMAL alone.
  EXPECT_TRUE(read_mesh_bytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "p.obj")
                  .units[0]
                  .vertex_attributes.empty());
  const MeshDocument normals_only =
      read_mesh_bytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n", "n.obj");
  const VertexAttributes& a = normals_only.units[0].vertex_attributes;
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].name, "NORMAL");
  EXPECT_EQ(a.channels[0].values, (std::vector<double>{0, 0, 1, 0, 0, 1, 0, 0, 1}));
  EXPECT_TRUE(normals_only.warnings.empty());
}

// A bad texcoord or normal reference leaves the geometry readable: that kind is dropped whole,
// with a warning naming the line, the face and the index.
TEST(SimpleFormatsObj, BadCornerReferencesDropTheirKindNotTheFile) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  struct Case {
    std::string faces;
    const char* warning;
    bool texcoords_left, normals_left;
  };
  for (const Case& c : {Case{"f 1/1/1 2/1/1 3/9/1\n", "face 1: texcoord index 9", false, true},
                        Case{"f 1/1/1 2/1/1 3/1/0\n", "face 1: normal index '0'", true, false},
                        Case{"f 1/1/1 2/1/-2 3/1/1\n", "normal index '-2'", true, false},
                        Case{"f 1/x/1 2/1/1 3/1/1\n", "texcoord index 'x'", false, true},
                        Case{"vn 0 nan 1\nf 1//1 2//1 3//1\n", "normal 2 is no 3", true, false}}) {
    SCOPED_TRACE(c.faces);
    CornerAttributes attributes;
    std::vector<std::string> warnings;
    const TriangleMesh mesh =
        read_obj_with_attributes(tri + c.faces, "w.obj", attributes, warnings);
    EXPECT_EQ(mesh.triangles, tris({{0, 1, 2}}));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("w.obj:"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find(c.warning), std::string::npos) << warnings[0];
    EXPECT_EQ(!attributes.texcoords.empty(), c.texcoords_left);
    EXPECT_EQ(!attributes.normals.empty(), c.normals_left);
    if (!c.texcoords_left) {
      EXPECT_TRUE(attributes.corner_texcoords.empty());
    }
    if (!c.normals_left) {
      EXPECT_TRUE(attributes.corner_normals.empty());
    }
  }
  // The warning reaches the document.
  const MeshDocument doc = read_mesh_bytes(tri + "f 1/1 2/1 3/7\n", "w.obj");
  ASSERT_EQ(doc.warnings.size(), 1u);
  EXPECT_NE(doc.warnings[0].find("texcoord index 7"), std::string::npos) << doc.warnings[0];
}

// The shared spot.obj (v/vt corners) and the dirty suzanne.obj (v//vn corners, quads).
TEST(SimpleFormatsShared, ObjCornerReferences) {
  for (const char* file : {"spot.obj", "dirty/suzanne.obj"}) {
    SCOPED_TRACE(file);
    const std::string path = shared_mesh(file);
    CornerAttributes a;
    std::vector<std::string> warnings;
    const TriangleMesh mesh = read_obj_with_attributes(slurp(path), path, a, warnings);
    EXPECT_TRUE(warnings.empty());
    const bool is_spot = std::string(file) == "spot.obj";
    const std::vector<uint32_t>& refs = is_spot ? a.corner_texcoords : a.corner_normals;
    const size_t values = is_spot ? a.texcoords.size() : a.normals.size();
    EXPECT_EQ(values, is_spot ? 3225u : 507u);
    ASSERT_EQ(refs.size(), 3 * mesh.triangles.size());
    EXPECT_TRUE(std::all_of(refs.begin(), refs.end(), [&](uint32_t i) { return i < values; }));
    EXPECT_TRUE((is_spot ? a.corner_normals : a.corner_texcoords).empty());
  }
}

}  // namespace
}  // namespace nonobtuse
