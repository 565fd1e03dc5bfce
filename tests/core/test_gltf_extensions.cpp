// Tests for the glTF reader's extensions (core/io/gltf_read.h): KHR_mesh_quantization and
// EXT_/KHR_meshopt_compression decode to the geometry of the float original (the files are built
// here from a shared mesh: our writer's float32 GLB, re-encoded by a small quantiser and by
// meshoptimizer's own encoder), the output is plain float32 that lists neither, extensions that
// change no geometry pass through byte-identical (a required KHR_materials_pbrSpecularGlossiness
// remeshes), and a really unknown required extension is refused by name.
#include "fixtures.h"
#include "format_test_support.h"
#include "gltf_fixtures.h"
#include "io/gltf_source.h"
#include "io/mesh_document.h"
#include "io/mesh_writer.h"
#include "io/obj_format.h"
#include "mesh/input_error.h"
#include "pipeline/remesh_job.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

using nlohmann::json;
using namespace test;

// Our writer's GLB of a mesh: POSITION and NORMAL float32, uint16 or uint32 indices, one view
// each, tightly packed.
GlbParts plain_glb(const TriangleMesh& mesh) {
  const MeshDocument doc = read_mesh_bytes(write_obj(mesh), "plain.obj");
  return split_glb(write_mesh(doc, {doc.units[0].mesh}, write_options(MeshFormat::kGlb)).bytes);
}

const GlbParts& spot_glb() {
  static const GlbParts parts = plain_glb(read_shared_obj("spot"));
  return parts;
}

const json& primitive(const GlbParts& g) {
  return g.doc["meshes"][0]["primitives"][0];
}

// The bytes of a tightly packed accessor's view.
std::string view_bytes(const GlbParts& g, size_t accessor) {
  const json& view = g.doc["bufferViews"][g.doc["accessors"][accessor]["bufferView"].get<size_t>()];
  return g.bin.substr(view.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>());
}

template <class T>
std::vector<T> values_of(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

std::string as_bytes(const void* data, size_t size) {
  return std::string(static_cast<const char*>(data), size);
}

// Appends `bytes` to `bin` at a 4-byte boundary, returns the offset.
size_t append_aligned(std::string& bin, const std::string& bytes) {
  while (bin.size() % 4 != 0) bin.push_back('\0');
  const size_t offset = bin.size();
  bin += bytes;
  return offset;
}

// Each triangle with its lowest index first, the winding kept.
std::vector<Triangle> rotated_to_lowest(std::vector<Triangle> triangles) {
  for (Triangle& t : triangles) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  }
  return triangles;
}

MeshDocument read_glb_parts(const GlbParts& g, const std::string& name) {
  return read_mesh_bytes(make_glb(g.doc, g.bin), name);
}

// The output's JSON and BIN after remeshing `doc` with method none (the writer only).
GlbParts written(const MeshDocument& doc) {
  std::vector<TriangleMesh> outputs;
  for (const MeshUnit& u : doc.units) outputs.push_back(u.mesh);
  return split_glb_checked(write_mesh(doc, outputs, write_options(MeshFormat::kGlb)).bytes);
}

bool lists(const json& doc, const char* list, const char* name) {
  if (!doc.contains(list)) return false;
  const json& l = doc[list];
  return std::find(l.begin(), l.end(), name) != l.end();
}

// Writes `g` to `dir/name` and returns the path (for the validator).
std::string save(const GlbParts& g, const TempDir& dir, const std::string& name) {
  const std::string path = (dir.path() / name).string();
  std::ofstream(path, std::ios::binary) << make_glb(g.doc, g.bin);
  return path;
}

// ---------------------------------------------------------------------------------------------
// KHR_mesh_quantization

// POSITION as normalized uint16 (and as plain int16) over the mesh's box, the node's transform
// mapping it back; NORMAL as normalized int8 in a 4-byte stride. The reader gives the stored
// local values; through the node they are the float positions within half a step.
TEST(GltfQuantization, PositionsAsNormalizedAndIntegerAccessors) {
  const GlbParts& plain = spot_glb();
  const MeshDocument reference = read_glb_parts(plain, "plain.glb");
  const TriangleMesh& ref = reference.units[0].mesh;
  const size_t pos = primitive(plain)["attributes"]["POSITION"].get<size_t>();
  const size_t nor = primitive(plain)["attributes"]["NORMAL"].get<size_t>();
  const std::vector<float> xyz = values_of<float>(view_bytes(plain, pos));
  const std::vector<float> nxyz = values_of<float>(view_bytes(plain, nor));
  const size_t n = xyz.size() / 3;
  std::array<double, 3> lo, hi;
  for (int c = 0; c < 3; ++c) {
    lo[c] = hi[c] = xyz[c];
    for (size_t i = 0; i < n; ++i) {
      lo[c] = std::min<double>(lo[c], xyz[3 * i + c]);
      hi[c] = std::max<double>(hi[c], xyz[3 * i + c]);
    }
  }
  for (bool normalized : {true, false}) {
    SCOPED_TRACE(normalized ? "normalized uint16" : "int16");
    const double steps = normalized ? 65535 : 32767;
    std::array<double, 3> scale, offset;
    std::string qbytes;
    for (int c = 0; c < 3; ++c) {
      // normalized: [0, 1] over the box; int16: [-32767, 32767] over it.
      scale[c] = normalized ? hi[c] - lo[c] : (hi[c] - lo[c]) / (2 * steps);
      offset[c] = normalized ? lo[c] : 0.5 * (lo[c] + hi[c]);
    }
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double t = (xyz[3 * i + c] - lo[c]) / (hi[c] - lo[c]);
        if (normalized) {
          const auto q = static_cast<uint16_t>(std::lround(t * steps));
          qbytes += as_bytes(&q, 2);
        } else {
          const auto q = static_cast<int16_t>(std::lround((2 * t - 1) * steps));
          qbytes += as_bytes(&q, 2);
        }
      }
      qbytes.append(2, '\0');  // each element padded to 4 bytes, as the spec requires
    }
    std::string nbytes;
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const auto q = static_cast<int8_t>(std::lround(nxyz[3 * i + c] * 127));
        nbytes += as_bytes(&q, 1);
      }
      nbytes.push_back('\0');
    }
    GlbParts g = plain;
    json& a = g.doc["accessors"][pos];
    json& view = g.doc["bufferViews"][a["bufferView"].get<size_t>()];
    view["byteOffset"] = append_aligned(g.bin, qbytes);
    view["byteLength"] = qbytes.size();
    view["byteStride"] = 8;
    a["componentType"] = normalized ? 5123 : 5122;
    a["normalized"] = normalized;
    // Bounds are of the stored values, normalized or not (glTF 2.0, 3.6.2.5).
    a["min"] = normalized ? json{0, 0, 0} : json{-steps, -steps, -steps};
    a["max"] = {steps, steps, steps};
    json& na = g.doc["accessors"][nor];
    json& nview = g.doc["bufferViews"][na["bufferView"].get<size_t>()];
    nview["byteOffset"] = append_aligned(g.bin, nbytes);
    nview["byteLength"] = nbytes.size();
    nview["byteStride"] = 4;
    na["componentType"] = 5120;
    na["normalized"] = true;
    g.doc["nodes"][0]["translation"] = offset;
    g.doc["nodes"][0]["scale"] = scale;
    g.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    g.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    g.doc["buffers"][0]["byteLength"] = g.bin.size();

    const MeshDocument doc = read_glb_parts(g, "quantized.glb");
    ASSERT_EQ(doc.units.size(), 1u);
    const TriangleMesh& m = doc.units[0].mesh;
    EXPECT_EQ(doc.units[0].input_vertices, n);
    ASSERT_EQ(m.positions.size(), ref.positions.size()) << "quantisation merged vertices";
    EXPECT_EQ(m.triangles, ref.triangles);
    double worst = 0;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        const double world = offset[c] + scale[c] * m.positions[i][c];
        const double step = (hi[c] - lo[c]) / (normalized ? steps : 2 * steps);
        worst = std::max(worst, std::abs(world - ref.positions[i][c]) / step);
      }
    }
    EXPECT_LE(worst, 0.5 + 1e-3) << "in quantisation steps";
    EXPECT_GT(worst, 0.01) << "the positions were not quantised at all";

    // Written as plain float32: the output no longer needs the extension.
    const GlbParts out = written(doc);
    EXPECT_FALSE(lists(out.doc, "extensionsUsed", "KHR_mesh_quantization")) << out.doc.dump();
    EXPECT_FALSE(lists(out.doc, "extensionsRequired", "KHR_mesh_quantization"));
    const json& out_pos =
        out.doc["accessors"][primitive(out)["attributes"]["POSITION"].get<size_t>()];
    EXPECT_EQ(out_pos["componentType"], 5126);
    EXPECT_EQ(out.doc["nodes"][0]["scale"], json(scale));  // the node still maps it back

    TempDir dir;
    const std::string in_path = save(g, dir, "in.glb"), out_path = save(out, dir, "out.glb");
    const auto reports = run_validator({in_path, out_path});
    expect_valid(reports, in_path);  // the test's own encoding is valid glTF
    expect_valid(reports, out_path);
  }
}

// A primitive the writer keeps as it was (points) with quantized positions keeps the extension
// listed; replacing the triangles does not take it away from them.
TEST(GltfQuantization, KeptPrimitivesKeepTheExtensionListed) {
  GlbParts g = plain_glb(icosphere(1));
  std::string bytes;
  for (int16_t v : {1, 2, 3, 0}) bytes += as_bytes(&v, 2);
  g.doc["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", append_aligned(g.bin, bytes)}, {"byteLength", 8}});
  g.doc["accessors"].push_back({{"bufferView", g.doc["bufferViews"].size() - 1},
                                {"componentType", 5122},
                                {"count", 1},
                                {"type", "VEC3"},
                                {"min", {1, 2, 3}},
                                {"max", {1, 2, 3}}});
  g.doc["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", g.doc["accessors"].size() - 1}}}, {"mode", 0}});
  g.doc["buffers"][0]["byteLength"] = g.bin.size();
  g.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  g.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  const GlbParts out = written(read_glb_parts(g, "points.glb"));
  EXPECT_TRUE(lists(out.doc, "extensionsUsed", "KHR_mesh_quantization"));
  EXPECT_TRUE(lists(out.doc, "extensionsRequired", "KHR_mesh_quantization"));
}

// ---------------------------------------------------------------------------------------------
// EXT_meshopt_compression / KHR_meshopt_compression

// Compresses the views of a plain GLB with meshoptimizer's encoder: each view keeps its place in
// a fallback buffer without data (buffers[1]) and gets the extension pointing into the BIN chunk.
class MeshoptEncoder {
 public:
  MeshoptEncoder(GlbParts plain, std::string extension)
      : g_(std::move(plain)), ext_(std::move(extension)), fallback_(g_.bin.size()) {}

  // The view of `accessor` as ATTRIBUTES of `stride` bytes, its elements first rewritten to
  // `raw` (count * stride bytes, already filtered by the caller if `filter` is not NONE).
  void attributes(size_t accessor, const std::string& raw, size_t stride, const char* filter) {
    const size_t count = raw.size() / stride;
    std::string out(meshopt_encodeVertexBufferBound(count, stride), '\0');
    out.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(out.data()), out.size(),
                                          raw.data(), count, stride));
    compress(accessor, out, count, stride, "ATTRIBUTES", filter);
  }
  // The index view of `accessor` in TRIANGLES or INDICES mode.
  void indices(size_t accessor, const std::vector<uint32_t>& idx, size_t stride, bool triangles) {
    std::string out(triangles ? meshopt_encodeIndexBufferBound(idx.size(), 1 << 20)
                              : meshopt_encodeIndexSequenceBound(idx.size(), 1 << 20),
                    '\0');
    auto* dst = reinterpret_cast<unsigned char*>(out.data());
    out.resize(triangles ? meshopt_encodeIndexBuffer(dst, out.size(), idx.data(), idx.size())
                         : meshopt_encodeIndexSequence(dst, out.size(), idx.data(), idx.size()));
    compress(accessor, out, idx.size(), stride, triangles ? "TRIANGLES" : "INDICES", "NONE");
  }

  // The file: the BIN chunk holds the compressed streams and the views left uncompressed; the
  // compressed views' own bytes are nowhere.
  GlbParts finish(bool required) {
    for (json& view : g_.doc["bufferViews"]) {
      if (view.contains("extensions")) continue;
      const std::string bytes =
          g_.bin.substr(view.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>());
      view["buffer"] = 0;
      view["byteOffset"] = append_aligned(compressed_, bytes);
    }
    g_.bin = compressed_;
    json fallback = {{"byteLength", fallback_}};
    fallback["extensions"][ext_] = {{"fallback", true}};
    g_.doc["buffers"] = json::array({json{{"byteLength", compressed_.size()}}, fallback});
    g_.doc["extensionsUsed"].push_back(ext_);
    if (required) g_.doc["extensionsRequired"].push_back(ext_);
    return g_;
  }
  json& doc() { return g_.doc; }

 private:
  void compress(size_t accessor, const std::string& stream, size_t count, size_t stride,
                const char* mode, const char* filter) {
    json& a = g_.doc["accessors"][accessor];
    json& view = g_.doc["bufferViews"][a["bufferView"].get<size_t>()];
    // The decoded layout lives in the fallback buffer, past the old bytes.
    while (fallback_ % 4 != 0) ++fallback_;
    view["buffer"] = 1;
    view["byteOffset"] = fallback_;
    view["byteLength"] = count * stride;
    if (std::string(mode) == "ATTRIBUTES" && stride != a_element_size(a))
      view["byteStride"] = stride;
    fallback_ += count * stride;
    json ext = {{"buffer", 0},
                {"byteOffset", append_aligned(compressed_, stream)},
                {"byteLength", stream.size()},
                {"byteStride", stride},
                {"count", count},
                {"mode", mode}};
    if (std::string(filter) != "NONE") ext["filter"] = filter;
    view["extensions"][ext_] = ext;
  }
  static size_t a_element_size(const json& a) {
    const int type = a["componentType"];
    const size_t size = type == 5120 || type == 5121 ? 1 : type == 5122 || type == 5123 ? 2 : 4;
    const std::string t = a["type"];
    return size * (t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : 4);
  }

  GlbParts g_;
  std::string ext_;
  std::string compressed_;
  size_t fallback_;
};

// Float positions (no filter) decode bit-exactly; normals through the octahedral filter into
// normalized int8 (with KHR_mesh_quantization); indices in TRIANGLES or INDICES mode; and an
// animation that passes through, its rotations through the quaternion filter and its times
// through the exponential one, ends up decoded in the output.
TEST(GltfMeshopt, DecodesToTheFloatOriginal) {
  const GlbParts& plain = spot_glb();
  const MeshDocument reference = read_glb_parts(plain, "plain.glb");
  const size_t pos = primitive(plain)["attributes"]["POSITION"].get<size_t>();
  const size_t nor = primitive(plain)["attributes"]["NORMAL"].get<size_t>();
  const size_t ind = primitive(plain)["indices"].get<size_t>();
  const std::string positions = view_bytes(plain, pos);
  const std::vector<float> normals = values_of<float>(view_bytes(plain, nor));
  const std::vector<uint16_t> idx16 = values_of<uint16_t>(view_bytes(plain, ind));
  const std::vector<uint32_t> idx(idx16.begin(), idx16.end());
  ASSERT_EQ(plain.doc["accessors"][ind]["componentType"], 5123);

  // Octahedral normals: 4 floats in (x, y, z, w), 8-bit components out.
  const size_t n = normals.size() / 3;
  std::vector<float> n4(4 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) n4[4 * i + c] = normals[3 * i + c];
  }
  std::string oct(4 * n, '\0');
  meshopt_encodeFilterOct(oct.data(), n, 4, 8, n4.data());

  // An animation of node 0: 5 keys, times through the exponential filter, rotations (unit
  // quaternions, normalized int16) through the quaternion filter.
  const float times[5] = {0, 0.25f, 0.5f, 1.0f, 2.0f};
  std::vector<float> quats;
  for (float t : times) {
    const float h = 0.5f * t;
    quats.insert(quats.end(), {0, std::sin(h), 0, std::cos(h)});
  }
  std::string exp_times(5 * 4, '\0'), quat_bytes(5 * 8, '\0');
  meshopt_encodeFilterExp(exp_times.data(), 5, 4, 23, times);
  meshopt_encodeFilterQuat(quat_bytes.data(), 5, 8, 12, quats.data());

  for (const char* extension : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
    for (bool triangles : {true, false}) {
      SCOPED_TRACE(std::string(extension) + (triangles ? ", TRIANGLES" : ", INDICES"));
      GlbParts animated = plain;
      json& d = animated.doc;
      for (const std::string& raw : {std::string(20, '\0'), std::string(40, '\0')}) {
        d["bufferViews"].push_back({{"buffer", 0},
                                    {"byteOffset", append_aligned(animated.bin, raw)},
                                    {"byteLength", raw.size()}});
      }
      const size_t views = d["bufferViews"].size();
      d["accessors"].push_back({{"bufferView", views - 2},
                                {"componentType", 5126},
                                {"count", 5},
                                {"type", "SCALAR"},
                                {"min", {0}},
                                {"max", {2}}});
      d["accessors"].push_back({{"bufferView", views - 1},
                                {"componentType", 5122},
                                {"normalized", true},
                                {"count", 5},
                                {"type", "VEC4"}});
      const size_t time_accessor = d["accessors"].size() - 2, rot_accessor = time_accessor + 1;
      const json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}};
      const json sampler = {{"input", time_accessor}, {"output", rot_accessor}};
      d["animations"] = json::array(
          {json{{"channels", json::array({channel})}, {"samplers", json::array({sampler})}}});
      d["buffers"][0]["byteLength"] = animated.bin.size();

      MeshoptEncoder enc(animated, extension);
      enc.attributes(pos, positions, 12, "NONE");
      enc.attributes(nor, oct, 4, "OCTAHEDRAL");
      enc.indices(ind, idx, 2, triangles);
      enc.attributes(time_accessor, exp_times, 4, "EXPONENTIAL");
      enc.attributes(rot_accessor, quat_bytes, 8, "QUATERNION");
      json& na = enc.doc()["accessors"][nor];
      na["componentType"] = 5120;
      na["normalized"] = true;
      enc.doc()["extensionsUsed"] = {"KHR_mesh_quantization"};
      enc.doc()["extensionsRequired"] = {"KHR_mesh_quantization"};
      const GlbParts g = enc.finish(true);
      ASSERT_LT(g.bin.size(), animated.bin.size()) << "the encoder did not compress";

      const MeshDocument doc = read_glb_parts(g, "meshopt.glb");
      ASSERT_EQ(doc.units.size(), 1u);
      // The triangle codec may rotate a triangle's corners (keeping its winding).
      EXPECT_EQ(rotated_to_lowest(doc.units[0].mesh.triangles),
                rotated_to_lowest(reference.units[0].mesh.triangles));
      if (!triangles) {
        EXPECT_EQ(doc.units[0].mesh.triangles, reference.units[0].mesh.triangles);
      }
      expect_bit_equal(doc.units[0].mesh.positions, reference.units[0].mesh.positions);
      // The document holds plain views now: no view or buffer names the extension.
      EXPECT_FALSE(lists(doc.gltf->json, "extensionsUsed", extension));
      EXPECT_FALSE(lists(doc.gltf->json, "extensionsRequired", extension));
      EXPECT_EQ(doc.gltf->json.dump().find(extension), std::string::npos);

      const GlbParts out = written(doc);
      for (const char* list : {"extensionsUsed", "extensionsRequired"}) {
        EXPECT_FALSE(lists(out.doc, list, extension)) << out.doc.dump();
        EXPECT_FALSE(lists(out.doc, list, "KHR_mesh_quantization")) << out.doc.dump();
      }
      EXPECT_EQ(out.doc.dump().find("meshopt"), std::string::npos);
      // The animation passed through, decoded: times within the exponential filter's 23 bits,
      // rotations within the quaternion filter's 12.
      const json& out_sampler = out.doc["animations"][0]["samplers"][0];
      const std::vector<float> out_times = values_of<float>(view_bytes(out, out_sampler["input"]));
      const std::vector<int16_t> out_rot =
          values_of<int16_t>(view_bytes(out, out_sampler["output"]));
      ASSERT_EQ(out_times.size(), 5u);
      ASSERT_EQ(out_rot.size(), 20u);
      for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(out_times[k], times[k], 1e-6);
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(out_rot[4 * k + c] / 32767.0, quats[4 * k + c], 2e-3);
      }
      // Re-read, the output has the same geometry.
      const MeshDocument back = read_mesh_bytes(make_glb(out.doc, out.bin), "out.glb");
      expect_bit_equal(back.units[0].mesh.positions, reference.units[0].mesh.positions);

      TempDir dir;
      const std::string in_path = save(g, dir, "in.glb"), out_path = save(out, dir, "out.glb");
      const auto reports = run_validator({in_path, out_path});
      if (std::string(extension) == "EXT_meshopt_compression") expect_valid(reports, in_path);
      expect_valid(reports, out_path);
    }
  }
}

// Float positions through the exponential filter lose their low mantissa bits only.
TEST(GltfMeshopt, ExponentialFilterOnPositions) {
  const GlbParts& plain = spot_glb();
  const MeshDocument reference = read_glb_parts(plain, "plain.glb");
  const size_t pos = primitive(plain)["attributes"]["POSITION"].get<size_t>();
  const std::vector<float> xyz = values_of<float>(view_bytes(plain, pos));
  std::string filtered(xyz.size() * 4, '\0');
  meshopt_encodeFilterExp(filtered.data(), xyz.size() / 3, 12, 15, xyz.data());
  MeshoptEncoder enc(plain, "EXT_meshopt_compression");
  enc.attributes(pos, filtered, 12, "EXPONENTIAL");
  const MeshDocument doc = read_glb_parts(enc.finish(false), "exp.glb");
  const TriangleMesh& m = doc.units[0].mesh;
  const TriangleMesh& ref = reference.units[0].mesh;
  ASSERT_EQ(m.positions.size(), ref.positions.size());
  EXPECT_EQ(m.triangles, ref.triangles);
  double worst = 0;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    worst = std::max(worst, (m.positions[i] - ref.positions[i]).norm());
  }
  EXPECT_GT(worst, 0);     // 15 mantissa bits are not float32's 24
  EXPECT_LT(worst, 1e-3);  // but close: spot spans about 2 units
}

// ---------------------------------------------------------------------------------------------
// Extensions that change no geometry

// A material that needs KHR_materials_pbrSpecularGlossiness (required, with a texture under
// KHR_texture_transform and a KTX2 source under KHR_texture_basisu), lights, variants, XMP: the
// job remeshes with the default method, and every one of them comes out byte-identical.
TEST(GltfPassThrough, RequiredSpecularGlossinessMaterialRemeshesUnchanged) {
  // A squashed sphere: its flat triangles are obtuse, so the default method must replace them.
  TriangleMesh sphere = icosphere(2);
  for (Vec3& p : sphere.positions) p[2] *= 0.25;
  GlbParts g = plain_glb(sphere);
  json& d = g.doc;
  const std::string png = "\x89PNG\r\n\x1a\n fake png bytes",
                    ktx2 = "\xabKTX 20\xbb\r\n\x1a\n fake";
  for (const std::string& image : {png, ktx2}) {
    d["bufferViews"].push_back({{"buffer", 0},
                                {"byteOffset", append_aligned(g.bin, image)},
                                {"byteLength", image.size()}});
  }
  const size_t views = d["bufferViews"].size();
  d["buffers"][0]["byteLength"] = g.bin.size();
  d["images"] = {{{"bufferView", views - 2}, {"mimeType", "image/png"}},
                 {{"bufferView", views - 1}, {"mimeType", "image/ktx2"}}};
  d["textures"] = {{{"source", 0}, {"extensions", {{"KHR_texture_basisu", {{"source", 1}}}}}}};
  d["materials"] = json::parse(R"([{
    "name": "spec-gloss",
    "extensions": {
      "KHR_materials_pbrSpecularGlossiness": {
        "diffuseFactor": [0.5, 0.25, 0.125, 1.0],
        "specularFactor": [0.1, 0.2, 0.3],
        "glossinessFactor": 0.75,
        "diffuseTexture": {"index": 0, "texCoord": 0,
          "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "scale": [2, 2],
                                                   "rotation": 0.3}}}},
      "KHR_materials_emissive_strength": {"emissiveStrength": 4.5}},
    "extras": {"note": "kept"}}, {"name": "variant-b"}])");
  d["meshes"][0]["primitives"][0]["material"] = 0;
  d["meshes"][0]["primitives"][0]["extensions"] = json::parse(
      R"({"KHR_materials_variants": {"mappings": [{"material": 1, "variants": [0]}]}})");
  d["extensions"] = json::parse(R"({
    "KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 0.9, 0.8], "intensity": 20}]},
    "KHR_materials_variants": {"variants": [{"name": "b"}]},
    "KHR_xmp_json_ld": {"packets": [{"@context": {"dc": "http://purl.org/dc/elements/1.1/"},
                                     "dc:creator": ["nonobtuse tests"]}]}})");
  d["nodes"][0]["extensions"] = {{"KHR_lights_punctual", {{"light", 0}}}};
  d["asset"]["extensions"] = {{"KHR_xmp_json_ld", {{"packet", 0}}}};
  d["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness",
                         "KHR_materials_emissive_strength",
                         "KHR_texture_transform",
                         "KHR_texture_basisu",
                         "KHR_lights_punctual",
                         "KHR_materials_variants",
                         "KHR_xmp_json_ld"};
  d["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness", "KHR_texture_transform",
                             "KHR_texture_basisu"};
  const std::string input = make_glb(d, g.bin);

  JobOptions job;  // the default method (local), as `nonobtuse remesh` runs it
  job.write = write_options(MeshFormat::kGlb);
  const JobResult result =
      run_remesh_job([&] { return read_mesh_bytes(input, "specgloss.glb"); }, job);
  const GlbParts out = split_glb_checked(result.bytes);
  EXPECT_GT(result.report.output.faces, 0u);
  EXPECT_NE(out.doc["accessors"][primitive(out)["attributes"]["POSITION"].get<size_t>()]["count"],
            d["accessors"][primitive(g)["attributes"]["POSITION"].get<size_t>()]["count"])
      << "not remeshed";
  EXPECT_GT(result.report.input.obtuse_triangles, 0u);
  EXPECT_EQ(result.report.output.obtuse_triangles, 0u);
  // Byte-identical: the input's JSON of each object (our serialisation of the input document)
  // appears verbatim in the output's JSON chunk, and the parsed objects are equal.
  const std::string out_text = split_glb(result.bytes).doc.dump();
  for (const char* key :
       {"materials", "textures", "extensions", "extensionsUsed", "extensionsRequired"}) {
    SCOPED_TRACE(key);
    EXPECT_EQ(out.doc[key], d[key]);
    EXPECT_NE(out_text.find(d[key].dump()), std::string::npos) << d[key].dump();
  }
  EXPECT_EQ(primitive(out)["extensions"], d["meshes"][0]["primitives"][0]["extensions"]);
  EXPECT_EQ(primitive(out)["material"], 0);
  EXPECT_EQ(out.doc["nodes"][0]["extensions"], d["nodes"][0]["extensions"]);
  EXPECT_EQ(out.doc["asset"]["extensions"], d["asset"]["extensions"]);
  // The images' bytes too.
  for (int i = 0; i < 2; ++i) {
    const json& view = out.doc["bufferViews"][out.doc["images"][i]["bufferView"].get<size_t>()];
    EXPECT_EQ(out.bin.substr(view["byteOffset"].get<size_t>(), view["byteLength"].get<size_t>()),
              i == 0 ? png : ktx2);
  }
}

// Each extension the reader passes through may be required on its own; a really unknown one,
// or one that ties data to the replaced vertices, is refused by name.
TEST(GltfPassThrough, WhichRequiredExtensionsAreAccepted) {
  const GlbParts base = plain_glb(icosphere(0));
  for (const char* name : {"KHR_materials_pbrSpecularGlossiness",
                           "KHR_materials_unlit",
                           "KHR_materials_clearcoat",
                           "KHR_materials_transmission",
                           "KHR_materials_volume",
                           "KHR_materials_ior",
                           "KHR_materials_specular",
                           "KHR_materials_sheen",
                           "KHR_materials_iridescence",
                           "KHR_materials_anisotropy",
                           "KHR_materials_emissive_strength",
                           "KHR_materials_dispersion",
                           "KHR_materials_diffuse_transmission",
                           "KHR_materials_variants",
                           "KHR_texture_transform",
                           "KHR_texture_basisu",
                           "EXT_texture_webp",
                           "EXT_texture_avif",
                           "MSFT_texture_dds",
                           "KHR_lights_punctual",
                           "EXT_lights_image_based",
                           "KHR_xmp_json_ld",
                           "KHR_xmp",
                           "KHR_animation_pointer",
                           "KHR_node_visibility",
                           "KHR_mesh_quantization",
                           "KHR_draco_mesh_compression",
                           "EXT_meshopt_compression",
                           "KHR_meshopt_compression"}) {
    SCOPED_TRACE(name);
    GlbParts g = base;
    g.doc["extensionsUsed"] = {name};
    g.doc["extensionsRequired"] = {name};
    EXPECT_EQ(read_glb_parts(g, "ok.glb").triangle_count(), 20u);
  }
  for (const char* name : {"EXT_future_geometry", "CESIUM_primitive_outline", "EXT_mesh_features",
                           "EXT_mesh_gpu_instancing", "KHR_materials"}) {
    SCOPED_TRACE(name);
    GlbParts g = base;
    g.doc["extensionsUsed"] = {"KHR_materials_unlit", name};
    g.doc["extensionsRequired"] = {"KHR_materials_unlit", name};
    try {
      read_glb_parts(g, "unknown.glb");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.code(), InputErrorCode::kUnsupported);
      EXPECT_NE(std::string(e.what()).find("required extension \"" + std::string(name) + "\""),
                std::string::npos)
          << e.what();
    }
    // Used but not required, it passes through.
    g.doc.erase("extensionsRequired");
    EXPECT_EQ(read_glb_parts(g, "used.glb").triangle_count(), 20u);
  }
}

// ---------------------------------------------------------------------------------------------
// Accessors

// Issue 15's plane: 2 triangles in a document that also holds a zero-length buffer view (as
// converters emit; glTF issue #201). The reader must give exactly the plane, never garbage, and
// the default job must remesh it; POSITION read through the empty view is an error naming the
// accessor.
TEST(GltfAccessors, ZeroLengthViewPlane) {
  GlbParts g;
  append_values<float>(g.bin, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  append_values<uint16_t>(g.bin, {0, 1, 2, 0, 2, 3});
  g.doc = json::parse(R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"name": "plane", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [
      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 60, "byteLength": 0},
                    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "buffers": [{"byteLength": 60}]})");
  const std::string bytes = make_glb(g.doc, g.bin);
  const MeshDocument doc = read_mesh_bytes(bytes, "plane.glb");
  ASSERT_EQ(doc.units.size(), 1u);
  EXPECT_EQ(doc.units[0].mesh.positions,
            (std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}));
  EXPECT_EQ(doc.units[0].mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  JobOptions job;
  job.write = write_options(MeshFormat::kGlb);
  const JobResult result = run_remesh_job([&] { return read_mesh_bytes(bytes, "plane.glb"); }, job);
  EXPECT_GE(result.report.output.faces, 2u);

  GlbParts broken = g;
  broken.doc["accessors"][0]["bufferView"] = 0;
  try {
    read_glb_parts(broken, "broken.glb");
    ADD_FAILURE() << "read positions from an empty view";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kOutOfRange);
    EXPECT_NE(std::string(e.what()).find("accessors[0]"), std::string::npos) << e.what();
  }
}

// What exporters write around empty data, which glTF 2.0's minimums (count >= 1, byteLength >= 1)
// forbid but which holds nothing that could be out of range: an unused accessor of count 0 on the
// empty view, a second primitive whose indices are such an accessor, an empty buffer without uri.
// Each reads as the plane (an empty primitive is kept as it is, no unit) and the default job
// writes the plane remeshed.
TEST(GltfAccessors, EmptyAccessorsOnEmptyViewsAreNoError) {
  GlbParts g;
  append_values<float>(g.bin, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  append_values<uint16_t>(g.bin, {0, 1, 2, 0, 2, 3});
  const json plane = json::parse(R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 12},
                    {"buffer": 0, "byteOffset": 60, "byteLength": 0}],
    "buffers": [{"byteLength": 60}]})");
  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    size_t primitives;  // of mesh 0, in the input and the output
  };
  const std::vector<Case> cases = {
      {"unused accessor of count 0",
       [](json& d) {
         d["accessors"].push_back(
             {{"bufferView", 2}, {"componentType", 5126}, {"count", 0}, {"type", "VEC2"}});
       },
       1},
      {"primitive with indices of count 0",
       [](json& d) {
         d["accessors"].push_back(
             {{"bufferView", 2}, {"componentType", 5123}, {"count", 0}, {"type", "SCALAR"}});
         d["meshes"][0]["primitives"].push_back(
             {{"attributes", {{"POSITION", 0}}}, {"indices", 2}});
       },
       2},
      {"empty buffer without uri",
       [](json& d) {
         d["buffers"].push_back({{"byteLength", 0}});
         d["bufferViews"][2]["buffer"] = 1;
         d["bufferViews"][2]["byteOffset"] = 0;
       },
       1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    json d = plane;
    c.edit(d);
    const std::string bytes = make_glb(d, g.bin);
    const MeshDocument doc = read_mesh_bytes(bytes, "empty.glb");
    ASSERT_EQ(doc.units.size(), 1u);
    EXPECT_EQ(doc.units[0].mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_TRUE(doc.warnings.empty()) << doc.warnings[0];
    JobOptions job;
    job.write = write_options(MeshFormat::kGlb);
    const JobResult result =
        run_remesh_job([&] { return read_mesh_bytes(bytes, "empty.glb"); }, job);
    EXPECT_GE(result.report.output.faces, 2u);
    const GlbParts out = split_glb_checked(result.bytes);
    EXPECT_EQ(out.doc["meshes"][0]["primitives"].size(), c.primitives);
    const MeshDocument back = read_mesh_bytes(result.bytes, "back.glb");
    EXPECT_EQ(back.units.size(), 1u);
  }
  // A file whose only triangle primitive is empty has nothing to remesh.
  json only_empty = plane;
  only_empty["accessors"][1]["count"] = 0;
  only_empty["bufferViews"][1]["byteLength"] = 0;
  try {
    read_mesh_bytes(make_glb(only_empty, g.bin), "nothing.glb");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kEmpty);
    EXPECT_NE(std::string(e.what()).find("1 without triangles"), std::string::npos) << e.what();
  }
  // An accessor of count 0 must still start inside its view.
  json d = plane;
  d["accessors"].push_back({{"bufferView", 2},
                            {"byteOffset", 4},
                            {"componentType", 5126},
                            {"count", 0},
                            {"type", "VEC2"}});
  try {
    read_mesh_bytes(make_glb(d, g.bin), "offset.glb");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kOutOfRange);
    EXPECT_NE(std::string(e.what()).find("accessors[2]"), std::string::npos) << e.what();
  }
  // An empty buffer without uri cannot back a view with bytes.
  d = plane;
  d["buffers"].push_back({{"byteLength", 0}});
  d["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}});
  try {
    read_mesh_bytes(make_glb(d, g.bin), "nobytes.glb");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), InputErrorCode::kOutOfRange);
    EXPECT_NE(std::string(e.what()).find("bufferViews[3]"), std::string::npos) << e.what();
  }
}

// An accessor without bufferView reads as zeros (glTF 2.0, 5.1.1), then takes its sparse
// substitutions: here the plane's positions are zeros with vertices 1..3 substituted.
TEST(GltfAccessors, NoBufferViewReadsAsZerosThenSparse) {
  GlbParts g;
  append_values<float>(g.bin, {1, 0, 0, 1, 1, 0, 0, 1, 0});
  append_values<uint16_t>(g.bin, {0, 1, 2, 0, 2, 3, 1, 2, 3, 0});
  g.doc = json::parse(R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [
      {"componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0],
       "sparse": {"count": 3, "indices": {"bufferView": 2, "componentType": 5123},
                  "values": {"bufferView": 0}}},
      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 6}],
    "buffers": [{"byteLength": 56}]})");
  const MeshDocument doc = read_glb_parts(g, "sparse.glb");
  EXPECT_EQ(doc.units[0].mesh.positions,
            (std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}));
  // Without the sparse part: four zeros, which is no error of the reader's (every face is
  // degenerate, which the job reports).
  g.doc["accessors"][0].erase("sparse");
  const MeshDocument zeros = read_glb_parts(g, "zeros.glb");
  EXPECT_EQ(zeros.units[0].input_vertices, 4u);
  for (const Vec3& p : zeros.units[0].mesh.positions) EXPECT_EQ(p, Vec3(0, 0, 0));
}

}  // namespace
}  // namespace nonobtuse
