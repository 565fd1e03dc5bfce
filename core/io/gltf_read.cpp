// glTF 2.0 reader (.glb and .gltf, with KHR_draco_mesh_compression).
//
// Written against the specification rather than through a general glTF
// loader so that every offset and count of a hostile file is checked before it
// is used, and every error names the object and field at fault. The JSON
// document is kept whole so the writer can carry scenes, nodes, materials and
// extras over unchanged.
#include "io/gltf_read.h"

#include "io/draco_codec.h"
#include "io/gltf_scene.h"
#include "io/gltf_source.h"
#include "mesh/input_error.h"
#include "mesh/weld.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;
constexpr int kMaxJsonDepth = 64;  // deeper nesting is no glTF, and costs stack to copy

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

  void load_buffers(std::string_view bin_chunk, bool has_bin, const std::filesystem::path& dir) {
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
      if (uri == b.end()) {
        if (i != 0 || !has_bin) {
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
    if (info.count == 0 || offset > view.size() ||
        (info.count - 1) > (view.size() - offset) / stride ||
        offset + (info.count - 1) * stride + element_size > view.size()) {
      fail(InputErrorCode::kOutOfRange,
           f_.name() + ": " + where + " (count " + std::to_string(info.count) + ", byteOffset " +
               std::to_string(offset) + ", stride " + std::to_string(stride) +
               ") reaches past its bufferView of " + std::to_string(view.size()) + " bytes");
    }
    return {reinterpret_cast<const uint8_t*>(view.data()) + offset, stride};
  }

  // Every bufferView inside its buffer and every accessor with a bufferView inside its view,
  // decoded or not: the writer copies what it does not decode (points and lines, images,
  // animations) into the output, which must stay valid.
  void check_views_and_accessors() {
    const json& views = f_.array(src_.json, "bufferViews");
    for (uint64_t i = 0; i < views.size(); ++i) buffer_view(i);
    const json& accessors = f_.array(src_.json, "accessors");
    for (uint64_t i = 0; i < accessors.size(); ++i) {
      const AccessorInfo info = accessor_info(i);
      if (accessors[i].contains("bufferView")) dense_range(i, info);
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
      if (a.find("sparse") == a.end()) {
        fail(InputErrorCode::kMalformed,
             f_.name() + ": " + where + " has neither bufferView nor sparse data");
      }
      // Nothing in the file backs these elements, so a few bytes could declare hundreds of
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

  void apply_sparse(const json& sparse, const AccessorInfo& info, const std::string& where,
                    std::vector<double>& values) {
    if (!sparse.is_object())
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + ".sparse is not an object");
    const uint64_t count = f_.integer(sparse, "count", where + ".sparse");
    auto indices = sparse.find("indices");
    auto vals = sparse.find("values");
    if (indices == sparse.end() || !indices->is_object() || vals == sparse.end() ||
        !vals->is_object()) {
      fail(InputErrorCode::kMalformed,
           f_.name() + ": " + where + ".sparse needs indices and values");
    }
    const uint32_t index_type =
        static_cast<uint32_t>(f_.integer(*indices, "componentType", where + ".sparse.indices"));
    const size_t index_size = component_size_of(index_type);
    if (index_type != 5121 && index_type != 5123 && index_type != 5125) {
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
    if (io > iv.size() || count > (iv.size() - io) / index_size || vo > vv.size() ||
        count > (vv.size() - vo) / element_size) {
      fail(InputErrorCode::kOutOfRange, f_.name() + ": " + where + ".sparse (count " +
                                            std::to_string(count) +
                                            ") reaches past its bufferViews");
    }
    for (uint64_t k = 0; k < count; ++k) {
      const uint64_t target = static_cast<uint64_t>(read_component(
          reinterpret_cast<const uint8_t*>(iv.data()) + io + k * index_size, index_type, false));
      if (target >= info.count) {
        fail(InputErrorCode::kOutOfRange, f_.name() + ": " + where + ".sparse index " +
                                              std::to_string(target) + " is not below count " +
                                              std::to_string(info.count));
      }
      const uint8_t* e = reinterpret_cast<const uint8_t*>(vv.data()) + vo + k * element_size;
      for (int c = 0; c < info.components; ++c) {
        values[target * info.components + c] =
            read_component(e + c * info.component_size, info.component_type, info.normalized);
      }
    }
  }

  void read_meshes(MeshDocument& doc) {
    const json& meshes = f_.array(src_.json, "meshes");
    uint64_t triangles_seen = 0;
    size_t other_primitives = 0;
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
        TriangleMesh raw = read_primitive(prim, mode, where, triangles_seen, doc.warnings);
        unit.input_vertices = raw.positions.size();
        unit.mesh = weld_by_position(raw);
        doc.units.push_back(std::move(unit));
      }
    }
    if (doc.units.empty()) {
      fail(InputErrorCode::kEmpty,
           f_.name() + ": no triangle primitive to remesh (" + std::to_string(meshes.size()) +
               " meshes, " + std::to_string(other_primitives) + " point/line primitives)");
    }
  }

 private:
  TriangleMesh read_primitive(const json& prim, uint64_t mode, const std::string& where,
                              uint64_t& triangles_seen, std::vector<std::string>& warnings) {
    auto attributes = prim.find("attributes");
    if (attributes == prim.end() || !attributes->is_object()) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has no attributes object");
    }
    for (auto& [key, value] : attributes->items()) {
      if (key != "POSITION" && key != "NORMAL") {
        warnings.push_back(where + ": attribute " + key +
                           " is dropped (remeshing does not carry it over yet)");
      }
    }
    if (auto targets = prim.find("targets"); targets != prim.end()) {
      warnings.push_back(where +
                         ": morph targets are dropped (remeshing does not carry them over yet)");
    }
    if (attributes->find("POSITION") == attributes->end()) {
      fail(InputErrorCode::kMalformed, f_.name() + ": " + where + " has no POSITION attribute");
    }

    if (auto ext = prim.find("extensions"); ext != prim.end() && ext->is_object()) {
      if (auto draco = ext->find("KHR_draco_mesh_compression"); draco != ext->end()) {
        return read_draco_primitive(prim, *draco, *attributes, where, triangles_seen);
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
    return raw;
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
          std::filesystem::path(percent_decode(uri)).lexically_normal();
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

  static std::string percent_decode(const std::string& s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
          std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
        out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
        i += 2;
      } else {
        out.push_back(s[i]);
      }
    }
    return out;
  }

  GltfSource& src_;
  Fields f_;
  const ReadOptions& options_;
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
      if (!e.is_string() || (e != "KHR_draco_mesh_compression" && e != "KHR_mesh_quantization" &&
                             e != "KHR_materials_unlit" && e != "KHR_texture_transform")) {
        fail(InputErrorCode::kUnsupported,
             name + ": required extension " + e.dump() + " is not supported");
      }
    }
  }
  MeshDocument doc;
  doc.format = format;
  GltfParser parser(*source, name, options);
  parser.load_buffers(bin_chunk, has_bin, dir);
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
