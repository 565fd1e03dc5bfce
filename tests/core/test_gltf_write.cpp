// Tests for the glTF writer (core/io/gltf_write.cpp): round trips OBJ -> GLB/glTF/Draco GLB ->
// reader on the shared meshes, WriteResult::decoded against what the reader sees, preservation of
// a hand-built document (strip, fan and points primitives, transforms, names, extras, material),
// and the Khronos glTF-Validator on every kind of file the writer produces.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "io/mesh_writer.h"
#include "mesh/input_error.h"
#include "mesh/normals.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace test;

WriteOptions with_report(WriteOptions options, std::string report) {
  options.report_json = std::move(report);
  return options;
}

std::string decode_base64(std::string_view text) {
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      break;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// The JSON and the single buffer of a written .glb or .gltf (data URI).
GlbParts split_output(const std::string& bytes, MeshFormat format) {
  if (format == MeshFormat::kGlb) return split_glb_checked(bytes);
  GlbParts parts;
  parts.doc = json::parse(bytes);
  if (parts.doc.contains("buffers")) {
    const std::string uri = parts.doc["buffers"][0].value("uri", std::string());
    const std::string prefix = "data:application/octet-stream;base64,";
    EXPECT_EQ(uri.rfind(prefix, 0), 0u) << uri.substr(0, 60);
    parts.bin = decode_base64(std::string_view(uri).substr(prefix.size()));
  }
  return parts;
}

// The bytes of accessor `index` of a written document (tightly packed, no stride in our output).
std::string accessor_bytes(const GlbParts& parts, size_t index, size_t element_size) {
  const json& a = parts.doc["accessors"][index];
  const json& view = parts.doc["bufferViews"][a["bufferView"].get<size_t>()];
  const size_t offset = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  return parts.bin.substr(offset, a["count"].get<size_t>() * element_size);
}

// Positions by bit pattern (so -0.0 vs 0.0 or a rounding difference fails) and triangles.
void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  size_t differing = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (std::bit_cast<uint64_t>(a.positions[i][k]) !=
              std::bit_cast<uint64_t>(b.positions[i][k]) &&
          differing++ < 5) {
        ADD_FAILURE() << "vertex " << i << ": " << a.positions[i] << " vs " << b.positions[i];
      }
    }
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(a.triangles, b.triangles);
}

std::vector<TriangleMesh> unit_meshes(const MeshDocument& doc) {
  std::vector<TriangleMesh> meshes;
  for (const MeshUnit& u : doc.units) meshes.push_back(u.mesh);
  return meshes;
}

// ---------------------------------------------------------------------------------------------
// Round trips on the shared meshes.

class GltfWriteShared : public testing::TestWithParam<const char*> {};

TEST_P(GltfWriteShared, ObjToGlbGltfAndDracoReadsBack) {
  const std::string model = GetParam();
  const MeshDocument obj = read_mesh_file(test::shared_mesh(model + ".obj"));
  ASSERT_EQ(obj.units.size(), 1u);
  const TriangleMesh& input = obj.units[0].mesh;
  TriangleMesh expected = input;  // what glTF keeps: float32 positions, all vertices, same order
  for (Vec3& p : expected.positions) p = rounded_to_float(p);

  for (MeshFormat format : {MeshFormat::kGlb, MeshFormat::kGltf}) {
    SCOPED_TRACE(to_string(format));
    const WriteResult written = write_mesh(obj, {input}, write_options(format));
    EXPECT_EQ(sniff_format(written.bytes), format);
    const MeshDocument back =
        read_mesh_bytes(written.bytes, model + "." + to_string(format), MeshFormat::kUnknown);
    EXPECT_EQ(back.format, format);
    ASSERT_EQ(back.units.size(), 1u);
    EXPECT_EQ(back.units[0].mesh.positions.size(), input.positions.size());
    EXPECT_EQ(back.units[0].mesh.triangles.size(), input.triangles.size());
    expect_same_mesh(back.units[0].mesh, expected);
    expect_same_mesh(written.decoded, back.combined());
  }

  const WriteResult draco = write_mesh(obj, {input}, write_options(MeshFormat::kGlb, true, 16));
  EXPECT_LT(draco.bytes.size(), input.triangles.size() * 12) << "Draco should compress";
  const MeshDocument back = read_mesh_bytes(draco.bytes, model + ".draco.glb");
  ASSERT_EQ(back.units.size(), 1u);
  EXPECT_EQ(back.triangle_count(), input.triangles.size());
  expect_quantised_copy(back.units[0].mesh, input, 16);
  expect_same_mesh(draco.decoded, back.combined());
}

INSTANTIATE_TEST_SUITE_P(GltfShared, GltfWriteShared, testing::ValuesIn(test::kSharedModels),
                         model_test_name);

TEST(GltfWrite, GlbToGltfWithDataUriReadsBackTheSame) {
  for (const char* model : {"spot", "stanford-bunny"}) {
    SCOPED_TRACE(model);
    const MeshDocument glb = read_mesh_file(test::shared_mesh(std::string(model) + ".glb"));
    const WriteResult gltf = write_mesh(glb, unit_meshes(glb), write_options(MeshFormat::kGltf));
    EXPECT_NE(gltf.bytes.find("\"uri\": \"data:application/octet-stream;base64,"),
              std::string::npos);
    const MeshDocument back = read_mesh_bytes(gltf.bytes, "back.gltf");
    EXPECT_EQ(back.format, MeshFormat::kGltf);
    ASSERT_EQ(back.units.size(), 1u);
    expect_same_mesh(back.units[0].mesh, glb.units[0].mesh);
    expect_same_mesh(gltf.decoded, back.combined());
    // The node and mesh names of the source survive.
    const json doc = json::parse(gltf.bytes);
    EXPECT_EQ(doc["meshes"][0]["name"], model);
    EXPECT_EQ(doc["nodes"][0]["name"], "mesh");
    EXPECT_EQ(doc["scenes"][0]["name"], "scene");
  }
}

TEST(GltfWrite, DecodedIsWhatTheReaderSeesEvenWhenVerticesMerge) {
  // Coarse quantisation (and float32 rounding) can map distinct vertices onto one position,
  // which the reader then welds: `decoded` must describe that, not the unwelded stream.
  const MeshDocument spot = read_mesh_file(test::shared_mesh("spot.obj"));
  for (int bits : {6, 10, 14}) {
    SCOPED_TRACE(bits);
    const WriteResult w =
        write_mesh(spot, unit_meshes(spot), write_options(MeshFormat::kGlb, true, bits));
    const MeshDocument back = read_mesh_bytes(w.bytes, "coarse.glb");
    EXPECT_EQ(back.triangle_count(), 5856u);
    expect_same_mesh(w.decoded, back.combined());
  }
  MeshDocument tiny;
  tiny.format = MeshFormat::kObj;
  tiny.units.resize(1);
  tiny.units[0].name = "tiny";
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1 + 1e-12, 0, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 2}};
  tiny.units[0].mesh = m;
  const WriteResult w = write_mesh(tiny, {m});
  const MeshDocument back = read_mesh_bytes(w.bytes, "tiny.glb");
  ASSERT_EQ(back.units.size(), 1u);
  EXPECT_EQ(back.units[0].mesh.positions.size(), 4u) << "1 and 1 + 1e-12 are one float32";
  expect_same_mesh(w.decoded, back.combined());
}

TEST(GltfWrite, DecodedOfStlOutputIsRoundedToFloat) {
  // The simple formats keep doubles, except STL: `decoded` must hold the float32 positions.
  const MeshDocument obj = read_mesh_file(test::shared_mesh("spot.obj"));
  const WriteResult stl = write_mesh(obj, unit_meshes(obj), write_options(MeshFormat::kStl));
  ASSERT_EQ(stl.decoded.positions.size(), obj.units[0].mesh.positions.size());
  size_t unrounded = 0;
  for (size_t i = 0; i < stl.decoded.positions.size(); ++i) {
    const Vec3 expected = rounded_to_float(obj.units[0].mesh.positions[i]);
    if (stl.decoded.positions[i] != expected && unrounded++ < 3) {
      ADD_FAILURE() << "vertex " << i << ": " << stl.decoded.positions[i] << ", float32 "
                    << expected;
    }
  }
  EXPECT_EQ(unrounded, 0u);
  const WriteResult obj_out = write_mesh(obj, unit_meshes(obj), write_options(MeshFormat::kObj));
  expect_same_mesh(obj_out.decoded, obj.units[0].mesh);
  EXPECT_FALSE(obj_out.bytes.empty());
}

TEST(GltfWrite, ReportJsonGoesIntoAssetExtras) {
  const MeshDocument glb = read_mesh_file(test::shared_mesh("spot.glb"));
  const WriteResult w = write_mesh(
      glb, unit_meshes(glb), with_report(write_options(MeshFormat::kGltf), R"({"faces": 5856})"));
  const json doc = json::parse(w.bytes);
  EXPECT_EQ(doc["asset"]["extras"]["nonobtuse_report"]["faces"], 5856);
  EXPECT_EQ(doc["asset"]["version"], "2.0");
}

TEST(GltfWrite, OutputNormalsAreRecomputedUnitVectors) {
  const MeshDocument glb = read_mesh_file(test::shared_mesh("spot.glb"));
  const WriteResult w = write_mesh(glb, unit_meshes(glb));
  const GlbParts parts = split_glb_checked(w.bytes);
  const json& prim = parts.doc["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim["attributes"].contains("NORMAL"));
  const size_t normal = prim["attributes"]["NORMAL"].get<size_t>();
  const std::string bytes = accessor_bytes(parts, normal, 12);
  const std::vector<Vec3> expected = vertex_normals(glb.units[0].mesh);
  ASSERT_EQ(bytes.size(), expected.size() * 12);
  for (size_t i = 0; i < expected.size(); ++i) {
    float n[3];
    std::memcpy(n, bytes.data() + 12 * i, 12);
    const Vec3 v(n[0], n[1], n[2]);
    ASSERT_NEAR(v.norm(), 1.0, 1e-6) << i;
    ASSERT_NEAR((v - expected[i]).norm(), 0.0, 1e-6) << i;
  }
}

// Fields the reader does not need may hold junk the writer still meets: a primitive's
// "extensions" that is no object, a skinned node whose "name" is no string. They once escaped as
// nlohmann type errors (an internal error instead of a file); now the output is written.
TEST(GltfWrite, JunkInFieldsTheReaderSkipsIsNoInternalError) {
  std::string bin;
  append_values<float>(bin, {0, 0, 0, 1, 0, 0, 0, 1, 0});             // 0: 36 bytes
  append_values<uint16_t>(bin, {0, 1, 2, 0});                         // 36: 8 bytes
  append_values<uint8_t>(bin, {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});  // 44: 12 bytes
  json doc = json::parse(R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "skin": 0, "name": 5}], "skins": [{"joints": [0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2}, "indices": 1,
                                "extensions": 5}]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
      {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 6},
                    {"buffer": 0, "byteOffset": 44, "byteLength": 12}],
    "buffers": [{"byteLength": 56}]
  })");
  const MeshDocument read = read_mesh_bytes(make_glb(doc, bin), "junk.glb");
  for (bool draco : {false, true}) {
    SCOPED_TRACE(draco ? "draco" : "float32");
    WriteResult w;
    ASSERT_NO_THROW(
        w = write_mesh(read, unit_meshes(read), write_options(MeshFormat::kGlb, draco)));
    ASSERT_EQ(w.warnings.size(), 1u);
    EXPECT_NE(w.warnings[0].find("node '': skin removed"), std::string::npos) << w.warnings[0];
    const json out = split_glb_checked(w.bytes).doc;
    EXPECT_FALSE(out["nodes"][0].contains("skin"));
    EXPECT_EQ(out["nodes"][0]["name"], 5);
    EXPECT_EQ(out["meshes"][0]["primitives"][0].contains("extensions"), draco);
    EXPECT_EQ(read_mesh_bytes(w.bytes, "back.glb").triangle_count(), 1u);
  }
}

// ---------------------------------------------------------------------------------------------
// A hand-built document: two meshes, transforms, names, extras, a material, and primitives of
// modes TRIANGLE_STRIP (with TEXCOORD_0), POINTS and TRIANGLE_FAN (indexed, vertices permuted).

struct HandMade {
  json doc;
  std::string bin;
  std::string point_bytes;  // the POINTS primitive's position data
};

HandMade hand_made_document() {
  HandMade h;
  // Strip v0..v4 zig-zags along +x in z = 0; every triangle faces +z.
  append_values<float>(h.bin, {0, 1, 0, 0, 0, 0, 1, 1, 0, 1, 0, 0, 2, 1, 0});  // 0: 60 bytes
  append_values<float>(h.bin, {0, 0, 0, 1, 1, 0, 1, 1, 0.5f, 0.5f});           // 60: 40 bytes
  const size_t points_at = h.bin.size();
  append_values<float>(h.bin, {5, 5, 5, 6, 5, 5, 5, 6, 5.5f});  // 100: 36 bytes
  h.point_bytes = h.bin.substr(points_at);
  // Fan centre v0 = (0,0), then v1..v4 counter-clockwise around it, stored as [v2 v0 v4 v1 v3].
  append_values<float>(h.bin, {1, 1, 0, 0, 0, 0, -1, 1, 0, 1, 0, 0, 0, 1, 0});  // 136: 60 bytes
  append_values<uint16_t>(h.bin, {1, 3, 0, 4, 2, 0});                           // 196: 12 bytes
  h.doc = json::parse(R"({
    "asset": {"version": "2.0", "generator": "hand", "extras": {"k": "v"}},
    "extras": {"top": [1, 2, 3]},
    "scene": 0,
    "scenes": [{"name": "Scene", "nodes": [2], "extras": {"s": true}}],
    "nodes": [
      {"name": "StripNode", "mesh": 0, "translation": [1, 2, 3],
       "rotation": [0, 0, 0.6, 0.8], "scale": [2, 2, 2], "extras": {"tag": "a", "n": 1}},
      {"name": "FanNode", "mesh": 1, "translation": [-1, 0, 0], "extras": {"id": 7}},
      {"name": "Root", "children": [0, 1], "rotation": [0.6, 0, 0, 0.8], "scale": [1, 1, 0.5],
       "extras": {"note": "root"}}
    ],
    "materials": [{"name": "Red", "doubleSided": true, "extras": {"shader": "x"},
                   "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1],
                                            "metallicFactor": 0.25, "roughnessFactor": 0.75}}],
    "meshes": [
      {"name": "Strip", "extras": {"m": 0}, "primitives": [
        {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "mode": 5, "material": 0,
         "extras": {"p": "strip"}},
        {"attributes": {"POSITION": 2}, "mode": 0, "material": 0, "extras": {"p": "dots"}}]},
      {"name": "Fan", "primitives": [{"attributes": {"POSITION": 3}, "indices": 4, "mode": 6}]}
    ],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3",
       "min": [0, 0, 0], "max": [2, 1, 0]},
      {"bufferView": 1, "componentType": 5126, "count": 5, "type": "VEC2"},
      {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3", "name": "dots",
       "min": [5, 5, 5], "max": [6, 6, 5.5]},
      {"bufferView": 3, "componentType": 5126, "count": 5, "type": "VEC3",
       "min": [-1, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 4, "componentType": 5123, "count": 5, "type": "SCALAR"}
    ],
    "bufferViews": [
      {"buffer": 0, "byteOffset": 0, "byteLength": 60, "target": 34962},
      {"buffer": 0, "byteOffset": 60, "byteLength": 40, "target": 34962},
      {"buffer": 0, "byteOffset": 100, "byteLength": 36, "target": 34962},
      {"buffer": 0, "byteOffset": 136, "byteLength": 60, "target": 34962},
      {"buffer": 0, "byteOffset": 196, "byteLength": 10, "target": 34963}
    ],
    "buffers": [{"byteLength": 208}]
  })");
  return h;
}

void expect_faces_up(const TriangleMesh& m) {
  for (const Triangle& t : m.triangles) {
    const Vec3 n = OpenMesh::cross(m.positions[t[1]] - m.positions[t[0]],
                                   m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_GT(n[2], 0) << "triangle " << t[0] << " " << t[1] << " " << t[2] << " faces down";
  }
}

TEST(GltfDocument, StripAndFanBecomeTrianglesWithTheirWinding) {
  const HandMade h = hand_made_document();
  const MeshDocument doc = read_mesh_bytes(make_glb(h.doc, h.bin), "hand.glb");
  ASSERT_EQ(doc.units.size(), 2u) << "the POINTS primitive must not be a unit";
  EXPECT_EQ(doc.units[0].gltf_mesh, 0);
  EXPECT_EQ(doc.units[0].gltf_primitive, 0);
  EXPECT_EQ(doc.units[1].gltf_mesh, 1);
  EXPECT_EQ(doc.units[1].gltf_primitive, 0);
  EXPECT_NE(doc.units[0].name.find("Strip"), std::string::npos) << doc.units[0].name;

  const TriangleMesh& strip = doc.units[0].mesh;
  ASSERT_EQ(strip.positions.size(), 5u);
  EXPECT_EQ(strip.positions[4], Vec3(2, 1, 0));
  // The spec's strip: (v0 v1 v2), (v1 v3 v2), (v2 v3 v4).
  EXPECT_EQ(canonical_sorted(strip.triangles), canonical_sorted({{0, 1, 2}, {1, 3, 2}, {2, 3, 4}}));
  expect_faces_up(strip);

  const TriangleMesh& fan = doc.units[1].mesh;
  ASSERT_EQ(fan.positions.size(), 5u);
  // Stored order [v2 v0 v4 v1 v3]: the spec's fan (v1 v2 v0), (v2 v3 v0), (v3 v4 v0).
  EXPECT_EQ(canonical_sorted(fan.triangles), canonical_sorted({{3, 0, 1}, {0, 4, 1}, {4, 2, 1}}));
  expect_faces_up(fan);

  bool texcoord_named = false;
  for (const std::string& w : doc.warnings)
    texcoord_named |= w.find("TEXCOORD_0") != std::string::npos;
  EXPECT_TRUE(texcoord_named) << "no warning names the dropped TEXCOORD_0";
}

TEST(GltfDocument, WritingKeepsNodesMaterialsExtrasAndPointsAndValidates) {
  const HandMade h = hand_made_document();
  TempDir dir;
  const std::string input = (dir.path() / "hand.glb").string();
  spit(input, make_glb(h.doc, h.bin));
  const MeshDocument doc = read_mesh_file(input);
  ASSERT_EQ(doc.units.size(), 2u);

  std::vector<std::string> files = {input};
  struct Variant {
    const char* file;
    WriteOptions options;
  };
  const Variant variants[] = {
      {"out.glb", write_options(MeshFormat::kGlb)},
      {"out.gltf", write_options(MeshFormat::kGltf)},
      {"out_draco.glb", write_options(MeshFormat::kGlb, true)},
  };
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.file);
    const WriteResult w = write_mesh(doc, unit_meshes(doc), v.options);
    files.push_back((dir.path() / v.file).string());
    spit(files.back(), w.bytes);
    const GlbParts out = split_output(w.bytes, v.options.format);
    const json& d = out.doc;

    // Nodes (transforms, names, extras, hierarchy), scenes, materials: unchanged.
    EXPECT_EQ(d["nodes"], h.doc["nodes"]);
    EXPECT_EQ(d["scenes"], h.doc["scenes"]);
    EXPECT_EQ(d["scene"], 0);
    EXPECT_EQ(d["materials"], h.doc["materials"]);
    EXPECT_EQ(d["extras"], h.doc["extras"]);
    EXPECT_EQ(d["asset"]["extras"], h.doc["asset"]["extras"]);
    EXPECT_EQ(d["asset"]["version"], "2.0");
    ASSERT_EQ(d["meshes"].size(), 2u);
    EXPECT_EQ(d["meshes"][0]["name"], "Strip");
    EXPECT_EQ(d["meshes"][0]["extras"], h.doc["meshes"][0]["extras"]);
    EXPECT_EQ(d["meshes"][1]["name"], "Fan");
    const json& strip = d["meshes"][0]["primitives"][0];
    EXPECT_EQ(strip["material"], 0);
    EXPECT_EQ(strip["extras"], h.doc["meshes"][0]["primitives"][0]["extras"]);
    EXPECT_EQ(strip.value("mode", 4), 4) << "a written unit is a TRIANGLES primitive";
    EXPECT_FALSE(strip["attributes"].contains("TEXCOORD_0"));
    EXPECT_EQ(
        strip.contains("extensions") && strip["extensions"].contains("KHR_draco_mesh_compression"),
        v.options.draco);

    // The POINTS primitive: same fields, its accessor the same, its bytes intact.
    ASSERT_EQ(d["meshes"][0]["primitives"].size(), 2u);
    const json& points = d["meshes"][0]["primitives"][1];
    EXPECT_EQ(points["mode"], 0);
    EXPECT_EQ(points["material"], 0);
    EXPECT_EQ(points["extras"], h.doc["meshes"][0]["primitives"][1]["extras"]);
    const size_t acc = points["attributes"]["POSITION"].get<size_t>();
    json kept = d["accessors"][acc], original = h.doc["accessors"][2];
    for (json* a : {&kept, &original}) {
      a->erase("bufferView");
      a->erase("byteOffset");
    }
    EXPECT_EQ(kept, original);
    EXPECT_EQ(accessor_bytes(out, acc, 12), h.point_bytes);
    // Only what is referenced is kept: the TEXCOORD_0 accessor and the old geometry are gone.
    for (const json& a : d["accessors"]) EXPECT_NE(a.value("type", std::string()), "VEC2");

    if (v.options.draco) {
      EXPECT_NE(std::find(d["extensionsRequired"].begin(), d["extensionsRequired"].end(),
                          "KHR_draco_mesh_compression"),
                d["extensionsRequired"].end());
    } else {
      EXPECT_FALSE(d.contains("extensionsRequired"));
      // Recomputed normals of the flat strip all point up.
      const std::string normals =
          accessor_bytes(out, strip["attributes"]["NORMAL"].get<size_t>(), 12);
      ASSERT_EQ(normals.size(), 5u * 12);
      for (size_t i = 0; i < 5; ++i) {
        float n[3];
        std::memcpy(n, normals.data() + 12 * i, 12);
        EXPECT_EQ(n[0], 0.0f);
        EXPECT_EQ(n[1], 0.0f);
        EXPECT_EQ(n[2], 1.0f);
      }
    }

    // Read back: the same two units with the same triangles, no TEXCOORD warning any more.
    const MeshDocument back = read_mesh_bytes(w.bytes, v.file);
    ASSERT_EQ(back.units.size(), 2u);
    for (size_t u = 0; u < 2; ++u) {
      EXPECT_EQ(back.units[u].mesh.triangles.size(), 3u);
      if (!v.options.draco) expect_same_mesh(back.units[u].mesh, doc.units[u].mesh);
    }
    expect_same_mesh(w.decoded, back.combined());
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
  }

  const auto reports = run_validator(files);
  for (const std::string& f : files) expect_valid(reports, f);
}

// ---------------------------------------------------------------------------------------------
// Every kind of file the writer produces for the shared meshes passes the Khronos validator.

TEST(GltfValidator, WrittenSharedModelsHaveNoErrors) {
  TempDir dir;
  std::vector<std::string> files;
  std::map<std::string, size_t> expected_triangles;
  for (const char* model : test::kSharedModels) {
    const MeshDocument doc = read_mesh_file(test::shared_mesh(std::string(model) + ".draco.glb"));
    const std::vector<TriangleMesh> units = unit_meshes(doc);  // method none: the units as read
    const std::pair<const char*, WriteOptions> variants[] = {
        {".glb", write_options(MeshFormat::kGlb)},
        {".gltf", write_options(MeshFormat::kGltf)},
        {".draco.glb", write_options(MeshFormat::kGlb, true)},
    };
    for (const auto& [suffix, options] : variants) {
      const WriteResult w = write_mesh(doc, units, options);
      const std::string path = (dir.path() / (std::string(model) + suffix)).string();
      spit(path, w.bytes);
      files.push_back(path);
      expected_triangles[path] = doc.triangle_count();
      EXPECT_EQ(w.decoded.triangles.size(), doc.triangle_count()) << path;
      // The source's KHR_draco_mesh_compression is required only where the output uses it.
      const json out = split_output(w.bytes, options.format).doc;
      EXPECT_EQ(out.contains("extensionsRequired"), options.draco) << path;
      EXPECT_EQ(out.contains("extensionsUsed"), options.draco) << path;
    }
  }
  ASSERT_EQ(files.size(), 18u);
  const auto reports = run_validator(files);
  for (const std::string& f : files) {
    expect_valid(reports, f);
    EXPECT_EQ(read_mesh_file(f).triangle_count(), expected_triangles[f]) << f;
  }
}

}  // namespace
}  // namespace nonobtuse
