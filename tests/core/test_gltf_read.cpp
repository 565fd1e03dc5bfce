// Tests for the glTF reader (core/io/gltf_read.cpp behind read_mesh_file/bytes): the shared
// .glb and .draco.glb files against their .obj originals, raw .drc, hand-built documents with
// strided and sparse accessors, external .bin buffers (and their refusal for uploads
// and for paths leaving the file's directory), and the welding of per-face vertices.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "mesh/input_error.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace test;

const std::map<std::string, size_t> kObjTriangles = {
    {"stanford-bunny", 69451}, {"spot", 5856},   {"fandisk", 12946},
    {"rocker-arm", 20088},     {"homer", 12000}, {"cheburashka", 13334}};

bool bit_equal(const Vec3& a, const Vec3& b) {
  for (int k = 0; k < 3; ++k) {
    if (std::bit_cast<uint64_t>(a[k]) != std::bit_cast<uint64_t>(b[k])) return false;
  }
  return true;
}

class GltfReadShared : public testing::TestWithParam<const char*> {};

TEST_P(GltfReadShared, GlbHoldsTheObjPositionsRoundedToFloat) {
  const std::string model = GetParam();
  const MeshDocument obj = read_mesh_file(test::shared_mesh(model + ".obj"));
  const MeshDocument glb = read_mesh_file(test::shared_mesh(model + ".glb"));
  ASSERT_EQ(obj.units.size(), 1u);
  ASSERT_EQ(glb.units.size(), 1u);
  EXPECT_EQ(glb.format, MeshFormat::kGlb);
  ASSERT_NE(glb.gltf, nullptr);
  EXPECT_EQ(obj.triangle_count(), kObjTriangles.at(model));
  EXPECT_EQ(glb.triangle_count(), kObjTriangles.at(model));
  EXPECT_EQ(glb.units[0].gltf_mesh, 0);
  EXPECT_EQ(glb.units[0].gltf_primitive, 0);
  EXPECT_TRUE(glb.warnings.empty()) << glb.warnings.front();

  // The glb was made from the obj in the same vertex and face order, float32 positions; the obj
  // has no duplicate positions, so welding changes nothing (unreferenced vertices are kept).
  const TriangleMesh& o = obj.units[0].mesh;
  const TriangleMesh& g = glb.units[0].mesh;
  EXPECT_EQ(glb.units[0].input_vertices, o.positions.size());
  ASSERT_EQ(g.positions.size(), o.positions.size());
  size_t differing = 0;
  for (size_t i = 0; i < o.positions.size(); ++i) {
    if (!bit_equal(g.positions[i], rounded_to_float(o.positions[i])) && differing++ < 5) {
      ADD_FAILURE() << "vertex " << i << ": glb " << g.positions[i] << ", obj " << o.positions[i];
    }
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(g.triangles, o.triangles);
}

TEST_P(GltfReadShared, DracoGlbIsTheObjWithinHalfAQuantisationStep) {
  const std::string model = GetParam();
  const MeshDocument obj = read_mesh_file(test::shared_mesh(model + ".obj"));
  const MeshDocument draco = read_mesh_file(test::shared_mesh(model + ".draco.glb"));
  ASSERT_EQ(draco.units.size(), 1u);
  EXPECT_EQ(draco.format, MeshFormat::kGlb);
  EXPECT_EQ(draco.triangle_count(), kObjTriangles.at(model));
  const TriangleMesh& o = obj.units[0].mesh;
  const TriangleMesh& d = draco.units[0].mesh;
  for (const Triangle& t : d.triangles) {
    for (uint32_t v : t) ASSERT_LT(v, d.positions.size());
  }
  // 14 bits (glTF-Transform's default for positions, as the shared README says).
  expect_quantised_copy(d, o, 14);

  DistanceOptions few{.samples_per_side = 20000};
  const SurfaceDistance dist = surface_distance(d, o, few);
  EXPECT_LT(dist.hausdorff, 1e-4 * dist.bbox_diagonal) << dist;
  EXPECT_GT(dist.hausdorff, 0) << "Draco quantisation should move some vertex";
}

INSTANTIATE_TEST_SUITE_P(GltfShared, GltfReadShared, testing::ValuesIn(test::kSharedModels),
                         model_test_name);

TEST(GltfRead, RawDracoBitstreamDecodesLikeTheGlbPrimitive) {
  const std::string bytes = slurp(test::shared_mesh("spot.draco.glb"));
  const GlbParts parts = split_glb(bytes);
  const json& view = parts.doc["bufferViews"][0];
  const std::string drc =
      parts.bin.substr(view.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>());
  const MeshDocument raw = read_mesh_bytes(drc, "spot.drc");
  EXPECT_EQ(raw.format, MeshFormat::kDraco);
  EXPECT_EQ(raw.gltf, nullptr);
  ASSERT_EQ(raw.units.size(), 1u);
  const MeshDocument glb = read_mesh_bytes(bytes, "spot.draco.glb");
  ASSERT_EQ(glb.units.size(), 1u);
  EXPECT_EQ(raw.units[0].mesh.triangles, glb.units[0].mesh.triangles);
  ASSERT_EQ(raw.units[0].mesh.positions.size(), glb.units[0].mesh.positions.size());
  for (size_t i = 0; i < raw.units[0].mesh.positions.size(); ++i) {
    ASSERT_TRUE(bit_equal(raw.units[0].mesh.positions[i], glb.units[0].mesh.positions[i])) << i;
  }
  // The same bytes read from a .drc file.
  TempDir dir;
  spit(dir.path() / "spot.drc", drc);
  EXPECT_EQ(read_mesh_file((dir.path() / "spot.drc").string()).triangle_count(), 5856u);
}

TEST(GltfRead, FormatIsSniffedFromTheBytes) {
  const std::string glb = slurp(test::shared_mesh("spot.glb"));
  EXPECT_EQ(sniff_format(glb), MeshFormat::kGlb);
  EXPECT_EQ(sniff_format("  {\"asset\":{}}"), MeshFormat::kGltf);
  EXPECT_EQ(format_from_path("a/B.GLTF"), MeshFormat::kGltf);
  EXPECT_EQ(format_from_path("x.draco.glb"), MeshFormat::kGlb);
  EXPECT_EQ(read_mesh_bytes(glb, "upload").triangle_count(), 5856u);
}

TEST(GltfRead, StridedAndOffsetAccessorsAndSparse) {
  // Positions interleaved with a 4-byte pad (stride 16) behind an 8-byte accessor offset, and a
  // sparse accessor moving vertex 2.
  std::string bin(8, '\x7F');
  const float xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  for (const auto& p : xyz) {
    append_values<float>(bin, {p[0], p[1], p[2]});
    append_values<float>(bin, {99});
  }
  const size_t idx_at = bin.size();
  append_values<uint8_t>(bin, {0, 1, 2, 2, 1, 3, 0, 0});
  const size_t sparse_at = bin.size();
  append_values<uint32_t>(bin, {2});
  append_values<float>(bin, {0, 2, 0});
  json doc = {{"asset", {{"version", "2.0"}}},
              {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
              {"accessors",
               {{{"bufferView", 0},
                 {"byteOffset", 8},
                 {"componentType", 5126},
                 {"count", 4},
                 {"type", "VEC3"},
                 {"sparse",
                  {{"count", 1},
                   {"indices", {{"bufferView", 2}, {"componentType", 5125}}},
                   {"values", {{"bufferView", 2}, {"byteOffset", 4}}}}}},
                {{"bufferView", 1}, {"componentType", 5121}, {"count", 6}, {"type", "SCALAR"}}}},
              {"bufferViews",
               {{{"buffer", 0}, {"byteLength", idx_at}, {"byteStride", 16}},
                {{"buffer", 0}, {"byteOffset", idx_at}, {"byteLength", 6}},
                {{"buffer", 0}, {"byteOffset", sparse_at}, {"byteLength", 16}}}},
              {"buffers", {{{"byteLength", bin.size()}}}}};
  const MeshDocument m = read_mesh_bytes(make_glb(doc, bin), "strided.glb");
  ASSERT_EQ(m.units.size(), 1u);
  const TriangleMesh& mesh = m.units[0].mesh;
  ASSERT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.positions[1], Vec3(1, 0, 0));
  EXPECT_EQ(mesh.positions[2], Vec3(0, 2, 0));
  EXPECT_EQ(mesh.positions[3], Vec3(1, 1, 0));
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {2, 1, 3}}));
}

// ---------------------------------------------------------------------------------------------
// Seams: glTF splits vertices wherever an attribute (normal, UV) differs; the reader welds them.

// A unit cube stored per face (24 vertices, flat normals), outward counter-clockwise.
std::pair<json, std::string> per_face_cube() {
  std::string positions, normals, indices;
  uint16_t base = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {1, -1}) {
      Vec3 n(0, 0, 0), u(0, 0, 0), v(0, 0, 0);
      n[axis] = sign;
      u[(axis + 1) % 3] = 1;
      v[(axis + 2) % 3] = 1;
      if (sign < 0) std::swap(u, v);  // keep u x v = n
      for (auto [a, b] : std::array<std::pair<int, int>, 4>{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}) {
        const Vec3 p = 0.5 * n + 0.5 * a * u + 0.5 * b * v;
        append_values<float>(positions, {float(p[0]), float(p[1]), float(p[2])});
        append_values<float>(normals, {float(n[0]), float(n[1]), float(n[2])});
      }
      append_values<uint16_t>(indices, {uint16_t(base), uint16_t(base + 1), uint16_t(base + 2),
                                        uint16_t(base), uint16_t(base + 2), uint16_t(base + 3)});
      base += 4;
    }
  }
  std::string bin = positions + normals + indices;
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", json::array({0})}}}},
      {"nodes", {{{"mesh", 0}, {"name", "cube"}}}},
      {"meshes",
       {{{"name", "Cube"},
         {"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 24},
         {"type", "VEC3"},
         {"min", {-0.5, -0.5, -0.5}},
         {"max", {0.5, 0.5, 0.5}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 24}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 288}},
        {{"buffer", 0}, {"byteOffset", 288}, {"byteLength", 288}},
        {{"buffer", 0}, {"byteOffset", 576}, {"byteLength", 72}}}},
      {"buffers", {{{"byteLength", bin.size()}}}}};
  return {doc, bin};
}

TEST(GltfRead, SeamVerticesAreWeldedIntoAClosedCube) {
  const auto [doc, bin] = per_face_cube();
  const MeshDocument m = read_mesh_bytes(make_glb(doc, bin), "cube.glb");
  ASSERT_EQ(m.units.size(), 1u);
  EXPECT_EQ(m.units[0].input_vertices, 24u);
  const TriangleMesh& cube = m.units[0].mesh;
  EXPECT_EQ(cube.positions.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  const MeshQuality q = measure_quality(cube);
  EXPECT_EQ(q.boundary_edges, 0u) << q;
  EXPECT_EQ(q.non_manifold_edges, 0u) << q;
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u) << q;
  EXPECT_EQ(q.components, 1u) << q;
  EXPECT_EQ(q.euler_characteristic, 2);
  EXPECT_NEAR(q.area, 6.0, 1e-12);
  EXPECT_TRUE(m.warnings.empty()) << "NORMAL is recomputed, not a dropped attribute";
}

// ---------------------------------------------------------------------------------------------
// External buffers: allowed for files on disk next to the .gltf, refused for uploads and for
// any path that leaves the .gltf's directory.

class GltfExternal : public testing::Test {
 protected:
  void SetUp() override {
    const GlbParts parts = split_glb(slurp(test::shared_mesh("spot.glb")));
    doc_ = parts.doc;
    bin_ = parts.bin;
  }
  std::string with_uri(const std::string& uri) const {
    json d = doc_;
    d["buffers"][0]["uri"] = uri;
    return d.dump();
  }
  void expect_refused(const fs::path& gltf, InputErrorCode code, const std::string& needle) {
    try {
      read_mesh_file(gltf.string());
      ADD_FAILURE() << gltf << " was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("buffers[0]"), std::string::npos) << e.what();
    }
  }
  json doc_;
  std::string bin_;
  TempDir dir_;
};

TEST_F(GltfExternal, SiblingBinIsReadFromDisk) {
  spit(dir_.path() / "spot.gltf", with_uri("spot.bin"));
  spit(dir_.path() / "spot.bin", bin_);
  const MeshDocument ext = read_mesh_file((dir_.path() / "spot.gltf").string());
  EXPECT_EQ(ext.format, MeshFormat::kGltf);
  const MeshDocument glb = read_mesh_file(test::shared_mesh("spot.glb"));
  ASSERT_EQ(ext.units.size(), 1u);
  EXPECT_EQ(ext.triangle_count(), 5856u);
  EXPECT_EQ(ext.units[0].mesh.triangles, glb.units[0].mesh.triangles);
  EXPECT_EQ(ext.units[0].mesh.positions, glb.units[0].mesh.positions);

  // Percent-encoded names and a subdirectory inside the .gltf's directory are fine too.
  fs::create_directories(dir_.path() / "data dir");
  spit(dir_.path() / "data dir" / "spot.bin", bin_);
  spit(dir_.path() / "spot2.gltf", with_uri("data%20dir/spot.bin"));
  EXPECT_EQ(read_mesh_file((dir_.path() / "spot2.gltf").string()).triangle_count(), 5856u);
}

TEST_F(GltfExternal, UploadsMayNotReadFiles) {
  spit(dir_.path() / "spot.bin", bin_);
  const std::string text = with_uri("spot.bin");
  try {
    read_mesh_bytes(text, "upload.gltf");
    ADD_FAILURE() << "an upload read a local file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kUnsupported) << e.what();
    EXPECT_NE(std::string(e.what()).find("spot.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("buffers[0]"), std::string::npos) << e.what();
  }
  // And a file read with external files switched off behaves like an upload.
  spit(dir_.path() / "spot.gltf", text);
  ReadOptions no_files;
  no_files.allow_external_files = false;
  try {
    read_mesh_file((dir_.path() / "spot.gltf").string(), no_files);
    ADD_FAILURE() << "allow_external_files = false was ignored";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kUnsupported) << e.what();
  }
}

TEST_F(GltfExternal, PathsOutsideTheDirectoryAreRefused) {
  // x.bin exists one level up, so only the check can stop these.
  spit(dir_.path() / "x.bin", bin_);
  fs::create_directories(dir_.path() / "sub");
  const fs::path gltf = dir_.path() / "sub" / "evil.gltf";
  for (const std::string& uri :
       std::vector<std::string>{"../x.bin", "%2E%2E/x.bin", "a/../../x.bin", "..%2Fx.bin"}) {
    SCOPED_TRACE(uri);
    spit(gltf, with_uri(uri));
    expect_refused(gltf, InputErrorCode::kUnsupported, uri);
  }
  for (const std::string& uri :
       std::vector<std::string>{"/etc/passwd", (dir_.path() / "x.bin").string()}) {
    SCOPED_TRACE(uri);
    spit(gltf, with_uri(uri));
    expect_refused(gltf, InputErrorCode::kUnsupported, uri);
  }
}

TEST_F(GltfExternal, MissingOrShortBinIsAnError) {
  const fs::path gltf = dir_.path() / "spot.gltf";
  spit(gltf, with_uri("missing.bin"));
  expect_refused(gltf, InputErrorCode::kUnreadable, "missing.bin");
  spit(dir_.path() / "short.bin", std::string_view(bin_).substr(0, bin_.size() / 2));
  spit(gltf, with_uri("short.bin"));
  expect_refused(gltf, InputErrorCode::kTruncated, "declares 70296 bytes");
}

}  // namespace
}  // namespace nonobtuse
