// glTF 2.0 reader (.glb and .gltf, with KHR_draco_mesh_compression).
//
// Written against the specification rather than through a general glTF
// loader so that every offset and count of a hostile file is checked before it
// is used, and every error names the object and field at fault. The JSON
// document is kept whole so the writer can carry scenes, nodes, materials and
// extras over unchanged.
#include "io/gltf_read.h"

#include "io/draco_codec.h"
#include "io/gltf_attributes.h"
#include "io/gltf_morph_targets.h"
#include "io/gltf_scene.h"
#include "io/gltf_source.h"
#include "io/meshopt_decode.h"
#include "mesh/input_error.h"
#include "mesh/weld.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;
constexpr int kMaxJsonDepth = 64;  // deeper nesting is no glTF, and costs stack to copy

constexpr std::string_view kMeshoptExtensions[] = {"EXT_meshopt_compression",
                                                   "KHR_meshopt_compression"};

// Whether a required extension leaves a file readable here. Geometry encodings are decoded:
// - KHR_draco_mesh_compression (draco_codec.h), KHR_mesh_quantization (integer and normalized
//   accessors are read as any accessor is), EXT_ and KHR_meshopt_compression (the views are
//   decoded on reading; the document then no longer uses them).
// Everything else passes through into the output unchanged, which is safe when the extension
// changes no vertex or index that remeshing reads or writes. Each, and why:
// - KHR_materials_* (pbrSpecularGlossiness, unlit, clearcoat, sheen, transmission, volume, ior,
//   specular, iridescence, anisotropy, emissive_strength, dispersion, diffuse_transmission, ...):
//   they live in `materials` and describe shading; a remeshed primitive keeps its material index.
// - KHR_materials_variants: the root's variant list and each primitive's material mappings,
//   which the remeshed primitive keeps with its other extensions.
// - KHR_texture_transform: a UV transform inside a texture reference, no vertex data.
// - KHR_texture_basisu, EXT_texture_webp, EXT_texture_avif, MSFT_texture_dds: other image
//   sources of a texture; images and their buffer views are copied as they are.
// - MSFT_packing_normalRoughnessMetallic, MSFT_packing_occlusionRoughnessMetallic: other textures
//   of a material.
// - KHR_lights_punctual, EXT_lights_image_based: lights on nodes and scenes, which are kept.
// - KHR_xmp_json_ld, KHR_xmp: metadata packets on any object.
// - KHR_animation_pointer: animation channels that target material, node, light and camera
//   properties by JSON pointer; those objects keep their indices (only accessors and buffer views
//   are renumbered, and the writer renumbers the samplers' accessors).
// - KHR_node_visibility: a visibility flag on nodes.
// Not here, so refused when required: extensions that tie data to the vertices or indices being
// replaced (CESIUM_primitive_outline, EXT_mesh_features, EXT_structural_metadata), or that place
// a mesh where the report cannot see it (EXT_mesh_gpu_instancing), and every unknown one.
bool is_readable_extension(std::string_view name) {
  static constexpr std::string_view kKnown[] = {
      "KHR_draco_mesh_compression",
      "KHR_mesh_quantization",
      "EXT_meshopt_compression",
      "KHR_meshopt_compression",
      "KHR_materials_variants",
      "KHR_texture_transform",
      "KHR_texture_basisu",
      "EXT_texture_webp",
      "EXT_texture_avif",
      "MSFT_texture_dds",
      "MSFT_packing_normalRoughnessMetallic",
      "MSFT_packing_occlusionRoughnessMetallic",
      "KHR_lights_punctual",
      "EXT_lights_image_based",
      "KHR_xmp_json_ld",
      "KHR_xmp",
      "KHR_animation_pointer",
      "KHR_node_visibility",
  };
  if (name.starts_with("KHR_materials_")) return true;
  return std::find(std::begin(kKnown), std::end(kKnown), name) != std::end(kKnown);
}

[[noreturn]] void fail(InputErrorCode code, const std::string& message) {
  throw InputError(code, message);
}

uint32_t read_u32(std::string_view bytes, size_t offset) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + offset, 4);
  return v;  // glTF is little-endian, and so is every target we build for
}

json parse_json(std::string_view text, const std::string& name) {
  json::parser_callback_t limit_depth = [&](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth) {
      fail(InputErrorCode::kMalformed,
           name + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    return true;
  };
  try {
    json doc = json::parse(text.begin(), text.end(), limit_depth);
    if (!doc.is_object()) fail(InputErrorCode::kMalformed, name + ": glTF JSON is not an object");
    return doc;
  } catch (const json::parse_error& e) {
    fail(InputErrorCode::kMalformed,
         name + ": broken JSON at byte " + std::to_string(e.byte) + " (" + e.what() + ")");
  } catch (const json::out_of_range& e) {
    // e.g. a number literal beyond double range (1e999)
    fail(InputErrorCode::kMalformed, name + ": JSON value out of range (" + e.what() + ")");
  } catch (const json::exception& e) {
    // Whatever else nlohmann may throw while parsing is still the file's fault: no nlohmann
    // exception leaves core/io, so callers need to catch InputError only.
    fail(InputErrorCode::kMalformed, name + ": unusable JSON (" + e.what() + ")");
  }
}

// Field access with errors that say which object and field is wrong.
class Fields {
 public:
  explicit Fields(const std::string& name) : name_(name) {}

  const json& array(const json& doc, const char* key) const {
    static const json kEmpty = json::array();
    auto it = doc.find(key);
    if (it == doc.end()) return kEmpty;
    if (!it->is_array())
      fail(InputErrorCode::kMalformed, name_ + ": '" + key + "' is not an array");
    return *it;
  }

  const json& object_at(const json& doc, const char* key, int64_t index) const {
    const json& list = array(doc, key);
    if (index < 0 || static_cast<uint64_t>(index) >= list.size()) {
      fail(InputErrorCode::kOutOfRange, name_ + ": " + key + "[" + std::to_string(index) +
                                            "] does not exist (there are " +
                                            std::to_string(list.size()) + ")");
    }
    const json& o = list[static_cast<size_t>(index)];
    if (!o.is_object()) {
      fail(InputErrorCode::kMalformed,
           name_ + ": " + key + "[" + std::to_string(index) + "] is not an object");
    }
    return o;
  }

  // A non-negative integer field; `fallback` when absent (or an error when required).
  uint64_t integer(const json& o, const char* key, const std::string& where,
                   std::optional<uint64_t> fallback = std::nullopt) const {
    auto it = o.find(key);
    if (it == o.end()) {
      if (fallback) return *fallback;
      fail(InputErrorCode::kMalformed, name_ + ": " + where + " has no '" + key + "'");
    }
    if (it->is_number_unsigned()) return it->get<uint64_t>();
    if (it->is_number_integer() && it->get<int64_t>() >= 0) return it->get<uint64_t>();
    fail(InputErrorCode::kMalformed,
         name_ + ": " + where + "." + key + " is not a non-negative integer (" + it->dump() + ")");
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

std::string accessor_where(int64_t index) {
  return "accessors[" + std::to_string(index) + "]";
}

struct AccessorInfo {
  uint64_t count = 0;
  int components = 0;
  uint32_t component_type = 0;
  size_t component_size = 0;
  bool normalized = false;
};

int components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

size_t component_size_of(uint64_t component_type) {
  switch (component_type) {
    case 5120:  // BYTE
    case 5121:  // UNSIGNED_BYTE
      return 1;
    case 5122:  // SHORT
    case 5123:  // UNSIGNED_SHORT
      return 2;
    case 5125:  // UNSIGNED_INT
    case 5126:  // FLOAT
      return 4;
    default:
      return 0;
  }
}

double read_component(const uint8_t* p, uint32_t type, bool normalized) {
  switch (type) {
    case 5120: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case 5121:
      return normalized ? p[0] / 255.0 : p[0];
    case 5122: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case 5123: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case 5125: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

class GltfParser {
 public:
  GltfParser(GltfSource& source, const std::string& name, const ReadOptions& options)
      : src_(source), f_(name), options_(options) {}

  // Loads every buffer. With meshopt-compressed views, a buffer may hold no data: the fallback
  // the extension allows (tagged `fallback`, or without uri and not the GLB chunk) is never
  // loaded, since the views that point at it are decoded instead.
  void load_buffers(std::string_view bin_chunk, bool has_bin, const std::filesystem::path& dir) {
    const bool has_meshopt = uses_meshopt();
    const json& buffers = f_.array(src_.json, "buffers");
    for (size_t i = 0; i < buffers.size(); ++i) {
      const json& b = f_.object_at(src_.json, "buffers", static_cast<int64_t>(i));
      const std::string where = "buffers[" + std::to_string(i) + "]";
      const uint64_t length = f_.integer(b, "byteLength", where);
      if (length > options_.max_buffer_bytes) {
        fail(InputErrorCode::kTooLarge, f_.name() + ": " + where + ".byteLength " +
                                            std::to_string(length) + " exceeds the limit of " +
                                            std::to_string(options_.max_buffer_bytes) + " bytes");
      }
      std::string data;
      auto uri = b.find("uri");
      const bool is_glb_chunk = uri == b.end() && i == 0 && has_bin;
      if (has_meshopt && !is_glb_chunk && (uri == b.end() || is_meshopt_fallback(b))) {
        no_data_.resize(i + 1, 0);
        no_data_[i] = 1;
      } else if (uri == b.end()) {
        // An empty buffer without uri is what exporters write when nothing needs bytes (glTF asks
        // for byteLength >= 1); only empty views can point at it.
        if (!is_glb_chunk && length > 0) {
          fail(InputErrorCode::kMalformed,
               f_.name() + ": " + where + " has no uri and is not the GLB binary chunk");
        }
        if (bin_chunk.size() < length) {
          fail(InputErrorCode::kTruncated,
               f_.name() + ": " + where + " declares " + std::to_string(length) +
                   " bytes but the GLB binary chunk holds " + std::to_string(bin_chunk.size()));
        }
        data.assign(bin_chunk.substr(0, length));
      } else {
        if (!uri->is_string())
          fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".uri is not a string");
        data = load_uri(uri->get<std::string>(), where, length, dir);
      }
      src_.buffers.push_back(std::move(data));
    }
    no_data_.resize(src_.buffers.size(), 0);
  }

  // Replaces every EXT_/KHR_meshopt_compression view by its decoded bytes (a new buffer of its
  // own) and removes the extension from the document, so that the rest of the reader and the
  // writer see plain buffer views.
  void decode_meshopt_views() {
    if (!uses_meshopt()) return;
    json& views = src_.json["bufferViews"];
    uint64_t decoded_bytes = 0;
    for (size_t i = 0; i < views.size(); ++i) {
      json& view = views[i];
      if (!view.is_object() || !view.contains("extensions") || !view["extensions"].is_object()) {
        continue;
      }
      json& extensions = view["extensions"];
      const char* ext_name = nullptr;
      for (std::string_view n : kMeshoptExtensions) {
        if (!extensions.contains(n)) continue;
        if (ext_name) {
          fail(InputErrorCode::kMalformed, f_.name() + ": bufferViews[" + std::to_string(i) +
                                               "] uses both EXT_ and KHR_meshopt_compression");
        }
        ext_name = n.data();
      }
      if (!ext_name) continue;
      const std::string where = "bufferViews[" + std::to_string(i) + "].extensions." + ext_name;
      std::string decoded = decode_meshopt_view(view, extensions[ext_name], where, decoded_bytes);
      decoded_bytes += decoded.size();
      view["buffer"] = src_.buffers.size();
      view["byteOffset"] = 0;
      extensions.erase(ext_name);
      if (extensions.empty()) view.erase("extensions");
      src_.json["buffers"].push_back({{"byteLength", decoded.size()}});
      src_.buffers.push_back(std::move(decoded));
      no_data_.push_back(0);
    }
    for (json& b : src_.json["buffers"]) {
      if (!b.is_object() || !b.contains("extensions") || !b["extensions"].is_object()) continue;
      for (std::string_view n : kMeshoptExtensions) b["extensions"].erase(n);
      if (b["extensions"].empty()) b.erase("extensions");
    }
    for (const char* list : {"extensionsUsed", "extensionsRequired"}) {
      auto it = src_.json.find(list);
      if (it == src_.json.end() || !it->is_array()) continue;
      json kept = json::array();
      for (const json& e : *it) {
        if (!e.is_string() ||
            std::find(std::begin(kMeshoptExtensions), std::end(kMeshoptExtensions),
                      e.get<std::string>()) == std::end(kMeshoptExtensions)) {
          kept.push_back(e);
        }
      }
      if (kept.empty()) {
        src_.json.erase(list);
      } else {
        *it = std::move(kept);
      }
    }
  }

  // Byte range of bufferViews[index], checked against its buffer.
  std::string_view buffer_view(uint64_t index, uint64_t* stride = nullptr) {
    const json& v = f_.object_at(src_.json, "bufferViews", static_cast<int64_t>(index));
    const std::string where = "bufferViews[" + std::to_string(index) + "]";
    const uint64_t buffer = f_.integer(v, "buffer", where);
    if (buffer >= src_.buffers.size()) {
      fail(InputErrorCode::kOutOfRange,
           f_.name() + ": " + where + ".buffer " + std::to_string(buffer) + " does not exist");
    }
    const uint64_t offset = f_.integer(v, "byteOffset", where, 0);
    const uint64_t length = f_.integer(v, "byteLength", where);
    if (no_data_[buffer]) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " points at buffers[" +
                                           std::to_string(buffer) +
                                           "], a meshopt fallback that holds no data, "
                                           "without a meshopt extension of its own");
    }
    const std::string& data = src_.buffers[buffer];
    if (offset > data.size() || length > data.size() - offset) {
      fail(InputErrorCode::kOutOfRange,
           f_.name() + ": " + where + " (byteOffset " + std::to_string(offset) + ", byteLength " +
               std::to_string(length) + ") is outside buffers[" + std::to_string(buffer) + "] of " +
               std::to_string(data.size()) + " bytes");
    }
    if (stride) *stride = f_.integer(v, "byteStride", where, 0);
    return std::string_view(data).substr(offset, length);
  }

  AccessorInfo accessor_info(uint64_t index) {
    const json& a = f_.object_at(src_.json, "accessors", static_cast<int64_t>(index));
    const std::string where = accessor_where(static_cast<int64_t>(index));
    AccessorInfo info;
    info.count = f_.integer(a, "count", where);
    info.component_type = static_cast<uint32_t>(f_.integer(a, "componentType", where));
    info.component_size = component_size_of(info.component_type);
    if (info.component_size == 0) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".componentType " +
                                           std::to_string(info.component_type) + " is invalid");
    }
    auto type = a.find("type");
    info.components =
        (type != a.end() && type->is_string()) ? components_of(type->get<std::string>()) : 0;
    if (info.components == 0)
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".type is missing or invalid");
    auto normalized = a.find("normalized");
    info.normalized = normalized != a.end() && normalized->is_boolean() && normalized->get<bool>();
    return info;
  }

  struct DenseRange {
    const uint8_t* base = nullptr;  // first element
    uint64_t stride = 0;
  };

  // Where the elements of an accessor with a bufferView lie, checked to be inside the view.
  DenseRange dense_range(uint64_t index, const AccessorInfo& info) {
    const json& a = src_.json["accessors"][index];
    const std::string where = accessor_where(static_cast<int64_t>(index));
    const size_t element_size = info.component_size * static_cast<size_t>(info.components);
    uint64_t stride = 0;
    const std::string_view view = buffer_view(f_.integer(a, "bufferView", where), &stride);
    if (stride == 0) stride = element_size;
    if (stride < element_size) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + where + " byteStride " + std::to_string(stride) +
               " is smaller than its element (" + std::to_string(element_size) + " bytes)");
    }
    const uint64_t offset = f_.integer(a, "byteOffset", where, 0);
    // Every element must lie inside the view: check with the declared count before allocating.
    // glTF 2.0 asks for count >= 1, but exporters write empty accessors on empty views (an unused
    // attribute, a primitive without faces); they hold nothing, so nothing can be out of range.
    if (offset > view.size() ||
        (info.count > 0 && ((info.count - 1) > (view.size() - offset) / stride ||
                            offset + (info.count - 1) * stride + element_size > view.size()))) {
      fail(InputErrorCode::kOutOfRange,
           f_.name() + ": " + where + " (count " + std::to_string(info.count) + ", byteOffset " +
               std::to_string(offset) + ", stride " + std::to_string(stride) +
               ") reaches past its bufferView of " + std::to_string(view.size()) + " bytes");
    }
    return {reinterpret_cast<const uint8_t*>(view.data()) + offset, stride};
  }

  // Every bufferView inside its buffer, and every accessor's elements and sparse substitutions
  // inside their views, decoded or not: the writer copies what it does not decode (points and
  // lines, images, animations) into the output, which must stay valid.
  void check_views_and_accessors() {
    const json& views = f_.array(src_.json, "bufferViews");
    for (uint64_t i = 0; i < views.size(); ++i) buffer_view(i);
    const json& accessors = f_.array(src_.json, "accessors");
    for (uint64_t i = 0; i < accessors.size(); ++i) {
      const AccessorInfo info = accessor_info(i);
      if (accessors[i].contains("bufferView")) dense_range(i, info);
      if (auto sparse = accessors[i].find("sparse"); sparse != accessors[i].end()) {
        sparse_range(*sparse, info, accessor_where(static_cast<int64_t>(i)));
      }
    }
  }

  // The accessors a pass-through (points, lines) primitive names must exist.
  void check_pass_through(const json& prim, const std::string& where) {
    auto attributes = prim.find("attributes");
    if (attributes == prim.end() || !attributes->is_object()) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has no attributes object");
    }
    for (auto& [key, value] : attributes->items()) {
      accessor_info(f_.integer(*attributes, key.c_str(), where + ".attributes"));
    }
    if (prim.contains("indices")) accessor_info(f_.integer(prim, "indices", where));
  }

  // All values of an accessor as doubles (count × components), sparse applied.
  std::vector<double> read_accessor(uint64_t index, int expected_components) {
    const AccessorInfo info = accessor_info(index);
    const std::string where = accessor_where(static_cast<int64_t>(index));
    if (info.components != expected_components) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + where + " has " + std::to_string(info.components) +
               " components, expected " + std::to_string(expected_components));
    }
    const json& a = src_.json["accessors"][index];
    std::vector<double> values;
    auto view_it = a.find("bufferView");
    if (view_it != a.end()) {
      const DenseRange range = dense_range(index, info);
      values.resize(info.count * static_cast<size_t>(info.components));
      for (uint64_t i = 0; i < info.count; ++i) {
        const uint8_t* e = range.base + i * range.stride;
        for (int c = 0; c < info.components; ++c) {
          values[i * info.components + c] =
              read_component(e + c * info.component_size, info.component_type, info.normalized);
        }
      }
    } else {
      // Without a bufferView the elements are zeros (glTF 2.0, 5.1.1), before any sparse
      // substitution. Nothing in the file backs them, so a few bytes could declare hundreds of
      // millions of them within the triangle budget: allow no more than the buffers hold bytes.
      uint64_t buffer_bytes = 0;
      for (const std::string& b : src_.buffers) buffer_bytes += b.size();
      if (info.count > options_.max_triangles * 3 || info.count > buffer_bytes) {
        fail(InputErrorCode::kTooLarge,
             f_.name() + ": " + where + ".count " + std::to_string(info.count) +
                 " is too large for an accessor without bufferView (the buffers hold " +
                 std::to_string(buffer_bytes) + " bytes)");
      }
      values.assign(info.count * static_cast<size_t>(info.components), 0.0);
    }
    auto sparse = a.find("sparse");
    if (sparse != a.end()) apply_sparse(*sparse, info, where, values);
    return values;
  }

  struct SparseRange {
    uint64_t count = 0;
    uint32_t index_type = 0;
    size_t index_size = 0;
    const uint8_t* indices = nullptr;
    const uint8_t* values = nullptr;
  };

  // Where the substitutions of a sparse accessor lie, checked to be inside their views.
  SparseRange sparse_range(const json& sparse, const AccessorInfo& info, const std::string& where) {
    if (!sparse.is_object())
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".sparse is not an object");
    SparseRange r;
    r.count = f_.integer(sparse, "count", where + ".sparse");
    auto indices = sparse.find("indices");
    auto vals = sparse.find("values");
    if (indices == sparse.end() || !indices->is_object() || vals == sparse.end() ||
        !vals->is_object()) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + where + ".sparse needs indices and values");
    }
    r.index_type =
        static_cast<uint32_t>(f_.integer(*indices, "componentType", where + ".sparse.indices"));
    r.index_size = component_size_of(r.index_type);
    if (r.index_type != 5121 && r.index_type != 5123 && r.index_type != 5125) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + where + ".sparse.indices.componentType is invalid");
    }
    const std::string_view iv =
        buffer_view(f_.integer(*indices, "bufferView", where + ".sparse.indices"));
    const uint64_t io = f_.integer(*indices, "byteOffset", where + ".sparse.indices", 0);
    const std::string_view vv =
        buffer_view(f_.integer(*vals, "bufferView", where + ".sparse.values"));
    const uint64_t vo = f_.integer(*vals, "byteOffset", where + ".sparse.values", 0);
    const size_t element_size = info.component_size * info.components;
    if (io > iv.size() || r.count > (iv.size() - io) / r.index_size || vo > vv.size() ||
        r.count > (vv.size() - vo) / element_size) {
      fail(InputErrorCode::kOutOfRange, f_.name() + ": " + where + ".sparse (count " +
                                            std::to_string(r.count) +
                                            ") reaches past its bufferViews");
    }
    // More substitutions than elements means some index repeats or is out of range (glTF 2.0
    // requires strictly increasing indices below count).
    if (r.count > info.count) {
      fail(InputErrorCode::kOutOfRange, f_.name() + ": " + where + ".sparse.count " +
                                            std::to_string(r.count) + " exceeds the count " +
                                            std::to_string(info.count) + " of its accessor");
    }
    r.indices = reinterpret_cast<const uint8_t*>(iv.data()) + io;
    r.values = reinterpret_cast<const uint8_t*>(vv.data()) + vo;
    return r;
  }

  void apply_sparse(const json& sparse, const AccessorInfo& info, const std::string& where,
                    std::vector<double>& values) {
    const SparseRange r = sparse_range(sparse, info, where);
    const size_t element_size = info.component_size * info.components;
    for (uint64_t k = 0; k < r.count; ++k) {
      const uint64_t target =
          static_cast<uint64_t>(read_component(r.indices + k * r.index_size, r.index_type, false));
      if (target >= info.count) {
        fail(InputErrorCode::kOutOfRange, f_.name() + ": " + where + ".sparse index " +
                                              std::to_string(target) + " is not below count " +
                                              std::to_string(info.count));
      }
      const uint8_t* e = r.values + k * element_size;
      for (int c = 0; c < info.components; ++c) {
        values[target * info.components + c] =
            read_component(e + c * info.component_size, info.component_type, info.normalized);
      }
    }
  }

  void read_meshes(MeshDocument& doc) {
    const json& meshes = f_.array(src_.json, "meshes");
    uint64_t triangles_seen = 0;
    size_t other_primitives = 0, empty_primitives = 0;
    for (size_t m = 0; m < meshes.size(); ++m) {
      const json& mesh = f_.object_at(src_.json, "meshes", static_cast<int64_t>(m));
      const std::string mesh_where = "meshes[" + std::to_string(m) + "]";
      auto prims = mesh.find("primitives");
      if (prims == mesh.end() || !prims->is_array()) {
        fail(InputErrorCode::kMalformed,
             f_.name() + ": " + mesh_where + " has no primitives array");
      }
      for (size_t p = 0; p < prims->size(); ++p) {
        const json& prim = (*prims)[p];
        const std::string where = mesh_where + ".primitives[" + std::to_string(p) + "]";
        if (!prim.is_object())
          fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " is not an object");
        const uint64_t mode = f_.integer(prim, "mode", where, 4);
        if (mode > 6)
          fail(InputErrorCode::kMalformed,
               f_.name() + ": " + where + ".mode " + std::to_string(mode) + " is invalid");
        if (mode < 4) {
          check_pass_through(prim, where);
          ++other_primitives;  // points and lines pass through untouched
          continue;
        }
        MeshUnit unit;
        unit.gltf_mesh = static_cast<int>(m);
        unit.gltf_primitive = static_cast<int>(p);
        unit.name = where;
        if (auto name = mesh.find("name"); name != mesh.end() && name->is_string()) {
          unit.name += " ('" + name->get<std::string>() + "')";
        }
        const size_t warnings_before = doc.warnings.size();
        std::vector<AttributeChannel> channels;
        TriangleMesh raw =
            read_primitive(prim, mode, where, triangles_seen, doc.warnings, channels);
        if (raw.triangles.empty()) {
          // Nothing to remesh (empty accessors, fewer than 3 vertices): kept as it is, like points
          // and lines, rather than written back with accessors of count 0, which glTF forbids.
          doc.warnings.resize(warnings_before);
          ++empty_primitives;
          continue;
        }
        unit.input_vertices = raw.positions.size();
        unit.mesh = weld_by_position(raw);
        if (!channels.empty()) {
          unit.vertex_attributes = make_vertex_attributes(raw, unit.mesh, std::move(channels));
        }
        doc.units.push_back(std::move(unit));
      }
    }
    if (doc.units.empty()) {
      fail(InputErrorCode::kEmpty,
           f_.name() + ": no triangle primitive to remesh (" + std::to_string(meshes.size()) +
               " meshes, " + std::to_string(other_primitives) + " point/line primitives" +
               (empty_primitives ? ", " + std::to_string(empty_primitives) + " without triangles"
                                 : "") +
               ")");
    }
  }

 private:
  TriangleMesh read_primitive(const json& prim, uint64_t mode, const std::string& where,
                              uint64_t& triangles_seen, std::vector<std::string>& warnings,
                              std::vector<AttributeChannel>& channels) {
    auto attributes = prim.find("attributes");
    if (attributes == prim.end() || !attributes->is_object()) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has no attributes object");
    }
    const bool is_draco = prim.contains("extensions") && prim["extensions"].is_object() &&
                          prim["extensions"].contains("KHR_draco_mesh_compression");
    for (auto& [key, value] : attributes->items()) {
      if (key == "POSITION" || (is_draco && key == "NORMAL")) continue;
      if (key == "TANGENT") {
        warnings.push_back(where +
                           ": attribute TANGENT is dropped (viewers compute MikkTSpace "
                           "tangents when it is absent)");
      } else if (is_draco || !is_carried_attribute(key)) {
        warnings.push_back(where + ": attribute " + key + " is dropped (remeshing does not carry " +
                           (is_draco ? "Draco-compressed attributes" : "it") + " over yet)");
      }
    }
    if (attributes->find("POSITION") == attributes->end()) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has no POSITION attribute");
    }

    if (auto ext = prim.find("extensions"); ext != prim.end() && ext->is_object()) {
      if (auto draco = ext->find("KHR_draco_mesh_compression"); draco != ext->end()) {
        TriangleMesh raw = read_draco_primitive(prim, *draco, *attributes, where, triangles_seen);
        // Target accessors are plain, in the order the bitstream decodes to (the extension's
        // implementation note), which is the order of `raw`.
        read_targets(prim, where, raw.positions.size(), warnings, channels);
        return raw;
      }
    }

    TriangleMesh raw;
    const uint64_t position_accessor = f_.integer(*attributes, "POSITION", where + ".attributes");
    const AccessorInfo position_info = accessor_info(position_accessor);
    check_triangle_budget(mode == 4 ? position_info.count / 3 : position_info.count, triangles_seen,
                          where);
    const std::vector<double> xyz = read_accessor(position_accessor, 3);
    raw.positions.resize(position_info.count);
    for (size_t i = 0; i < raw.positions.size(); ++i) {
      raw.positions[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (!std::isfinite(xyz[3 * i]) || !std::isfinite(xyz[3 * i + 1]) ||
          !std::isfinite(xyz[3 * i + 2])) {
        fail(InputErrorCode::kNonFinite,
             f_.name() + ": " + accessor_where(static_cast<int64_t>(position_accessor)) +
                 " (POSITION of " + where + ") vertex " + std::to_string(i) + " is not finite");
      }
    }

    std::vector<uint32_t> indices;
    if (auto idx = prim.find("indices"); idx != prim.end()) {
      const uint64_t accessor = f_.integer(prim, "indices", where);
      const AccessorInfo info = accessor_info(accessor);
      if (info.component_type != 5121 && info.component_type != 5123 &&
          info.component_type != 5125) {
        fail(InputErrorCode::kMalformed,
             f_.name() + ": " + accessor_where(static_cast<int64_t>(accessor)) + " (indices of " +
                 where + ") is not of an unsigned integer type");
      }
      check_triangle_budget(mode == 4 ? info.count / 3 : info.count, triangles_seen, where);
      const std::vector<double> values = read_accessor(accessor, 1);
      indices.resize(values.size());
      for (size_t i = 0; i < values.size(); ++i) {
        if (values[i] >= static_cast<double>(raw.positions.size())) {
          fail(InputErrorCode::kOutOfRange,
               f_.name() + ": " + accessor_where(static_cast<int64_t>(accessor)) + " (indices of " +
                   where + ") element " + std::to_string(i) + " is " +
                   std::to_string(static_cast<uint64_t>(values[i])) + ", but there are only " +
                   std::to_string(raw.positions.size()) + " vertices");
        }
        indices[i] = static_cast<uint32_t>(values[i]);
      }
    } else {
      indices.resize(raw.positions.size());
      for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<uint32_t>(i);
    }
    raw.triangles = assemble_triangles(indices, mode, where);
    triangles_seen += raw.triangles.size();
    read_channels(*attributes, where, position_info.count, warnings, channels);
    read_targets(prim, where, position_info.count, warnings, channels);
    return raw;
  }

  // The POSITION and NORMAL deltas of every morph target as channels (gltf_morph_targets.h),
  // read like the attributes (sparse, any component type). All primitives of a mesh must have as
  // many targets, so a primitive keeps all of its targets or none.
  void read_targets(const json& prim, const std::string& where, uint64_t vertices,
                    std::vector<std::string>& warnings, std::vector<AttributeChannel>& channels) {
    auto targets = prim.find("targets");
    if (targets == prim.end()) return;
    if (!targets->is_array())
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".targets is not an array");
    std::vector<AttributeChannel> deltas;
    for (size_t t = 0; t < targets->size(); ++t) {
      const json& target = (*targets)[t];
      const std::string target_where = where + ".targets[" + std::to_string(t) + "]";
      if (!target.is_object())
        fail(InputErrorCode::kMalformed, f_.name() + ": " + target_where + " is not an object");
      bool kept = false;
      for (auto& [key, value] : target.items()) {
        if (key != "POSITION" && key != "NORMAL") {
          warnings.push_back(target_where + ": " + key + " deltas are dropped" +
                             (key == "TANGENT" ? " (viewers compute MikkTSpace tangents when "
                                                 "TANGENT is absent)"
                                               : " (remeshing carries POSITION and NORMAL only)"));
          continue;
        }
        const uint64_t accessor = f_.integer(target, key.c_str(), target_where);
        const AccessorInfo info = accessor_info(accessor);
        const bool fits = info.count == vertices && info.components == 3;
        std::vector<double> values;
        if (fits) values = read_accessor(accessor, 3);
        if (!fits ||
            !std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); })) {
          warnings.push_back(where + ": morph targets are dropped (" + target_where + "." + key +
                             ": " + std::to_string(info.count) + " elements of " +
                             std::to_string(info.components) + " components for " +
                             std::to_string(vertices) + " vertices, or not finite)");
          return;
        }
        deltas.push_back({morph_channel_name(t, key), 3, 5126, false, std::move(values)});
        kept = true;
      }
      // A target that morphed only what is dropped still counts: zero offsets keep the count.
      if (!kept) {
        deltas.push_back({morph_channel_name(t, "POSITION"), 3, 5126, false,
                          std::vector<double>(3 * vertices, 0.0)});
      }
    }
    for (AttributeChannel& c : deltas) channels.push_back(std::move(c));
  }

  // The carried attributes of a plain primitive (gltf_attributes.h), one tuple per vertex.
  void read_channels(const json& attributes, const std::string& where, uint64_t vertices,
                     std::vector<std::string>& warnings, std::vector<AttributeChannel>& channels) {
    for (auto& [key, value] : attributes.items()) {
      if (key == "POSITION" || !is_carried_attribute(key)) continue;
      const uint64_t accessor = f_.integer(attributes, key.c_str(), where + ".attributes");
      const AccessorInfo info = accessor_info(accessor);
      if (info.count != vertices || info.components < 1 || info.components > 4) {
        warnings.push_back(where + ": attribute " + key + " is dropped (" +
                           std::to_string(info.count) + " elements of " +
                           std::to_string(info.components) + " components for " +
                           std::to_string(vertices) + " vertices)");
        continue;
      }
      channels.push_back({key, info.components, info.component_type, info.normalized,
                          read_accessor(accessor, info.components)});
    }
  }

  TriangleMesh read_draco_primitive(const json& prim, const json& draco, const json& attributes,
                                    const std::string& where, uint64_t& triangles_seen) {
    const std::string ext_where = where + ".extensions.KHR_draco_mesh_compression";
    if (!draco.is_object())
      fail(InputErrorCode::kMalformed, f_.name() + ": " + ext_where + " is not an object");
    const std::string_view bytes = buffer_view(f_.integer(draco, "bufferView", ext_where));
    auto ids = draco.find("attributes");
    if (ids == draco.end() || !ids->is_object() || ids->find("POSITION") == ids->end()) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + ext_where + " has no attributes.POSITION");
    }
    const uint64_t position_id = f_.integer(*ids, "POSITION", ext_where + ".attributes");
    (void)attributes;
    // The indices accessor declares how many triangles the decoder will produce: check that before
    // decoding.
    if (prim.find("indices") != prim.end()) {
      check_triangle_budget(accessor_info(f_.integer(prim, "indices", where)).count / 3,
                            triangles_seen, where);
    }
    DracoDecoded decoded =
        decode_draco(bytes, f_.name() + ": " + ext_where, static_cast<int>(position_id));
    check_triangle_budget(decoded.mesh.triangles.size(), triangles_seen, where);
    triangles_seen += decoded.mesh.triangles.size();
    return std::move(decoded.mesh);
  }

  std::vector<Triangle> assemble_triangles(const std::vector<uint32_t>& idx, uint64_t mode,
                                           const std::string& where) {
    std::vector<Triangle> tris;
    if (mode == 4) {
      if (idx.size() % 3 != 0) {
        fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has " +
                                             std::to_string(idx.size()) +
                                             " indices, not a multiple of 3 for TRIANGLES");
      }
      tris.resize(idx.size() / 3);
      for (size_t t = 0; t < tris.size(); ++t)
        tris[t] = {idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]};
    } else if (idx.size() >= 3) {
      tris.reserve(idx.size() - 2);
      for (size_t i = 0; i + 2 < idx.size(); ++i) {
        if (mode == 5) {  // strip: every other triangle is flipped to keep the winding
          tris.push_back(i % 2 == 0 ? Triangle{idx[i], idx[i + 1], idx[i + 2]}
                                    : Triangle{idx[i + 1], idx[i], idx[i + 2]});
        } else {  // fan
          tris.push_back({idx[i + 1], idx[i + 2], idx[0]});
        }
      }
    }
    return tris;
  }

  void check_triangle_budget(uint64_t more, uint64_t seen, const std::string& where) {
    if (more > options_.max_triangles || seen + more > options_.max_triangles) {
      fail(InputErrorCode::kTooLarge, f_.name() + ": " + where +
                                          " brings the triangle count over the limit of " +
                                          std::to_string(options_.max_triangles));
    }
  }

  std::string load_uri(const std::string& uri, const std::string& where, uint64_t length,
                       const std::filesystem::path& dir) {
    std::string data;
    if (uri.rfind("data:", 0) == 0) {
      const size_t comma = uri.find(',');
      if (comma == std::string::npos || uri.substr(0, comma).find(";base64") == std::string::npos) {
        fail(InputErrorCode::kUnsupported,
             f_.name() + ": " + where + ".uri is a data URI without base64 payload");
      }
      data = decode_base64(std::string_view(uri).substr(comma + 1), where);
    } else {
      if (!options_.allow_external_files || dir.empty()) {
        fail(InputErrorCode::kUnsupported,
             f_.name() + ": " + where + ".uri '" + uri +
                 "' refers to an external file, which is not allowed here; "
                 "embed the buffer (GLB or data URI)");
      }
      const std::filesystem::path rel =
          std::filesystem::path(percent_decoded(uri)).lexically_normal();
      if (rel.is_absolute() || rel.empty() || *rel.begin() == "..") {
        fail(InputErrorCode::kUnsupported, f_.name() + ": " + where + ".uri '" + uri +
                                               "' points outside the glTF file's directory");
      }
      const std::filesystem::path path = dir / rel;
      std::ifstream in(path, std::ios::binary);
      if (!in)
        fail(InputErrorCode::kUnreadable,
             f_.name() + ": " + where + ": cannot open '" + path.string() + "'");
      std::error_code ec;
      const uintmax_t size = std::filesystem::file_size(path, ec);
      if (ec || size > options_.max_buffer_bytes) {
        fail(InputErrorCode::kTooLarge,
             f_.name() + ": " + where + ": '" + path.string() + "' is too large or unreadable");
      }
      data.resize(size);
      in.read(data.data(), static_cast<std::streamsize>(size));
    }
    if (data.size() < length) {
      fail(InputErrorCode::kTruncated, f_.name() + ": " + where + " declares " +
                                           std::to_string(length) + " bytes but its data holds " +
                                           std::to_string(data.size()));
    }
    data.resize(length);
    return data;
  }

  std::string decode_base64(std::string_view text, const std::string& where) {
    static const auto table = [] {
      std::array<int8_t, 256> t;
      t.fill(-1);
      const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
      for (int i = 0; i < 64; ++i) t[static_cast<uint8_t>(alphabet[i])] = static_cast<int8_t>(i);
      return t;
    }();
    if (text.size() / 4 * 3 > options_.max_buffer_bytes) {
      fail(InputErrorCode::kTooLarge,
           f_.name() + ": " + where + " data URI is larger than the limit");
    }
    std::string out;
    out.reserve(text.size() / 4 * 3);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '=') break;
      const int8_t v = table[static_cast<uint8_t>(c)];
      if (v < 0) {
        fail(InputErrorCode::kMalformed, f_.name() + ": " + where +
                                             " data URI has an invalid base64 character at " +
                                             std::to_string(i));
      }
      acc = (acc << 6) | static_cast<uint32_t>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(static_cast<char>((acc >> bits) & 0xFF));
      }
    }
    return out;
  }

  bool uses_meshopt() const {
    auto views = src_.json.find("bufferViews");
    if (views == src_.json.end() || !views->is_array()) return false;
    for (const json& v : *views) {
      if (!v.is_object()) continue;
      auto ext = v.find("extensions");
      if (ext == v.end() || !ext->is_object()) continue;
      for (std::string_view n : kMeshoptExtensions) {
        if (ext->contains(n)) return true;
      }
    }
    return false;
  }

  static bool is_meshopt_fallback(const json& buffer) {
    auto ext = buffer.find("extensions");
    if (ext == buffer.end() || !ext->is_object()) return false;
    for (std::string_view n : kMeshoptExtensions) {
      auto e = ext->find(n);
      if (e != ext->end() && e->is_object() && e->value("fallback", false) == true) return true;
    }
    return false;
  }

  struct MeshoptCodec {
    MeshoptMode mode = MeshoptMode::kAttributes;
    MeshoptFilter filter = MeshoptFilter::kNone;
    std::string mode_name, filter_name;
  };

  // The extension's `mode` and `filter`, which select the decoder.
  MeshoptCodec meshopt_codec(const json& ext, const std::string& where) const {
    const std::string& name = f_.name();
    auto text = [&](const char* key, const char* fallback) {
      auto it = ext.find(key);
      if (it == ext.end() && fallback) return std::string(fallback);
      if (it == ext.end() || !it->is_string()) {
        fail(InputErrorCode::kMalformed,
             name + ": " + where + "." + key + " is missing or not a string");
      }
      return it->get<std::string>();
    };
    MeshoptCodec c{.mode_name = text("mode", nullptr), .filter_name = text("filter", "NONE")};
    if (c.mode_name == "ATTRIBUTES") {
      c.mode = MeshoptMode::kAttributes;
    } else if (c.mode_name == "TRIANGLES") {
      c.mode = MeshoptMode::kTriangles;
    } else if (c.mode_name == "INDICES") {
      c.mode = MeshoptMode::kIndices;
    } else {
      fail(InputErrorCode::kMalformed, name + ": " + where + ".mode '" + c.mode_name +
                                           "' is none of ATTRIBUTES, TRIANGLES, INDICES");
    }
    if (c.filter_name == "NONE") {
      c.filter = MeshoptFilter::kNone;
    } else if (c.filter_name == "OCTAHEDRAL") {
      c.filter = MeshoptFilter::kOctahedral;
    } else if (c.filter_name == "QUATERNION") {
      c.filter = MeshoptFilter::kQuaternion;
    } else if (c.filter_name == "EXPONENTIAL") {
      c.filter = MeshoptFilter::kExponential;
    } else if (c.filter_name == "COLOR") {
      fail(InputErrorCode::kUnsupported,
           name + ": " + where + ".filter COLOR is not supported (meshoptimizer 0.18 lacks it)");
    } else {
      fail(InputErrorCode::kMalformed,
           name + ": " + where + ".filter '" + c.filter_name + "' is not a meshopt filter");
    }
    return c;
  }

  // Which of the specification's layout rules, which are also the decoders' preconditions, a
  // stream breaks; nullptr if none.
  static const char* meshopt_layout_error(const MeshoptCodec& c, uint64_t stride, uint64_t count) {
    if (c.mode == MeshoptMode::kAttributes) {
      if (stride == 0 || stride % 4 != 0 || stride > 256) {
        return "ATTRIBUTES needs a byteStride that is a multiple of 4, from 4 to 256";
      }
      if (c.filter == MeshoptFilter::kOctahedral && stride != 4 && stride != 8) {
        return "OCTAHEDRAL needs byteStride 4 or 8";
      }
      if (c.filter == MeshoptFilter::kQuaternion && stride != 8) {
        return "QUATERNION needs byteStride 8";
      }
      return nullptr;
    }
    if (stride != 2 && stride != 4) return "TRIANGLES and INDICES need byteStride 2 or 4";
    if (c.filter != MeshoptFilter::kNone) return "TRIANGLES and INDICES take no filter";
    if (c.mode == MeshoptMode::kTriangles && count % 3 != 0) {
      return "TRIANGLES needs a count that is a multiple of 3";
    }
    return nullptr;
  }

  // The decoded bytes of one compressed view, after checking the extension's fields against the
  // layout rules of the specification and the view they stand for.
  std::string decode_meshopt_view(const json& view, const json& ext, const std::string& where,
                                  uint64_t decoded_before) {
    const std::string& name = f_.name();
    if (!ext.is_object()) fail(InputErrorCode::kMalformed, name + ": " + where + " is no object");
    const uint64_t buffer = f_.integer(ext, "buffer", where);
    if (buffer >= src_.buffers.size()) {
      fail(InputErrorCode::kOutOfRange,
           name + ": " + where + ".buffer " + std::to_string(buffer) + " does not exist");
    }
    if (no_data_[buffer]) {
      fail(InputErrorCode::kMalformed, name + ": " + where + ".buffer " + std::to_string(buffer) +
                                           " is a fallback buffer that holds no data");
    }
    const uint64_t offset = f_.integer(ext, "byteOffset", where, 0);
    const uint64_t length = f_.integer(ext, "byteLength", where);
    const std::string& data = src_.buffers[buffer];
    if (offset > data.size() || length > data.size() - offset) {
      fail(InputErrorCode::kOutOfRange,
           name + ": " + where + " (byteOffset " + std::to_string(offset) + ", byteLength " +
               std::to_string(length) + ") is outside buffers[" + std::to_string(buffer) + "] of " +
               std::to_string(data.size()) + " bytes");
    }
    const uint64_t stride = f_.integer(ext, "byteStride", where);
    const uint64_t count = f_.integer(ext, "count", where);
    const MeshoptCodec codec = meshopt_codec(ext, where);
    if (const char* broken = meshopt_layout_error(codec, stride, count)) {
      fail(InputErrorCode::kMalformed, name + ": " + where + " (mode " + codec.mode_name +
                                           ", filter " + codec.filter_name + ", byteStride " +
                                           std::to_string(stride) + "): " + broken);
    }
    const std::string view_where = where.substr(0, where.find(".extensions"));
    const uint64_t view_length = f_.integer(view, "byteLength", view_where);
    if (count > view_length / stride || count * stride != view_length) {
      fail(InputErrorCode::kMalformed, name + ": " + where + " decodes to " +
                                           std::to_string(count) + " x " + std::to_string(stride) +
                                           " bytes, but " + view_where + ".byteLength is " +
                                           std::to_string(view_length));
    }
    if (view.contains("byteStride") && f_.integer(view, "byteStride", view_where) != stride) {
      fail(InputErrorCode::kMalformed,
           name + ": " + where + ".byteStride differs from " + view_where + ".byteStride");
    }
    if (view_length >
        options_.max_buffer_bytes - std::min(decoded_before, options_.max_buffer_bytes)) {
      fail(InputErrorCode::kTooLarge,
           name + ": " + where + " decodes to " + std::to_string(view_length) +
               " bytes, over the buffer limit of " + std::to_string(options_.max_buffer_bytes));
    }
    // The densest codec (attributes) spends at least 2 bits on 16 bytes, 64:1; a stream that
    // claims far more than that is no valid stream, and is refused before it takes the memory.
    if (view_length / 256 > length) {
      fail(InputErrorCode::kMalformed, name + ": " + where + " claims " +
                                           std::to_string(view_length) + " bytes from " +
                                           std::to_string(length) + " compressed bytes");
    }
    return decode_meshopt(std::string_view(data).substr(offset, length), count, stride, codec.mode,
                          codec.filter, name + ": " + where);
  }

  GltfSource& src_;
  Fields f_;
  const ReadOptions& options_;
  std::vector<char> no_data_;  // per buffer: a meshopt fallback, never loaded
};

MeshDocument parse_document(std::shared_ptr<GltfSource> source, std::string_view bin_chunk,
                            bool has_bin, const std::string& name, const ReadOptions& options,
                            const std::filesystem::path& dir, MeshFormat format) {
  const json& asset = source->json.contains("asset") ? source->json["asset"] : json();
  if (!asset.is_object() || !asset.contains("version") || !asset["version"].is_string()) {
    fail(InputErrorCode::kMalformed, name + ": not a glTF document (no asset.version)");
  }
  const std::string version = asset["version"].get<std::string>();
  if (version.rfind("2.", 0) != 0) {
    fail(InputErrorCode::kUnsupported,
         name + ": glTF version " + version + " is not supported (only 2.x)");
  }
  if (auto req = source->json.find("extensionsRequired");
      req != source->json.end() && req->is_array()) {
    for (const json& e : *req) {
      if (!e.is_string() || !is_readable_extension(e.get<std::string>())) {
        fail(InputErrorCode::kUnsupported,
             name + ": required extension " + e.dump() + " is not supported");
      }
    }
  }
  MeshDocument doc;
  doc.format = format;
  GltfParser parser(*source, name, options);
  parser.load_buffers(bin_chunk, has_bin, dir);
  load_external_images(*source, dir, options.allow_external_files, doc.warnings);
  parser.decode_meshopt_views();
  parser.check_views_and_accessors();
  parser.read_meshes(doc);
  MeshInstances instances = read_mesh_instances(source->json, name);
  for (MeshUnit& unit : doc.units)
    unit.instances = instances.by_mesh[static_cast<size_t>(unit.gltf_mesh)];  // per primitive
  for (std::string& w : instances.warnings) doc.warnings.push_back(std::move(w));
  doc.gltf = std::move(source);
  return doc;
}

}  // namespace

MeshDocument read_glb(std::string_view bytes, const std::string& name, const ReadOptions& options,
                      const std::filesystem::path& dir) {
  if (bytes.size() < 12) {
    fail(InputErrorCode::kTruncated,
         name + ": " + std::to_string(bytes.size()) + " bytes is too short for a GLB header");
  }
  if (read_u32(bytes, 0) != kGlbMagic)
    fail(InputErrorCode::kBadMagic, name + ": not a GLB file (wrong magic)");
  if (read_u32(bytes, 4) != 2) {
    fail(InputErrorCode::kUnsupported, name + ": GLB container version " +
                                           std::to_string(read_u32(bytes, 4)) +
                                           " is not supported (only 2)");
  }
  const uint32_t length = read_u32(bytes, 8);
  if (length > bytes.size()) {
    fail(InputErrorCode::kTruncated, name + ": GLB header declares " + std::to_string(length) +
                                         " bytes but the file has " + std::to_string(bytes.size()));
  }
  bytes = bytes.substr(0, length);
  std::string_view json_chunk, bin_chunk;
  bool has_json = false, has_bin = false;
  size_t offset = 12;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < 8)
      fail(InputErrorCode::kTruncated,
           name + ": GLB chunk header at byte " + std::to_string(offset) + " is cut off");
    const uint32_t chunk_length = read_u32(bytes, offset);
    const uint32_t chunk_type = read_u32(bytes, offset + 4);
    if (chunk_length > bytes.size() - offset - 8) {
      fail(InputErrorCode::kTruncated, name + ": GLB chunk at byte " + std::to_string(offset) +
                                           " declares " + std::to_string(chunk_length) +
                                           " bytes, past the end of the file");
    }
    const std::string_view data = bytes.substr(offset + 8, chunk_length);
    if (!has_json) {
      if (chunk_type != kChunkJson)
        fail(InputErrorCode::kMalformed, name + ": the first GLB chunk is not JSON");
      json_chunk = data;
      has_json = true;
    } else if (chunk_type == kChunkBin && !has_bin) {
      bin_chunk = data;
      has_bin = true;
    }  // unknown chunks are to be ignored (glTF 2.0, 4.4.3.1)
    offset += 8 + static_cast<size_t>(chunk_length);
    offset = (offset + 3) & ~size_t(3);
  }
  if (!has_json) fail(InputErrorCode::kTruncated, name + ": GLB file has no JSON chunk");
  auto source = std::make_shared<GltfSource>();
  source->json = parse_json(json_chunk, name);
  return parse_document(std::move(source), bin_chunk, has_bin, name, options, dir,
                        MeshFormat::kGlb);
}

MeshDocument read_gltf_json(std::string_view bytes, const std::string& name,
                            const ReadOptions& options, const std::filesystem::path& dir) {
  auto source = std::make_shared<GltfSource>();
  source->json = parse_json(bytes, name);
  return parse_document(std::move(source), {}, false, name, options, dir, MeshFormat::kGltf);
}

}  // namespace nonobtuse
