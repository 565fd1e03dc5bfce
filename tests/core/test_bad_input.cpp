// Bad input for the glTF / GLB / Draco readers: every error the issue lists gets its code and a
// message naming the field, accessor or offset at fault; truncations, corrupt Draco data, absurd
// sizes and bounded random mutations must throw InputError, never crash or allocate wildly.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "mesh/input_error.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

using nlohmann::json;
using namespace test;

void put_u32(std::string& bytes, size_t offset, uint32_t value) {
  std::memcpy(bytes.data() + offset, &value, 4);
}

// Reads `bytes` expecting an InputError with `code` whose message holds every needle.
void expect_error(std::string_view bytes, InputErrorCode code,
                  std::initializer_list<std::string_view> needles,
                  MeshFormat format = MeshFormat::kUnknown, const ReadOptions& options = {}) {
  try {
    const MeshDocument doc = read_mesh_bytes(bytes, "bad.glb", format, options);
    ADD_FAILURE() << "read " << doc.triangle_count() << " triangles, expected error "
                  << to_string(code);
  } catch (const InputError& e) {
    EXPECT_EQ(to_string(e.code()), std::string(to_string(code))) << e.what();
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.glb", 0), 0u) << "the message should name the file: " << message;
    for (std::string_view needle : needles) {
      EXPECT_NE(message.find(needle), std::string::npos)
          << "'" << needle << "' missing from: " << message;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

// Reads `bytes`: either a document whose triangles index its positions and whose positions are
// finite, or an InputError. Returns true if it threw.
bool read_or_input_error(std::string_view bytes, const std::string& what) {
  try {
    const MeshDocument doc = read_mesh_bytes(bytes, what);
    EXPECT_FALSE(doc.units.empty()) << what;
    for (const MeshUnit& u : doc.units) {
      for (const Triangle& t : u.mesh.triangles) {
        for (uint32_t v : t) EXPECT_LT(v, u.mesh.positions.size()) << what;
      }
      for (const Vec3& p : u.mesh.positions) {
        EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) << what;
      }
    }
    return false;
  } catch (const InputError&) {
    return true;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not an InputError: " << e.what();
    return true;
  }
}

// One triangle: POSITION accessor 0 (3 x VEC3 float, bytes 0..35), indices accessor 1
// (3 x uint16, bytes 36..41).
struct Triangle1 {
  json doc;
  std::string bin;
  Triangle1() {
    append_values<float>(bin, {0, 0, 0, 1, 0, 0, 0, 1, 0});
    append_values<uint16_t>(bin, {0, 1, 2, 0});
    doc = json::parse(R"({
      "asset": {"version": "2.0"},
      "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
         "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                      {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "buffers": [{"byteLength": 44}]
    })");
  }
  std::string glb() const { return make_glb(doc, bin); }
};

TEST(BadInput, TheSmallFixtureIsValid) {
  const MeshDocument doc = read_mesh_bytes(Triangle1().glb(), "ok.glb");
  ASSERT_EQ(doc.units.size(), 1u);
  EXPECT_EQ(doc.triangle_count(), 1u);
}

// ---------------------------------------------------------------------------------------------
// The container.

TEST(BadInput, EmptyFile) {
  expect_error("", InputErrorCode::kEmpty, {"empty"});
  for (MeshFormat f : {MeshFormat::kGlb, MeshFormat::kGltf, MeshFormat::kDraco}) {
    expect_error("", InputErrorCode::kEmpty, {"empty"}, f);
  }
}

TEST(BadInput, TruncatedGlbAtEveryLength) {
  const std::string glb = Triangle1().glb();
  ASSERT_LT(glb.size(), 2000u);
  for (size_t n = 0; n < glb.size(); ++n) {
    SCOPED_TRACE(n);
    const std::string_view prefix = std::string_view(glb).substr(0, n);
    if (n == 0) {
      expect_error(prefix, InputErrorCode::kEmpty, {}, MeshFormat::kGlb);
    } else if (n < 12) {
      expect_error(prefix, InputErrorCode::kTruncated, {"too short for a GLB header"},
                   MeshFormat::kGlb);
    } else {
      expect_error(prefix, InputErrorCode::kTruncated,
                   {"declares " + std::to_string(glb.size()), "has " + std::to_string(n)},
                   MeshFormat::kGlb);
    }
    // With the header's length patched to the prefix, the chunk and buffer checks must catch it.
    std::string patched(prefix);
    if (n >= 12) put_u32(patched, 8, static_cast<uint32_t>(n));
    EXPECT_TRUE(read_or_input_error(patched, "patched prefix " + std::to_string(n)));
  }
}

TEST(BadInput, TruncatedSharedGlbs) {
  for (const char* name : {"spot.glb", "spot.draco.glb"}) {
    const std::string glb = slurp(test::shared_mesh(name));
    const size_t step = glb.size() / 150 + 1;
    for (size_t n = 0; n < glb.size(); n += step) {
      std::string patched = glb.substr(0, n);
      EXPECT_TRUE(read_or_input_error(patched, std::string(name) + " prefix " + std::to_string(n)));
      if (n >= 12) put_u32(patched, 8, static_cast<uint32_t>(n));
      EXPECT_TRUE(
          read_or_input_error(patched, std::string(name) + " patched " + std::to_string(n)));
    }
  }
  // A cut inside the BIN chunk with consistent container lengths: the buffer check names it.
  const GlbParts spot = split_glb(slurp(test::shared_mesh("spot.glb")));
  expect_error(make_glb(spot.doc, spot.bin.substr(0, 1000)), InputErrorCode::kTruncated,
               {"buffers[0]", "declares 70296 bytes", "holds 1000"});
}

TEST(BadInput, WrongMagic) {
  std::string glb = Triangle1().glb();
  glb[0] = 'X';
  expect_error(glb, InputErrorCode::kBadMagic, {"magic"}, MeshFormat::kGlb);
  // Without a format, the bytes are not recognised at all.
  expect_error(glb, InputErrorCode::kUnknownFormat, {"unrecognised"});
}

TEST(BadInput, GlbVersion1) {
  std::string glb = Triangle1().glb();
  put_u32(glb, 4, 1);
  expect_error(glb, InputErrorCode::kUnsupported, {"version 1"});
}

TEST(BadInput, ChunkLengthPastTheEnd) {
  const std::string glb = Triangle1().glb();
  std::string json_long = glb;
  put_u32(json_long, 12, 0x7FFFFFF0);
  expect_error(json_long, InputErrorCode::kTruncated, {"chunk at byte 12", "2147483632"});
  uint32_t json_length;
  std::memcpy(&json_length, glb.data() + 12, 4);
  std::string bin_long = glb;
  const size_t bin_at = 20 + json_length;
  put_u32(bin_long, bin_at, 0xFFFFFFFF);
  expect_error(bin_long, InputErrorCode::kTruncated,
               {"chunk at byte " + std::to_string(bin_at), "past the end"});
  std::string header_long = glb;
  put_u32(header_long, 8, 0xFFFFFFFF);
  expect_error(header_long, InputErrorCode::kTruncated, {"declares 4294967295"});
  // The first chunk must be JSON.
  std::string bin_first = glb;
  put_u32(bin_first, 16, 0x004E4942);
  expect_error(bin_first, InputErrorCode::kMalformed, {"first GLB chunk"});
}

// ---------------------------------------------------------------------------------------------
// The JSON.

TEST(BadInput, BrokenJson) {
  const std::string text = Triangle1().doc.dump();
  const std::string broken = text.substr(0, text.size() / 2);
  expect_error(make_glb(broken, Triangle1().bin), InputErrorCode::kMalformed,
               {"broken JSON at byte"});
  expect_error(broken, InputErrorCode::kMalformed, {"broken JSON at byte"}, MeshFormat::kGltf);
  expect_error("{\"asset\": {\"version\": \"2.0\"},}", InputErrorCode::kMalformed,
               {"broken JSON at byte 30"});
  expect_error(make_glb(std::string("[1, 2]"), ""), InputErrorCode::kMalformed, {"not an object"});
}

// nlohmann reports a number beyond double range as out_of_range, not as a parse error: it is
// still the file's fault (tests/server/fuzz_crashers/gltf-number-overflow), an InputError.
TEST(BadInput, JsonNumberBeyondDoubleRange) {
  std::string text = Triangle1().doc.dump();
  text.insert(text.size() - 1, ", \"extras\": [1e999]");
  expect_error(make_glb(text, Triangle1().bin), InputErrorCode::kMalformed, {"out of range"});
  expect_error(text, InputErrorCode::kMalformed, {"out of range"}, MeshFormat::kGltf);
  expect_error("{\"asset\": {\"version\": \"2.0\"}, \"x\": -1e400}", InputErrorCode::kMalformed,
               {"out of range"});
}

TEST(BadInput, JsonNestedTenThousandLevels) {
  const std::string arrays = std::string(10000, '[') + std::string(10000, ']');
  expect_error(arrays, InputErrorCode::kMalformed, {"nested deeper"}, MeshFormat::kGltf);
  std::string objects = "{\"asset\": {\"version\": \"2.0\"}, \"extras\": ";
  for (int i = 0; i < 10000; ++i) objects += "{\"a\": ";
  objects += "1" + std::string(10000, '}') + "}";
  expect_error(objects, InputErrorCode::kMalformed, {"nested deeper"});
  expect_error(make_glb(objects, Triangle1().bin), InputErrorCode::kMalformed, {"nested deeper"});
  // Unclosed as well as deep.
  expect_error(std::string(10000, '['), InputErrorCode::kMalformed, {}, MeshFormat::kGltf);
}

TEST(BadInput, AssetVersion) {
  Triangle1 t;
  t.doc.erase("asset");
  expect_error(t.glb(), InputErrorCode::kMalformed, {"asset.version"});
  t.doc["asset"] = {{"generator", "x"}};
  expect_error(t.glb(), InputErrorCode::kMalformed, {"asset.version"});
  t.doc["asset"] = {{"version", 2}};
  expect_error(t.glb(), InputErrorCode::kMalformed, {"asset.version"});
  t.doc["asset"] = {{"version", "1.0"}};
  expect_error(t.glb(), InputErrorCode::kUnsupported, {"version 1.0"});
}

TEST(BadInput, WrongJsonTypes) {
  struct Case {
    const char* pointer;
    json value;
    InputErrorCode code;
    const char* needle;
  };
  const Case cases[] = {
      {"/meshes", 5, InputErrorCode::kMalformed, "'meshes' is not an array"},
      {"/meshes/0", "x", InputErrorCode::kMalformed, "meshes[0] is not an object"},
      {"/meshes/0/primitives", json::object(), InputErrorCode::kMalformed, "no primitives array"},
      {"/meshes/0/primitives/0", 3, InputErrorCode::kMalformed, "primitives[0] is not an object"},
      {"/meshes/0/primitives/0/attributes", json::array(), InputErrorCode::kMalformed,
       "no attributes object"},
      {"/meshes/0/primitives/0/attributes", json::object(), InputErrorCode::kMalformed,
       "no POSITION attribute"},
      {"/meshes/0/primitives/0/mode", 7, InputErrorCode::kMalformed, "mode 7 is invalid"},
      {"/meshes/0/primitives/0/indices", -1, InputErrorCode::kMalformed,
       "indices is not a non-negative integer"},
      {"/accessors/0/count", "3", InputErrorCode::kMalformed,
       "accessors[0].count is not a non-negative integer"},
      {"/accessors/0/componentType", 5127, InputErrorCode::kMalformed,
       "accessors[0].componentType 5127"},
      {"/accessors/0/type", "VEC2", InputErrorCode::kMalformed, "accessors[0] has 2 components"},
      {"/accessors/0/type", "VEC7", InputErrorCode::kMalformed, "accessors[0].type"},
      {"/accessors/1/componentType", 5122, InputErrorCode::kMalformed,
       "accessors[1] (indices of meshes[0].primitives[0]) is not of an unsigned integer type"},
      {"/accessors/1/count", 2, InputErrorCode::kMalformed, "not a multiple of 3"},
      {"/accessors/0/bufferView", 1.5, InputErrorCode::kMalformed, "accessors[0].bufferView"},
      {"/bufferViews/0/byteLength", nullptr, InputErrorCode::kMalformed,
       "bufferViews[0].byteLength"},
      {"/buffers/0/byteLength", -44, InputErrorCode::kMalformed, "buffers[0].byteLength"},
      {"/buffers/0/uri", 12, InputErrorCode::kMalformed, "buffers[0].uri is not a string"},
      {"/accessors", json::object(), InputErrorCode::kMalformed, "'accessors' is not an array"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.pointer) + " = " + c.value.dump());
    Triangle1 t;
    t.doc[json::json_pointer(c.pointer)] = c.value;
    expect_error(t.glb(), c.code, {c.needle});
  }
  // A .gltf buffer with neither uri nor GLB chunk.
  expect_error(Triangle1().doc.dump(), InputErrorCode::kMalformed,
               {"buffers[0] has no uri and is not the GLB binary chunk"});
}

// ---------------------------------------------------------------------------------------------
// Indices, offsets and counts.

TEST(BadInput, AccessorIndexOutOfRange) {
  Triangle1 t;
  t.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
  expect_error(t.glb(), InputErrorCode::kOutOfRange,
               {"accessors[7] does not exist", "there are 2"});
  t = Triangle1();
  t.doc["meshes"][0]["primitives"][0]["indices"] = 2;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[2] does not exist"});
  t = Triangle1();
  t.doc["accessors"][0]["bufferView"] = 9;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[9] does not exist"});
  t = Triangle1();
  t.doc["bufferViews"][0]["buffer"] = 3;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[0].buffer 3 does not exist"});
}

TEST(BadInput, BufferViewOutOfRangeOfItsBuffer) {
  Triangle1 t;
  t.doc["bufferViews"][1]["byteLength"] = 60;
  expect_error(t.glb(), InputErrorCode::kOutOfRange,
               {"bufferViews[1] (byteOffset 36, byteLength 60)", "buffers[0] of 44 bytes"});
  t = Triangle1();
  t.doc["bufferViews"][1]["byteOffset"] = 100;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[1] (byteOffset 100"});
  // Offset + length overflowing 64 bits must not wrap around into range.
  t = Triangle1();
  t.doc["bufferViews"][1]["byteOffset"] = 8;
  t.doc["bufferViews"][1]["byteLength"] = std::numeric_limits<uint64_t>::max() - 4;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[1]"});
}

TEST(BadInput, AccessorReachingPastItsBufferView) {
  Triangle1 t;
  t.doc["accessors"][0]["count"] = 4;
  expect_error(t.glb(), InputErrorCode::kOutOfRange,
               {"accessors[0] (count 4", "reaches past its bufferView of 36 bytes"});
  t = Triangle1();
  t.doc["accessors"][0]["byteOffset"] = 4;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[0]", "byteOffset 4"});
  t = Triangle1();
  t.doc["accessors"][1]["byteOffset"] = 2;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[1]", "reaches past"});
  t = Triangle1();
  // An empty POSITION accessor is no error of its own (exporters write empty ones), but then
  // the indices point at no vertex.
  t.doc["accessors"][0]["count"] = 0;
  expect_error(t.glb(), InputErrorCode::kOutOfRange,
               {"accessors[1] (indices of meshes[0].primitives[0]) element 0", "only 0 vertices"});
  // A stride that fits one element but not the next ones.
  t = Triangle1();
  t.doc["bufferViews"][0]["byteStride"] = 16;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[0]", "stride 16"});
}

TEST(BadInput, ByteStrideSmallerThanTheElement) {
  Triangle1 t;
  t.doc["bufferViews"][0]["byteStride"] = 8;
  expect_error(t.glb(), InputErrorCode::kMalformed,
               {"accessors[0] byteStride 8 is smaller than its element (12 bytes)"});
}

TEST(BadInput, IndicesOutOfRange) {
  Triangle1 t;
  uint16_t seven = 7;
  std::memcpy(t.bin.data() + 36 + 2 * 2, &seven, 2);
  expect_error(
      t.glb(), InputErrorCode::kOutOfRange,
      {"accessors[1] (indices of meshes[0].primitives[0])", "element 2 is 7", "only 3 vertices"});
  // uint32 indices near 2^32 as well.
  t = Triangle1();
  t.bin.resize(36);
  append_values<uint32_t>(t.bin, {0, 0xFFFFFFFF, 2});
  t.doc["accessors"][1]["componentType"] = 5125;
  t.doc["bufferViews"][1]["byteLength"] = 12;
  t.doc["buffers"][0]["byteLength"] = 48;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"element 1 is 4294967295"});
}

TEST(BadInput, NonFinitePositions) {
  const float values[] = {std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  for (float bad : values) {
    for (int vertex : {0, 2}) {
      SCOPED_TRACE(std::to_string(bad) + " at vertex " + std::to_string(vertex));
      Triangle1 t;
      std::memcpy(t.bin.data() + 12 * vertex + 4, &bad, 4);  // its y
      expect_error(t.glb(), InputErrorCode::kNonFinite,
                   {"accessors[0] (POSITION of meshes[0].primitives[0])",
                    "vertex " + std::to_string(vertex) + " is not finite"});
    }
  }
}

TEST(BadInput, OnlyPointsOrLinesOrNothing) {
  for (int mode : {0, 1, 2, 3}) {
    SCOPED_TRACE(mode);
    Triangle1 t;
    t.doc["meshes"][0]["primitives"][0]["mode"] = mode;
    expect_error(t.glb(), InputErrorCode::kEmpty,
                 {"no triangle primitive", "1 point/line primitives"});
  }
  Triangle1 t;
  t.doc.erase("meshes");
  t.doc.erase("nodes");
  expect_error(t.glb(), InputErrorCode::kEmpty, {"0 meshes"});
}

// ---------------------------------------------------------------------------------------------
// Draco.

TEST(BadInput, CorruptDracoData) {
  const std::string file = slurp(test::shared_mesh("spot.draco.glb"));
  const GlbParts parts = split_glb(file);
  const json& view = parts.doc["bufferViews"][0];
  const size_t offset = view.value("byteOffset", size_t(0));
  const size_t length = view["byteLength"].get<size_t>();
  ASSERT_EQ(read_mesh_bytes(file, "spot.draco.glb").triangle_count(), 5856u);

  // Flipped bytes all over the Draco bitstream: an InputError or a sane mesh, never a crash.
  size_t errors = 0, flips = 0;
  for (size_t at = 0; at < length; at += length / 97 + 1) {
    for (uint8_t mask : {uint8_t(0xFF), uint8_t(0x01), uint8_t(0x80)}) {
      GlbParts p = parts;
      p.bin[offset + at] = static_cast<char>(p.bin[offset + at] ^ mask);
      ++flips;
      errors += read_or_input_error(make_glb(p.doc, p.bin), "flip at " + std::to_string(at));
    }
  }
  EXPECT_GT(errors, 0u) << "no flipped byte in " << flips << " was detected";
  // The header region: every byte of it flipped fails.
  for (size_t at = 0; at < 5; ++at) {
    GlbParts p = parts;
    p.bin[offset + at] = static_cast<char>(p.bin[offset + at] ^ 0xFF);
    expect_error(make_glb(p.doc, p.bin), InputErrorCode::kDracoDecodeFailed,
                 {"meshes[0].primitives[0].extensions.KHR_draco_mesh_compression"});
  }
  // The bitstream truncated (the bufferView shortened consistently): decoding must fail.
  for (size_t keep :
       {size_t(0), size_t(4), size_t(16), length / 4, length / 2, length - 100, length - 1}) {
    SCOPED_TRACE(keep);
    GlbParts p = parts;
    p.doc["bufferViews"][0]["byteLength"] = keep;
    try {
      read_mesh_bytes(make_glb(p.doc, p.bin), "bad.glb");
      ADD_FAILURE() << "a Draco stream cut to " << keep << " of " << length << " bytes decoded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("KHR_draco_mesh_compression"), std::string::npos)
          << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
  // A Draco attribute id that is not in the bitstream.
  GlbParts p = parts;
  p.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]
       ["POSITION"] = 5;
  expect_error(make_glb(p.doc, p.bin), InputErrorCode::kMalformed,
               {"no position attribute with id 5"});
  p = parts;
  p.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"].erase(
      "attributes");
  expect_error(make_glb(p.doc, p.bin), InputErrorCode::kMalformed, {"attributes.POSITION"});
}

TEST(BadInput, RawDrcGarbageAndTruncation) {
  std::mt19937 rng(7);
  std::string garbage = "DRACO";
  for (int i = 0; i < 2000; ++i) garbage.push_back(static_cast<char>(rng()));
  expect_error(garbage, InputErrorCode::kDracoDecodeFailed, {"bad.glb"});
  expect_error(garbage.substr(5), InputErrorCode::kDracoDecodeFailed, {"not a Draco bitstream"},
               MeshFormat::kDraco);
  expect_error("DRACO", InputErrorCode::kDracoDecodeFailed, {});

  const GlbParts parts = split_glb(slurp(test::shared_mesh("spot.draco.glb")));
  const std::string drc =
      parts.bin.substr(0, parts.doc["bufferViews"][0]["byteLength"].get<size_t>());
  ASSERT_EQ(read_mesh_bytes(drc, "spot.drc").triangle_count(), 5856u);
  for (size_t n = 1; n < drc.size(); n += drc.size() / 200 + 1) {
    SCOPED_TRACE(n);
    try {
      read_mesh_bytes(std::string_view(drc).substr(0, n), "cut.drc", MeshFormat::kDraco);
      ADD_FAILURE() << "a .drc cut to " << n << " bytes decoded";
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Sizes declared far beyond the data: refused before anything that size is allocated.

TEST(BadInput, AbsurdDeclaredSizes) {
  Triangle1 t;
  t.doc["buffers"][0]["byteLength"] = uint64_t(1) << 40;
  expect_error(t.glb(), InputErrorCode::kTooLarge, {"buffers[0].byteLength 1099511627776"});

  // A count of 2^31 (or 2^64 - 1) with a 44-byte buffer: refused by the range check, which every
  // accessor with a bufferView passes before anything is decoded.
  for (const char* accessor : {"/accessors/0/count", "/accessors/1/count"}) {
    for (uint64_t count : {uint64_t(1) << 31, std::numeric_limits<uint64_t>::max()}) {
      SCOPED_TRACE(std::string(accessor) + " = " + std::to_string(count));
      t = Triangle1();
      t.doc[json::json_pointer(accessor)] = count;
      expect_error(t.glb(), InputErrorCode::kOutOfRange,
                   {"count " + std::to_string(count), "reaches past"});
    }
  }

  // A sparse accessor without a bufferView declares its size by count alone.
  t = Triangle1();
  t.doc["accessors"][0].erase("bufferView");
  t.doc["accessors"][0]["count"] = uint64_t(1) << 31;
  t.doc["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", 0}}}};
  expect_error(t.glb(), InputErrorCode::kTooLarge, {"limit"});
  t.doc["accessors"][0]["count"] = 3;
  t.doc["accessors"][0]["sparse"]["count"] = uint64_t(1) << 40;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[0].sparse (count 1099511627776)"});
  t.doc["accessors"][0]["sparse"]["count"] = 1;
  t.doc["accessors"][0]["sparse"]["indices"]["byteOffset"] = 4;  // index 3 >= count 3
  std::memcpy(t.bin.data() + 40, "\x03\x00", 2);
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"sparse index 3 is not below count 3"});

  // The Draco indices accessor declares the triangle count before anything is decoded.
  GlbParts draco = split_glb(slurp(test::shared_mesh("spot.draco.glb")));
  draco.doc["accessors"][0]["count"] = uint64_t(1) << 40;
  expect_error(make_glb(draco.doc, draco.bin), InputErrorCode::kTooLarge, {"limit"});

  // Configured limits.
  const std::string spot = slurp(test::shared_mesh("spot.glb"));
  ReadOptions small;
  small.max_triangles = 1000;
  expect_error(spot, InputErrorCode::kTooLarge, {"limit of 1000"}, MeshFormat::kUnknown, small);
  expect_error(slurp(test::shared_mesh("spot.draco.glb")), InputErrorCode::kTooLarge,
               {"limit of 1000"}, MeshFormat::kUnknown, small);
  ReadOptions tiny_buffers;
  tiny_buffers.max_buffer_bytes = 1000;
  expect_error(spot, InputErrorCode::kTooLarge, {"buffers[0].byteLength 70296"},
               MeshFormat::kUnknown, tiny_buffers);
}

// A sparse accessor without a bufferView is backed by nothing in the file: within the triangle
// budget it could still declare hundreds of millions of zero vertices from a few bytes.
TEST(BadInput, SparseAccessorLargerThanTheFile) {
  Triangle1 t;
  t.doc["accessors"][0].erase("bufferView");
  t.doc["accessors"][0]["count"] = 3'000'000;
  t.doc["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", 0}}}};
  expect_error(t.glb(), InputErrorCode::kTooLarge, {"accessors[0]", "count 3000000"});
  // A small one is fine: all zeros except the sparse vertex 0 (set to the first stored value).
  t.doc["accessors"][0]["count"] = 3;
  const MeshDocument doc = read_mesh_bytes(t.glb(), "sparse.glb");
  ASSERT_EQ(doc.units.size(), 1u);
  EXPECT_EQ(doc.units[0].input_vertices, 3u);
}

// Primitives that pass through (points, lines) and objects the reader does not decode still go
// into the output: they must be checked like the rest, or the writer copies garbage.
TEST(BadInput, PassThroughDataIsCheckedToo) {
  auto with_points = [] {
    Triangle1 t;
    t.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 2}}}, {"mode", 0}});
    t.doc["accessors"].push_back({{"bufferView", 2},
                                  {"componentType", 5126},
                                  {"count", 1},
                                  {"type", "VEC3"},
                                  {"min", {0, 0, 0}},
                                  {"max", {0, 0, 0}}});
    t.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 12}});
    return t;
  };
  ASSERT_EQ(read_mesh_bytes(with_points().glb(), "ok.glb").units.size(), 1u);
  Triangle1 t = with_points();
  t.doc["meshes"][0]["primitives"][1]["attributes"]["POSITION"] = 9;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[9]"});
  t = with_points();
  t.doc["accessors"][2]["count"] = 2;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[2]", "reaches past"});
  t = with_points();
  t.doc["bufferViews"][2]["byteLength"] = 100;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[2]", "outside buffers[0]"});
  // Sparse substitutions of an accessor nothing decodes, reaching past their view.
  t = with_points();
  t.doc["accessors"][2]["sparse"] = {{"count", 4},
                                     {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", 0}}}};
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"accessors[2].sparse (count 4"});
  // An image's bufferView outside the buffer.
  t = Triangle1();
  t.doc["images"] = json::array({{{"bufferView", 2}, {"mimeType", "image/png"}}});
  t.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 40}, {"byteLength", 1000}});
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {"bufferViews[2]", "outside buffers[0]"});
}

// ---------------------------------------------------------------------------------------------
// Extensions and URIs.

TEST(BadInput, UnsupportedRequiredExtension) {
  Triangle1 t;
  t.doc["extensionsUsed"] = json::array({"KHR_materials_unlit", "EXT_future_geometry"});
  t.doc["extensionsRequired"] = json::array({"KHR_materials_unlit", "EXT_future_geometry"});
  expect_error(t.glb(), InputErrorCode::kUnsupported,
               {"required extension \"EXT_future_geometry\""});
  t.doc["extensionsRequired"] = json::array({5});
  expect_error(t.glb(), InputErrorCode::kUnsupported, {"required extension 5"});
  // Used but not required is fine.
  t.doc.erase("extensionsRequired");
  EXPECT_EQ(read_mesh_bytes(t.glb(), "ok.glb").triangle_count(), 1u);
}

// Triangle1 with both views compressed by meshoptimizer (positions as ATTRIBUTES, indices as
// TRIANGLES) into the BIN chunk, their decoded layout in a fallback buffer without data.
struct MeshoptTriangle {
  json doc;
  std::string bin;
  MeshoptTriangle() {
    const Triangle1 t;
    std::string positions(meshopt_encodeVertexBufferBound(3, 12), '\0');
    positions.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(positions.data()),
                                                positions.size(), t.bin.data(), 3, 12));
    const unsigned int idx[3] = {0, 1, 2};
    std::string indices(meshopt_encodeIndexBufferBound(3, 3), '\0');
    indices.resize(meshopt_encodeIndexBuffer(reinterpret_cast<unsigned char*>(indices.data()),
                                             indices.size(), idx, 3));
    bin = positions;
    while (bin.size() % 4 != 0) bin.push_back('\0');
    const size_t index_offset = bin.size();
    bin += indices;
    doc = t.doc;
    doc["bufferViews"][0]["buffer"] = 1;
    doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"] = {
        {"buffer", 0},
        {"byteLength", positions.size()},
        {"byteStride", 12},
        {"count", 3},
        {"mode", "ATTRIBUTES"}};
    doc["bufferViews"][1]["buffer"] = 1;
    doc["bufferViews"][1]["extensions"]["EXT_meshopt_compression"] = {
        {"buffer", 0},
        {"byteOffset", index_offset},
        {"byteLength", indices.size()},
        {"byteStride", 2},
        {"count", 3},
        {"mode", "TRIANGLES"}};
    doc["buffers"] = json::parse(R"([{"byteLength": 0},
      {"byteLength": 44, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}])");
    doc["buffers"][0]["byteLength"] = bin.size();
    doc["extensionsUsed"] = json::array({"EXT_meshopt_compression"});
    doc["extensionsRequired"] = json::array({"EXT_meshopt_compression"});
  }
  std::string glb() const { return make_glb(doc, bin); }
  json& positions() { return doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]; }
};

TEST(BadInput, MeshoptViews) {
  const MeshDocument ok = read_mesh_bytes(MeshoptTriangle().glb(), "ok.glb");
  ASSERT_EQ(ok.triangle_count(), 1u);
  EXPECT_EQ(ok.units[0].mesh.positions[1], Vec3(1, 0, 0));

  const std::string at = "bufferViews[0].extensions.EXT_meshopt_compression";
  MeshoptTriangle t;
  t.positions()["mode"] = "VERTICES";
  expect_error(t.glb(), InputErrorCode::kMalformed, {at + ".mode 'VERTICES'"});
  t = MeshoptTriangle();
  t.positions()["filter"] = "COLOR";
  expect_error(t.glb(), InputErrorCode::kUnsupported, {at, "COLOR"});
  t = MeshoptTriangle();
  t.positions()["filter"] = "QUATERNION";  // needs byteStride 8
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "QUATERNION needs byteStride 8"});
  t = MeshoptTriangle();
  t.doc["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["count"] = 4;
  t.doc["bufferViews"][1]["byteLength"] = 8;
  expect_error(t.glb(), InputErrorCode::kMalformed, {"multiple of 3"});
  t = MeshoptTriangle();
  t.positions()["count"] = 2;  // the view says 36 bytes
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "2 x 12 bytes", "byteLength is 36"});
  t = MeshoptTriangle();
  t.positions()["byteLength"] = t.positions()["byteLength"].get<int>() - 1;  // cut off
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "does not decode"});
  t = MeshoptTriangle();
  t.bin[0] = '\xa1';  // attribute codec version 1, which 0.18 predates
  expect_error(t.glb(), InputErrorCode::kUnsupported, {at, "version 1"});
  t = MeshoptTriangle();
  t.bin[0] = '\x17';  // no header at all
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "does not decode"});
  t = MeshoptTriangle();
  t.positions()["byteOffset"] = 1000;
  expect_error(t.glb(), InputErrorCode::kOutOfRange, {at, "outside buffers[0]"});
  t = MeshoptTriangle();
  t.positions()["buffer"] = 1;
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "holds no data"});
  t = MeshoptTriangle();
  t.doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}});  // plain, into the fallback
  expect_error(t.glb(), InputErrorCode::kMalformed, {"bufferViews[2]", "holds no data"});
  t = MeshoptTriangle();
  t.doc["bufferViews"][0]["extensions"]["KHR_meshopt_compression"] = t.positions();
  expect_error(t.glb(), InputErrorCode::kMalformed, {"bufferViews[0]", "both"});
  // A few bytes that claim a huge view are refused before the memory is taken.
  t = MeshoptTriangle();
  t.positions()["count"] = 100'000'000;
  t.doc["bufferViews"][0]["byteLength"] = 1'200'000'000;
  t.doc["buffers"][1]["byteLength"] = 1'200'000'000;
  t.doc["accessors"][0]["count"] = 100'000'000;
  expect_error(t.glb(), InputErrorCode::kMalformed, {at, "claims 1200000000 bytes"});
  // Decoded views count against the buffer limit although the file's own buffers are within it:
  // 1000 zero vertices (12000 bytes) compress to a few hundred.
  t = MeshoptTriangle();
  const std::string zeros(12'000, '\0');
  std::string stream(meshopt_encodeVertexBufferBound(1000, 12), '\0');
  stream.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(stream.data()),
                                           stream.size(), zeros.data(), 1000, 12));
  ASSERT_LT(stream.size(), 1000u);
  t.positions()["byteOffset"] = t.bin.size();
  t.positions()["byteLength"] = stream.size();
  t.positions()["count"] = 1000;
  t.bin += stream;
  t.doc["buffers"][0]["byteLength"] = t.bin.size();
  t.doc["bufferViews"][0]["byteLength"] = 12'000;
  t.doc["accessors"][0]["count"] = 1000;
  ReadOptions small;
  small.max_buffer_bytes = 2000;
  ASSERT_LT(t.bin.size(), small.max_buffer_bytes);
  expect_error(t.glb(), InputErrorCode::kTooLarge, {at, "over the buffer limit"},
               MeshFormat::kUnknown, small);
}

TEST(BadInput, DataUris) {
  Triangle1 t;
  t.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA*AAA";
  expect_error(t.doc.dump(), InputErrorCode::kMalformed,
               {"buffers[0]", "invalid base64 character at 4"});
  t.doc["buffers"][0]["uri"] = "data:application/octet-stream,rawbytes";
  expect_error(t.doc.dump(), InputErrorCode::kUnsupported, {"buffers[0].uri", "base64"});
  t.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA";
  expect_error(t.doc.dump(), InputErrorCode::kTruncated,
               {"buffers[0] declares 44 bytes", "holds 3"});
  // An upload naming a local file.
  t.doc["buffers"][0]["uri"] = "/etc/passwd";
  expect_error(t.doc.dump(), InputErrorCode::kUnsupported, {"buffers[0].uri '/etc/passwd'"});
}

TEST(BadInput, UnreadableFiles) {
  for (const std::string& path : std::vector<std::string>{
           "/nonexistent/x.glb", std::filesystem::temp_directory_path().string()}) {
    try {
      read_mesh_file(path);
      ADD_FAILURE() << path;
    } catch (const InputError& e) {
      EXPECT_EQ(e.code(), InputErrorCode::kUnreadable) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Bounded fuzzing: random mutations of real files, and boundary values in every JSON number.

std::string mutate(const std::string& input, std::mt19937& rng) {
  std::string s = input;
  auto pick = [&](size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng);
  };
  static const uint32_t kInteresting[] = {
      0,       1,          2,          3,          0x7F,       0x80,       0xFF,      0xFFFF,
      0x10000, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0xFFFFFFFE, 0x7F800000, 0x7FC00000};
  const int kinds = 6;
  switch (pick(kinds)) {
    case 0:  // flip a few bytes
      for (size_t k = 0, n = 1 + pick(8); k < n && !s.empty(); ++k) {
        s[pick(s.size())] ^= static_cast<char>(1 + pick(255));
      }
      break;
    case 1:  // an interesting 32-bit value
      if (s.size() >= 4) {
        const uint32_t v = kInteresting[pick(std::size(kInteresting))];
        std::memcpy(s.data() + pick(s.size() - 3), &v, 4);
      }
      break;
    case 2:  // truncate, sometimes keeping the header's length consistent
      s.resize(pick(s.size()));
      if (s.size() >= 12 && pick(2)) put_u32(s, 8, static_cast<uint32_t>(s.size()));
      break;
    case 3:  // delete a range
      if (!s.empty()) s.erase(pick(s.size()), 1 + pick(64));
      break;
    case 4: {  // insert random bytes
      std::string junk(1 + pick(64), '\0');
      for (char& c : junk) c = static_cast<char>(rng());
      s.insert(pick(s.size() + 1), junk);
      break;
    }
    default: {  // copy a range over another place
      const size_t from = pick(s.size()), to = pick(s.size());
      const size_t n = std::min({1 + pick(256), s.size() - from, s.size() - to});
      std::memmove(s.data() + to, input.data() + from, n);
      break;
    }
  }
  return s;
}

TEST(BadInput, RandomMutationsOfSharedGlbs) {
  std::mt19937 rng(20240611);
  for (const char* name : {"spot.glb", "spot.draco.glb"}) {
    const std::string file = slurp(test::shared_mesh(name));
    size_t errors = 0;
    for (int i = 0; i < 300; ++i) {
      errors += read_or_input_error(mutate(file, rng),
                                    std::string(name) + " mutation " + std::to_string(i));
    }
    EXPECT_GT(errors, 30u) << name;
    RecordProperty(std::string(name) + "_errors", static_cast<int>(errors));
  }
}

TEST(BadInput, RandomMutationsOfAMeshoptGlb) {
  std::mt19937 rng(20261221);
  const std::string file = MeshoptTriangle().glb();
  size_t errors = 0;
  for (int i = 0; i < 400; ++i) {
    errors += read_or_input_error(mutate(file, rng), "meshopt mutation " + std::to_string(i));
  }
  EXPECT_GT(errors, 40u);
  const MeshoptTriangle t;
  const json flat = t.doc.flatten();
  for (const auto& [pointer, value] : flat.items()) {
    if (!value.is_number() && !value.is_string()) continue;
    for (const json& r :
         {json(-1), json(0), json(7), json(uint64_t(1) << 40), json("NONE"), json(nullptr)}) {
      json doc = t.doc;
      doc[json::json_pointer(pointer)] = r;
      read_or_input_error(make_glb(doc, t.bin), pointer + " = " + r.dump());
    }
  }
}

// Every number in the JSON of spot.glb and spot.draco.glb replaced by boundary values (and by
// values of the wrong type): a document or an InputError.
TEST(BadInput, BoundaryValuesInEveryJsonNumber) {
  const json replacements[] = {-1,
                               0,
                               1,
                               3,
                               5,
                               uint64_t(1) << 31,
                               uint64_t(1) << 32,
                               std::numeric_limits<uint64_t>::max(),
                               -1e300,
                               1.5,
                               "7",
                               nullptr,
                               json::array(),
                               json::object()};
  for (const char* name : {"spot.glb", "spot.draco.glb"}) {
    const GlbParts parts = split_glb(slurp(test::shared_mesh(name)));
    const json flat = parts.doc.flatten();
    size_t tried = 0;
    for (const auto& [pointer, value] : flat.items()) {
      if (!value.is_number()) continue;
      for (const json& r : replacements) {
        json doc = parts.doc;
        doc[json::json_pointer(pointer)] = r;
        read_or_input_error(make_glb(doc, parts.bin),
                            std::string(name) + " " + pointer + " = " + r.dump());
        ++tried;
      }
    }
    EXPECT_GT(tried, 100u) << name;
  }
}

}  // namespace
}  // namespace nonobtuse
