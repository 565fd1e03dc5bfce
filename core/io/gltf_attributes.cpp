#include "io/gltf_attributes.h"

#include "io/gltf_morph_targets.h"
#include "io/gltf_source.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr uint32_t kFloat = 5126;

const char* type_name(int components) {
  switch (components) {
    case 1:
      return "SCALAR";
    case 2:
      return "VEC2";
    case 3:
      return "VEC3";
    default:
      return "VEC4";
  }
}

size_t component_size(uint32_t type) {
  switch (type) {
    case 5120:
    case 5121:
      return 1;
    case 5122:
    case 5123:
      return 2;
    default:
      return 4;
  }
}

template <typename T>
void append_as(std::string& bytes, double v) {
  const T x = static_cast<T>(v);
  bytes.append(reinterpret_cast<const char*>(&x), sizeof(T));
}

void append_component(std::string& bytes, uint32_t type, double v) {
  switch (type) {
    case 5120:
      return append_as<int8_t>(bytes, v);
    case 5121:
      return append_as<uint8_t>(bytes, v);
    case 5122:
      return append_as<int16_t>(bytes, v);
    case 5123:
      return append_as<uint16_t>(bytes, v);
    case 5125:
      return append_as<uint32_t>(bytes, v);
    default:
      return append_as<float>(bytes, v);
  }
}

// The componentType a channel is written with, see encode_channels.
uint32_t stored_type(const AttributeChannel& c) {
  const AttributeRule rule = rule_of(c);
  const bool keeps_integers = rule == AttributeRule::kJoints || rule == AttributeRule::kNearest;
  const bool fills_words = component_size(c.component_type) * c.components % 4 == 0;
  // UNSIGNED_INT is for indices only in glTF 2.0 (3.6.2.2).
  if (keeps_integers && fills_words && c.component_type != 5125 && !c.normalized) {
    return c.component_type;
  }
  return kFloat;
}

// From the bytes' magic number first (a file's name may lie), else its extension.
std::string mime_type_of(const std::string& bytes, const std::string& uri) {
  if (bytes.rfind("\x89PNG", 0) == 0) return "image/png";
  if (bytes.rfind("\xFF\xD8\xFF", 0) == 0) return "image/jpeg";
  if (bytes.size() >= 12 && bytes.compare(0, 4, "RIFF") == 0 && bytes.compare(8, 4, "WEBP") == 0)
    return "image/webp";
  if (bytes.rfind("\xABKTX 20", 0) == 0) return "image/ktx2";
  std::string ext = std::filesystem::path(uri).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "image/png";
}

std::string base64(std::string_view data) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (size_t i = 0; i < data.size(); i += 3) {
    const size_t n = std::min<size_t>(3, data.size() - i);
    uint32_t v = uint8_t(data[i]) << 16;
    if (n > 1) v |= uint8_t(data[i + 1]) << 8;
    if (n > 2) v |= uint8_t(data[i + 2]);
    for (size_t k = 0; k < 4; ++k) out.push_back(k <= n ? alphabet[(v >> (18 - 6 * k)) & 63] : '=');
  }
  return out;
}

bool has_attribute(const json& primitive, const std::string& name) {
  return primitive.contains("attributes") && primitive["attributes"].contains(name);
}

}  // namespace

bool is_carried_attribute(std::string_view name) {
  return name == "NORMAL" || name.starts_with("TEXCOORD_") || name.starts_with("COLOR_") ||
         name.starts_with("JOINTS_") || name.starts_with("WEIGHTS_") || name.starts_with("_");
}

TriangleMesh split_at_seams(const TriangleMesh& welded, const VertexAttributes& attributes) {
  TriangleMesh split;
  split.positions.resize(attributes.size());
  for (size_t a = 0; a < attributes.size(); ++a)
    split.positions[a] = welded.positions[attributes.position_of[a]];
  split.triangles = attributes.corners;
  return split;
}

std::vector<Vec3> split_normals(const VertexAttributes& attributes,
                                const std::vector<Vec3>& smooth) {
  std::vector<Vec3> normals(attributes.size());
  const AttributeChannel* given = attributes.find("NORMAL");
  for (size_t a = 0; a < attributes.size(); ++a) {
    normals[a] =
        given && given->components == 3
            ? Vec3(given->values[3 * a], given->values[3 * a + 1], given->values[3 * a + 2])
            : smooth[attributes.position_of[a]];
  }
  return normals;
}

std::vector<EncodedChannel> encode_channels(const VertexAttributes& attributes) {
  std::vector<EncodedChannel> out;
  for (const AttributeChannel& c : attributes.channels) {
    // Morph deltas are no attributes of the primitive: gltf_morph_targets.h writes them.
    if (c.name == "NORMAL" || parse_morph_channel(c.name, nullptr, nullptr)) continue;
    const uint32_t type = stored_type(c);
    EncodedChannel e;
    e.name = c.name;
    e.accessor = {
        {"componentType", type}, {"count", attributes.size()}, {"type", type_name(c.components)}};
    e.bytes.reserve(attributes.size() * c.components * component_size(type));
    // Colours and weights are convex combinations of values in [0, 1]: only rounding can leave it.
    const bool unit_range = c.name.starts_with("COLOR_") || c.name.starts_with("WEIGHTS_");
    for (double v : c.values)
      append_component(e.bytes, type, unit_range ? std::clamp(v, 0.0, 1.0) : v);
    out.push_back(std::move(e));
  }
  return out;
}

void load_external_images(GltfSource& source, const std::filesystem::path& dir,
                          bool allow_external_files, std::vector<std::string>& warnings) {
  const auto images = source.json.find("images");
  if (images == source.json.end() || !images->is_array()) return;
  source.images.assign(images->size(), std::string());
  for (size_t i = 0; i < images->size(); ++i) {
    const json& image = (*images)[i];
    if (!image.is_object() || !image.contains("uri") || !image["uri"].is_string()) continue;
    const std::string uri = image["uri"].get<std::string>();
    if (uri.rfind("data:", 0) == 0) continue;
    const std::filesystem::path rel =
        std::filesystem::path(percent_decoded(uri)).lexically_normal();
    const bool inside = !rel.empty() && !rel.is_absolute() && *rel.begin() != "..";
    std::ifstream in;
    if (allow_external_files && !dir.empty() && inside) in.open(dir / rel, std::ios::binary);
    if (!in) {
      warnings.push_back("images[" + std::to_string(i) + "]: '" + uri +
                         "' cannot be read, so it is not embedded: the output refers to it by "
                         "its relative uri");
      continue;
    }
    source.images[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
}

void embed_external_images(json& doc, const GltfSource& source, bool glb,
                           const std::function<size_t(std::string_view)>& add_view) {
  if (!doc.contains("images") || !doc["images"].is_array()) return;
  json& images = doc["images"];
  for (size_t i = 0; i < images.size() && i < source.images.size(); ++i) {
    const std::string& bytes = source.images[i];
    if (bytes.empty()) continue;
    json& image = images[i];
    const std::string mime = image.contains("mimeType") && image["mimeType"].is_string()
                                 ? image["mimeType"].get<std::string>()
                                 : mime_type_of(bytes, image["uri"].get<std::string>());
    if (glb) {
      image.erase("uri");
      image["bufferView"] = add_view(bytes);
      image["mimeType"] = mime;
    } else {
      image["uri"] = "data:" + mime + ";base64," + base64(bytes);
    }
  }
}

std::vector<std::string> drop_dangling_attribute_extensions(const json& doc, json& primitive) {
  std::vector<std::string> dropped;
  if (!primitive.contains("extensions") || !primitive["extensions"].is_object()) return dropped;
  json& ext = primitive["extensions"];
  if (auto features = ext.find("EXT_mesh_features"); features != ext.end()) {
    bool ok = true;
    if (features->contains("featureIds") && (*features)["featureIds"].is_array()) {
      for (const json& ids : (*features)["featureIds"]) {
        if (ids.contains("attribute") && ids["attribute"].is_number_unsigned()) {
          ok &= has_attribute(primitive,
                              "_FEATURE_ID_" + std::to_string(ids["attribute"].get<uint64_t>()));
        }
      }
    }
    if (!ok) {
      ext.erase("EXT_mesh_features");
      dropped.push_back("EXT_mesh_features");
    }
  }
  if (auto meta = ext.find("EXT_structural_metadata");
      meta != ext.end() && meta->contains("propertyAttributes")) {
    const json* root = nullptr;
    if (doc.contains("extensions") && doc["extensions"].contains("EXT_structural_metadata"))
      root = &doc["extensions"]["EXT_structural_metadata"];
    bool ok = root && root->contains("propertyAttributes");
    for (const json& index : (*meta)["propertyAttributes"]) {
      if (!ok || !index.is_number_unsigned() ||
          index.get<size_t>() >= (*root)["propertyAttributes"].size()) {
        ok = false;
        break;
      }
      const json& pa = (*root)["propertyAttributes"][index.get<size_t>()];
      if (!pa.contains("properties") || !pa["properties"].is_object()) continue;
      for (const auto& [name, property] : pa["properties"].items()) {
        if (property.contains("attribute") && property["attribute"].is_string())
          ok &= has_attribute(primitive, property["attribute"].get<std::string>());
      }
    }
    if (!ok) {
      ext.erase("EXT_structural_metadata");
      dropped.push_back("EXT_structural_metadata");
    }
  }
  if (ext.empty()) primitive.erase("extensions");
  return dropped;
}

void for_each_extension_buffer_view_ref(json& doc, const std::function<void(json&)>& visit) {
  if (!doc.contains("extensions") || !doc["extensions"].is_object()) return;
  json& ext = doc["extensions"];
  if (!ext.contains("EXT_structural_metadata")) return;
  json& meta = ext["EXT_structural_metadata"];
  if (!meta.contains("propertyTables") || !meta["propertyTables"].is_array()) return;
  for (json& table : meta["propertyTables"]) {
    if (!table.contains("properties") || !table["properties"].is_object()) continue;
    for (auto& [name, property] : table["properties"].items()) {
      for (const char* key : {"values", "arrayOffsets", "stringOffsets"}) {
        if (property.contains(key)) visit(property[key]);
      }
    }
  }
}

}  // namespace nonobtuse
