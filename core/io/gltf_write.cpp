// glTF writer; see gltf_write.h for what is kept and dropped.
//
// Encoding and assembly are split so that a report can be embedded, or the
// container changed, without touching the Draco encoder again: a Draco encode
// and decode costs far more than rebuilding the JSON and copying the buffer.
#include "io/gltf_write.h"

#include "io/draco_codec.h"
#include "io/gltf_morph_targets.h"
#include "io/gltf_source.h"
#include "mesh/normals.h"
#include "mesh/weld.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <functional>
#include <utility>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr int kFloat = 5126;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr const char* kDraco = "KHR_draco_mesh_compression";
constexpr const char* kQuantization = "KHR_mesh_quantization";

// Visits every accessor index stored in the document, so that one function
// both counts uses and renumbers them.
void for_each_accessor_ref(json& doc, const std::function<void(json&)>& visit) {
  auto each = [](json& arr, auto&& fn) {
    if (arr.is_array())
      for (json& x : arr) fn(x);
  };
  auto each_value = [&](json& obj) {
    if (obj.is_object())
      for (auto& [k, v] : obj.items()) visit(v);
  };
  if (doc.contains("meshes")) {
    each(doc["meshes"], [&](json& mesh) {
      if (!mesh.contains("primitives")) return;
      each(mesh["primitives"], [&](json& prim) {
        if (prim.contains("attributes")) each_value(prim["attributes"]);
        if (prim.contains("indices")) visit(prim["indices"]);
        if (prim.contains("targets")) each(prim["targets"], [&](json& t) { each_value(t); });
      });
    });
  }
  if (doc.contains("animations")) {
    each(doc["animations"], [&](json& anim) {
      if (!anim.contains("samplers")) return;
      each(anim["samplers"], [&](json& s) {
        if (s.contains("input")) visit(s["input"]);
        if (s.contains("output")) visit(s["output"]);
      });
    });
  }
  if (doc.contains("skins")) {
    each(doc["skins"], [&](json& skin) {
      if (skin.contains("inverseBindMatrices")) visit(skin["inverseBindMatrices"]);
    });
  }
  if (doc.contains("nodes")) {
    each(doc["nodes"], [&](json& node) {
      if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing")) {
        json& inst = node["extensions"]["EXT_mesh_gpu_instancing"];
        if (inst.contains("attributes")) each_value(inst["attributes"]);
      }
    });
  }
}

void for_each_buffer_view_ref(json& doc, const std::function<void(json&)>& visit) {
  if (doc.contains("accessors") && doc["accessors"].is_array()) {
    for (json& a : doc["accessors"]) {
      if (a.contains("bufferView")) visit(a["bufferView"]);
      if (a.contains("sparse") && a["sparse"].is_object()) {
        json& s = a["sparse"];
        if (s.contains("indices") && s["indices"].contains("bufferView"))
          visit(s["indices"]["bufferView"]);
        if (s.contains("values") && s["values"].contains("bufferView"))
          visit(s["values"]["bufferView"]);
      }
    }
  }
  if (doc.contains("images") && doc["images"].is_array()) {
    for (json& img : doc["images"])
      if (img.contains("bufferView")) visit(img["bufferView"]);
  }
  if (doc.contains("meshes") && doc["meshes"].is_array()) {
    for (json& mesh : doc["meshes"]) {
      if (!mesh.contains("primitives")) continue;
      for (json& prim : mesh["primitives"]) {
        if (prim.contains("extensions") && prim["extensions"].contains(kDraco)) {
          json& d = prim["extensions"][kDraco];
          if (d.contains("bufferView")) visit(d["bufferView"]);
        }
      }
    }
  }
  for_each_extension_buffer_view_ref(doc, visit);
}

// Renumbers the references `for_each` visits, keeping only used entries of `list`.
// Indices >= list.size() refer to `appended` (objects added by this writer).
void compact(json& doc, const char* list_name, json appended,
             void (*for_each)(json&, const std::function<void(json&)>&)) {
  json& list = doc[list_name];
  if (!list.is_array()) list = json::array();
  const size_t old_count = list.size();
  const size_t total = old_count + appended.size();
  std::vector<char> used(total, 0);
  for_each(doc, [&](json& ref) {
    if (ref.is_number_unsigned() && ref.get<size_t>() < total) used[ref.get<size_t>()] = 1;
  });
  std::vector<int64_t> remap(total, -1);
  json kept = json::array();
  for (size_t i = 0; i < total; ++i) {
    if (!used[i]) continue;
    remap[i] = static_cast<int64_t>(kept.size());
    kept.push_back(i < old_count ? list[i] : appended[i - old_count]);
  }
  list = std::move(kept);
  for_each(doc, [&](json& ref) {
    if (ref.is_number_unsigned() && ref.get<size_t>() < total) {
      ref = static_cast<uint64_t>(remap[ref.get<size_t>()]);
    }
  });
}

class BinaryBuilder {
 public:
  // Appends bytes at a 4-byte aligned offset and returns a new buffer view.
  json add(std::string_view bytes, int target) {
    while (data_.size() % 4 != 0) data_.push_back('\0');
    json view = {{"buffer", 0}, {"byteOffset", data_.size()}, {"byteLength", bytes.size()}};
    if (target != 0) view["target"] = target;
    data_.append(bytes);
    return view;
  }
  std::string take() {
    while (data_.size() % 4 != 0) data_.push_back('\0');
    return std::move(data_);
  }

 private:
  std::string data_;
};

template <typename T>
std::string_view as_bytes(const std::vector<T>& v) {
  return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

json vec3_accessor(const std::vector<float>& xyz, size_t count, bool with_bounds) {
  json a = {{"componentType", kFloat}, {"count", count}, {"type", "VEC3"}};
  if (with_bounds && count > 0) {
    float lo[3] = {xyz[0], xyz[1], xyz[2]}, hi[3] = {xyz[0], xyz[1], xyz[2]};
    for (size_t i = 0; i < count; ++i) {
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], xyz[3 * i + c]);
        hi[c] = std::max(hi[c], xyz[3 * i + c]);
      }
    }
    a["min"] = {lo[0], lo[1], lo[2]};
    a["max"] = {hi[0], hi[1], hi[2]};
  }
  return a;
}

std::vector<float> to_floats(const std::vector<Vec3>& v) {
  std::vector<float> out(v.size() * 3);
  for (size_t i = 0; i < v.size(); ++i) {
    for (int c = 0; c < 3; ++c) out[3 * i + c] = static_cast<float>(v[i][c]);
  }
  return out;
}

std::string base64(std::string_view data) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const uint32_t n =
        (uint8_t(data[i]) << 16) | (uint8_t(data[i + 1]) << 8) | uint8_t(data[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out.push_back(alphabet[(n >> s) & 63]);
  }
  if (i < data.size()) {
    uint32_t n = uint8_t(data[i]) << 16;
    if (i + 1 < data.size()) n |= uint8_t(data[i + 1]) << 8;
    out.push_back(alphabet[(n >> 18) & 63]);
    out.push_back(alphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < data.size() ? alphabet[(n >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string glb_container(const std::string& json_text, const std::string& bin) {
  std::string j = json_text;
  while (j.size() % 4 != 0) j.push_back(' ');  // the JSON chunk pads with spaces
  const uint32_t total =
      static_cast<uint32_t>(12 + 8 + j.size() + (bin.empty() ? 0 : 8 + bin.size()));
  std::string out;
  out.reserve(total);
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(total);
  u32(static_cast<uint32_t>(j.size()));
  u32(0x4E4F534A);
  out += j;
  if (!bin.empty()) {
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942);
    out += bin;
  }
  return out;
}

void set_extension_listed(json& doc, const char* list, const char* name, bool on) {
  json arr = doc.contains(list) && doc[list].is_array() ? doc[list] : json::array();
  json kept = json::array();
  for (const json& e : arr)
    if (e != name) kept.push_back(e);
  if (on) kept.push_back(name);
  if (kept.empty()) {
    doc.erase(list);
  } else {
    doc[list] = std::move(kept);
  }
}

// Whether an attribute left in the document stores a type that only KHR_mesh_quantization
// allows: POSITION, NORMAL and TANGENT of another type than float, TEXCOORD_n of a signed or
// non-normalized integer type, and morph targets of any integer type. Replaced primitives store
// float32 positions, normals, texcoords and targets, so this is about the primitives kept as they
// were.
bool needs_quantization(const json& doc) {
  const auto list = doc.find("accessors");
  if (list == doc.end() || !list->is_array()) return false;
  const json& accessors = *list;
  auto is_quantized = [&](const std::string& name, const json& ref, bool is_target) {
    if (!ref.is_number_unsigned() || ref.get<size_t>() >= accessors.size()) return false;
    const json& a = accessors[ref.get<size_t>()];
    const int type = a.value("componentType", kFloat);
    if (type == kFloat) return false;
    if (is_target || name == "POSITION" || name == "NORMAL" || name == "TANGENT") return true;
    const bool normalized = a.value("normalized", false);
    return name.starts_with("TEXCOORD_") && (type == 5120 || type == 5122 || !normalized);
  };
  const auto meshes = doc.find("meshes");
  if (meshes == doc.end() || !meshes->is_array()) return false;
  for (const json& mesh : *meshes) {
    if (!mesh.is_object() || !mesh.contains("primitives")) continue;
    for (const json& prim : mesh["primitives"]) {
      if (!prim.is_object()) continue;
      if (prim.contains("attributes") && prim["attributes"].is_object()) {
        for (const auto& [name, ref] : prim["attributes"].items()) {
          if (is_quantized(name, ref, false)) return true;
        }
      }
      if (prim.contains("targets") && prim["targets"].is_array()) {
        for (const json& target : prim["targets"]) {
          if (!target.is_object()) continue;
          for (const auto& [name, ref] : target.items()) {
            if (is_quantized(name, ref, true)) return true;
          }
        }
      }
    }
  }
  return false;
}

// A minimal document with one node and one mesh per unit, for sources that are no glTF.
json fresh_document(const MeshDocument& source) {
  json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}};
  json nodes = json::array(), meshes = json::array(), roots = json::array();
  for (size_t i = 0; i < source.units.size(); ++i) {
    nodes.push_back({{"mesh", i}, {"name", source.units[i].name}});
    meshes.push_back(
        {{"name", source.units[i].name}, {"primitives", json::array({json::object()})}});
    roots.push_back(i);
  }
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["scenes"] = json::array({{{"nodes", roots}}});
  return doc;
}

// (mesh, primitive) of each unit in the document that assembly starts from.
std::vector<std::pair<int, int>> unit_slots(const MeshDocument& source) {
  std::vector<std::pair<int, int>> slots;
  for (size_t i = 0; i < source.units.size(); ++i) {
    if (source.gltf) {
      slots.emplace_back(source.units[i].gltf_mesh, source.units[i].gltf_primitive);
    } else {
      slots.emplace_back(static_cast<int>(i), 0);
    }
  }
  return slots;
}

json index_accessor(size_t count, size_t vertices) {
  return {{"componentType", vertices > 65535 ? kUnsignedInt : kUnsignedShort},
          {"count", count},
          {"type", "SCALAR"}};
}

// Draco reorders and may merge vertices: `decoded` is what the bitstream decodes to.
std::vector<DracoExtraAttribute> draco_extras(const std::vector<EncodedChannel>& channels) {
  std::vector<DracoExtraAttribute> extras;
  for (const EncodedChannel& c : channels) {
    DracoExtraAttribute e;
    if (c.name.starts_with("TEXCOORD_")) e.kind = DracoExtraAttribute::Kind::kTexcoord;
    if (c.name.starts_with("COLOR_")) e.kind = DracoExtraAttribute::Kind::kColor;
    const std::string type = c.accessor["type"].get<std::string>();
    e.components = type == "SCALAR" ? 1 : type[3] - '0';
    e.component_type = c.accessor["componentType"].get<uint32_t>();
    e.bytes = c.bytes;
    extras.push_back(e);
  }
  return extras;
}

GltfPrimitive encode_draco_primitive(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                     const std::vector<EncodedChannel>& channels, int position_bits,
                                     const std::string& unit_name, TriangleMesh& decoded) {
  GltfPrimitive prim;
  DracoEncoded enc = encode_draco(mesh, normals, position_bits, draco_extras(channels));
  DracoDecoded back = decode_draco(enc.bytes, "output " + unit_name);
  decoded = std::move(back.mesh);
  const size_t points = decoded.positions.size();
  const std::vector<float> xyz = to_floats(decoded.positions);
  prim.position = vec3_accessor(xyz, points, true);
  prim.normal = vec3_accessor(xyz, points, false);
  prim.indices = index_accessor(decoded.triangles.size() * 3, points);
  prim.is_draco = true;
  prim.draco = std::move(enc.bytes);
  prim.draco_position_id = enc.position_id;
  prim.draco_normal_id = enc.normal_id;
  for (size_t i = 0; i < channels.size(); ++i) {
    EncodedChannel c = channels[i];
    c.accessor["count"] = points;
    c.bytes.clear();
    c.draco_id = enc.extra_ids[i];
    prim.channels.push_back(std::move(c));
  }
  return prim;
}

// float32 positions and normals, uint16 indices while they fit. `decoded` holds the rounded
// positions; `max_shift` grows to the largest rounding move.
GltfPrimitive encode_plain_primitive(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                     TriangleMesh& decoded, double& max_shift) {
  GltfPrimitive prim;
  const std::vector<float> xyz = to_floats(mesh.positions);
  const std::vector<float> nxyz = to_floats(normals);
  prim.position = vec3_accessor(xyz, mesh.positions.size(), true);
  prim.position_bytes = std::string(as_bytes(xyz));
  prim.normal = vec3_accessor(nxyz, normals.size(), false);
  prim.normal_bytes = std::string(as_bytes(nxyz));
  prim.indices = index_accessor(mesh.triangles.size() * 3, mesh.positions.size());
  if (mesh.positions.size() <= 65535) {
    std::vector<uint16_t> ix;
    ix.reserve(mesh.triangles.size() * 3);
    for (const Triangle& t : mesh.triangles)
      for (uint32_t v : t) ix.push_back(static_cast<uint16_t>(v));
    prim.index_bytes = std::string(as_bytes(ix));
  } else {
    std::vector<uint32_t> ix;
    ix.reserve(mesh.triangles.size() * 3);
    for (const Triangle& t : mesh.triangles)
      for (uint32_t v : t) ix.push_back(v);
    prim.index_bytes = std::string(as_bytes(ix));
  }
  decoded.positions.resize(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    decoded.positions[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    max_shift = std::max(max_shift, (decoded.positions[i] - mesh.positions[i]).norm());
  }
  decoded.triangles = mesh.triangles;
  return prim;
}

bool has_attribute(const json& prim, const char* name) {
  return prim.contains("attributes") && prim["attributes"].contains(name);
}

// Skins and morph weights of meshes whose every primitive lost the attributes they need: a
// replaced primitive may lose JOINTS/WEIGHTS and targets (unreadable input), the others keep
// theirs.
bool carries(const GltfPrimitive& prim, const char* name) {
  return std::any_of(prim.channels.begin(), prim.channels.end(),
                     [&](const EncodedChannel& c) { return c.name == name; });
}

void find_lost_bindings(const json& doc, const std::vector<std::pair<int, int>>& slots,
                        GltfEncoding& encoding) {
  const size_t meshes = doc.contains("meshes") ? doc["meshes"].size() : 0;
  std::vector<char> lost_skin(meshes, 0), lost_targets(meshes, 0), joints_left(meshes, 0),
      targets_left(meshes, 0);
  std::vector<std::vector<char>> replaced(meshes);
  for (size_t u = 0; u < slots.size(); ++u) {
    const auto [m, p] = slots[u];
    const json& prim = doc["meshes"][m]["primitives"][p];
    if ((has_attribute(prim, "JOINTS_0") || has_attribute(prim, "WEIGHTS_0")) &&
        !carries(encoding.primitives[u], "JOINTS_0")) {
      lost_skin[m] = 1;
    }
    if (prim.contains("targets") && encoding.primitives[u].targets.empty()) lost_targets[m] = 1;
    replaced[m].resize(doc["meshes"][m]["primitives"].size(), 0);
    replaced[m][p] = 1;
  }
  // Every primitive of a mesh has as many targets (glTF 3.7.2.2): one that lost them takes them
  // from its replaced siblings too.
  for (size_t u = 0; u < slots.size(); ++u) {
    if (lost_targets[slots[u].first]) encoding.primitives[u].targets.clear();
  }
  for (size_t m = 0; m < meshes; ++m) {
    const json& prims = doc["meshes"][m]["primitives"];
    for (size_t p = 0; p < prims.size(); ++p) {
      if (p < replaced[m].size() && replaced[m][p]) continue;
      joints_left[m] |= has_attribute(prims[p], "JOINTS_0");
      targets_left[m] |= prims[p].contains("targets");
    }
  }
  encoding.drop_skin.assign(meshes, 0);
  encoding.drop_weights.assign(meshes, 0);
  for (size_t m = 0; m < meshes; ++m) {
    encoding.drop_skin[m] = lost_skin[m] && !joints_left[m];
    encoding.drop_weights[m] = lost_targets[m] && !targets_left[m];
  }
}

// The nodes that instance mesh `m`, in document order (nodes that are no objects hold no mesh).
template <class Json, class Fn>
void for_each_node_of_mesh(Json& doc, size_t m, Fn&& fn) {
  if (!doc.contains("nodes")) return;
  for (auto& node : doc["nodes"]) {
    if (node.contains("mesh") && node["mesh"] == m) fn(node);
  }
}

std::vector<std::string> lost_skin_warnings(const json& doc, const GltfEncoding& encoding) {
  std::vector<std::string> warnings;
  for (size_t m = 0; m < encoding.drop_skin.size(); ++m) {
    if (!encoding.drop_skin[m]) continue;
    for_each_node_of_mesh(doc, m, [&](const json& node) {
      if (!node.contains("skin")) return;
      const auto name = node.find("name");
      warnings.push_back(
          "node '" +
          (name != node.end() && name->is_string() ? name->get<std::string>() : std::string()) +
          "': skin removed, its mesh lost JOINTS/WEIGHTS in remeshing");
    });
  }
  return warnings;
}

void drop_lost_bindings(json& doc, const GltfEncoding& encoding) {
  for (size_t m = 0; m < encoding.drop_skin.size(); ++m) {
    const bool drop_skin = encoding.drop_skin[m], drop_weights = encoding.drop_weights[m];
    if (drop_weights) doc["meshes"][m].erase("weights");
    if (!drop_skin && !drop_weights) continue;
    for_each_node_of_mesh(doc, m, [&](json& node) {
      if (drop_skin) node.erase("skin");
      if (drop_weights) node.erase("weights");
    });
  }
}

// The views and accessors assembly adds; indices continue the document's own lists.
class Appended {
 public:
  Appended(size_t old_accessors, size_t old_views)
      : old_accessors_(old_accessors), old_views_(old_views) {}

  size_t view(std::string_view bytes, int target) {
    view_bytes.push_back(bytes);
    view_targets.push_back(target);
    return old_views_ + view_bytes.size() - 1;
  }
  size_t accessor(json a) {
    accessors.push_back(std::move(a));
    return old_accessors_ + accessors.size() - 1;
  }

  json accessors = json::array();
  std::vector<std::string_view> view_bytes;  // into the encoding, which outlives assembly
  std::vector<int> view_targets;

 private:
  size_t old_accessors_, old_views_;
};

// The primitive that replaces `old`: its material, extras and other extensions stay.
json replaced_primitive(const json& old, const GltfPrimitive& e, Appended& add) {
  json fresh = json::object();
  for (const char* keep : {"material", "extras", "extensions"}) {
    if (old.contains(keep)) fresh[keep] = old[keep];
  }
  if (fresh.contains("extensions")) {
    if (fresh["extensions"].is_object()) fresh["extensions"].erase(kDraco);
    if (!fresh["extensions"].is_object() || fresh["extensions"].empty()) fresh.erase("extensions");
  }
  if (e.is_draco) {
    fresh["attributes"] = {{"POSITION", add.accessor(e.position)},
                           {"NORMAL", add.accessor(e.normal)}};
    fresh["indices"] = add.accessor(e.indices);
    fresh["extensions"][kDraco] = {
        {"bufferView", add.view(e.draco, 0)},
        {"attributes", {{"POSITION", e.draco_position_id}, {"NORMAL", e.draco_normal_id}}}};
    for (const EncodedChannel& c : e.channels) {
      fresh["attributes"][c.name] = add.accessor(c.accessor);
      fresh["extensions"][kDraco]["attributes"][c.name] = c.draco_id;
    }
    return fresh;
  }
  json pos = e.position, nor = e.normal, idx = e.indices;
  pos["bufferView"] = add.view(e.position_bytes, kArrayBuffer);
  nor["bufferView"] = add.view(e.normal_bytes, kArrayBuffer);
  idx["bufferView"] = add.view(e.index_bytes, kElementArrayBuffer);
  fresh["attributes"] = {{"POSITION", add.accessor(std::move(pos))},
                         {"NORMAL", add.accessor(std::move(nor))}};
  fresh["indices"] = add.accessor(std::move(idx));
  for (const EncodedChannel& c : e.channels) {
    json a = c.accessor;
    a["bufferView"] = add.view(c.bytes, kArrayBuffer);
    fresh["attributes"][c.name] = add.accessor(std::move(a));
  }
  for (const std::vector<EncodedChannel>& target : e.targets) {
    json t = json::object();
    for (const EncodedChannel& c : target) {
      json a = c.accessor;
      a["bufferView"] = add.view(c.bytes, kArrayBuffer);
      t[c.name] = add.accessor(std::move(a));
    }
    fresh["targets"].push_back(std::move(t));
  }
  return fresh;
}

// Keeps the accessors and views still referenced, renumbered, and copies the surviving old
// views' bytes, then the new ones, into one buffer, which it returns.
std::string pack_buffer(json& doc, const MeshDocument& source, Appended& added) {
  compact(doc, "accessors", std::move(added.accessors), for_each_accessor_ref);
  json new_views = json::array();
  for (size_t i = 0; i < added.view_bytes.size(); ++i) new_views.push_back(json{{"__new", i}});
  compact(doc, "bufferViews", new_views, for_each_buffer_view_ref);
  BinaryBuilder bin;
  for (json& view : doc["bufferViews"]) {
    if (view.contains("__new")) {
      const size_t i = view["__new"].get<size_t>();
      view = bin.add(added.view_bytes[i], added.view_targets[i]);
      continue;
    }
    assert(source.gltf);
    const std::string& buffer = source.gltf->buffers.at(view["buffer"].get<size_t>());
    const size_t offset = view.value("byteOffset", size_t(0));
    const size_t length = view["byteLength"].get<size_t>();
    json copy = view;
    const json fresh_view = bin.add(std::string_view(buffer).substr(offset, length), 0);
    copy["buffer"] = 0;
    copy["byteOffset"] = fresh_view["byteOffset"];
    view = std::move(copy);
  }
  return bin.take();
}

// Buffers, extension lists, generator and report: the document's last touches.
void finish_document(json& doc, const std::string& data, bool any_draco, MeshFormat format,
                     std::string_view report_json) {
  if (data.empty()) {
    doc.erase("buffers");
  } else {
    json buffer = {{"byteLength", data.size()}};
    if (format == MeshFormat::kGltf) {
      buffer["uri"] = "data:application/octet-stream;base64," + base64(data);
    }
    doc["buffers"] = json::array({buffer});
  }
  for (const char* unused : {"accessors", "bufferViews"}) {
    if (doc[unused].empty()) doc.erase(unused);
  }

  bool draco_left = false;
  if (doc.contains("meshes")) {
    for (const json& mesh : doc["meshes"])
      for (const json& prim : mesh["primitives"])
        draco_left |= prim.contains("extensions") && prim["extensions"].contains(kDraco);
  }
  set_extension_listed(doc, "extensionsUsed", kDraco, any_draco || draco_left);
  set_extension_listed(doc, "extensionsRequired", kDraco, any_draco || draco_left);
  if (!needs_quantization(doc)) {
    set_extension_listed(doc, "extensionsUsed", kQuantization, false);
    set_extension_listed(doc, "extensionsRequired", kQuantization, false);
  }

  doc["asset"]["generator"] = "nonobtuse";
  if (!report_json.empty()) {
    json& extras = doc["asset"]["extras"];
    if (!extras.is_object()) extras = json::object();
    extras["nonobtuse_report"] = json::parse(report_json);
  }
}

// The extensions that assembly will drop from unit `u`'s primitive (see
// drop_dangling_attribute_extensions), named in warnings now: assembly has no place for them.
void warn_dropped_extensions(const json& doc, std::pair<int, int> slot, const GltfPrimitive& prim,
                             const std::string& unit_name, std::vector<std::string>& warnings) {
  json probe = doc["meshes"][slot.first]["primitives"][slot.second];
  probe["attributes"] = json::object();
  for (const EncodedChannel& c : prim.channels) probe["attributes"][c.name] = 0;
  for (const std::string& name : drop_dangling_attribute_extensions(doc, probe)) {
    warnings.push_back(unit_name + ": extension " + name +
                       " is dropped: the attributes it refers to were not carried over");
  }
}

}  // namespace

void encode_gltf(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                 const std::vector<VertexAttributes>& attributes, const WriteOptions& options,
                 GltfEncoding& encoding, EncodedOutput& out) {
  assert(outputs.size() == source.units.size());
  encoding.primitives.clear();
  encoding.primitives.reserve(outputs.size());
  bool any_draco = false;
  for (size_t u = 0; u < outputs.size(); ++u) {
    const bool has_attributes = u < attributes.size() && !attributes[u].empty();
    const std::vector<Vec3> smooth = vertex_normals(outputs[u]);
    const TriangleMesh mesh =
        has_attributes ? split_at_seams(outputs[u], attributes[u]) : TriangleMesh();
    const std::vector<Vec3> normals =
        has_attributes ? split_normals(attributes[u], smooth) : std::vector<Vec3>();
    const TriangleMesh& stored = has_attributes ? mesh : outputs[u];
    const std::vector<EncodedChannel> channels =
        has_attributes ? encode_channels(attributes[u]) : std::vector<EncodedChannel>();
    std::vector<std::vector<EncodedChannel>> targets =
        has_attributes ? encode_morph_targets(attributes[u])
                       : std::vector<std::vector<EncodedChannel>>();
    // Target accessors would have to follow the order Draco's edgebreaker decodes to, which
    // reorders and may merge vertices; plain accessors beside compressed data also go against the
    // extension's "only the Draco compressed data" when it is required. So a morphed primitive
    // stays plain.
    if (options.draco && !targets.empty()) {
      out.warnings.push_back(source.units[u].name +
                             ": written without Draco compression, to keep its morph targets");
    }
    TriangleMesh decoded;
    if (options.draco && targets.empty()) {
      encoding.primitives.push_back(
          encode_draco_primitive(stored, has_attributes ? normals : smooth, channels,
                                 options.draco_position_bits, source.units[u].name, decoded));
      any_draco = true;
    } else {
      encoding.primitives.push_back(encode_plain_primitive(
          stored, has_attributes ? normals : smooth, decoded, out.max_position_shift));
      encoding.primitives.back().channels = channels;
      encoding.primitives.back().targets = std::move(targets);
    }
    // A reader welds equal positions (float32 rounding or quantisation can merge vertices).
    out.unit_first_vertex.push_back(out.decoded.positions.size());
    append(out.decoded, weld_by_position(decoded));
  }
  // Quantisation moves positions by an amount the encoder does not report: unknown as a whole.
  if (any_draco) out.max_position_shift = -1;
  if (source.gltf) {
    const std::vector<std::pair<int, int>> slots = unit_slots(source);
    find_lost_bindings(source.gltf->json, slots, encoding);
    for (std::string& w : lost_skin_warnings(source.gltf->json, encoding))
      out.warnings.push_back(std::move(w));
    for (size_t u = 0; u < slots.size(); ++u) {
      warn_dropped_extensions(source.gltf->json, slots[u], encoding.primitives[u],
                              source.units[u].name, out.warnings);
    }
  }
}

std::string assemble_gltf(const MeshDocument& source, const GltfEncoding& encoding,
                          MeshFormat format, std::string_view report_json) {
  json doc = source.gltf ? source.gltf->json : fresh_document(source);
  if (!doc.contains("accessors") || !doc["accessors"].is_array()) doc["accessors"] = json::array();
  if (!doc.contains("bufferViews") || !doc["bufferViews"].is_array())
    doc["bufferViews"] = json::array();
  Appended added(doc["accessors"].size(), doc["bufferViews"].size());
  const std::vector<std::pair<int, int>> slots = unit_slots(source);
  bool any_draco = false;
  for (size_t u = 0; u < encoding.primitives.size(); ++u) {
    const auto [m, p] = slots[u];
    json& prim = doc["meshes"][m]["primitives"][p];
    prim = replaced_primitive(prim, encoding.primitives[u], added);
    drop_dangling_attribute_extensions(doc, prim);
    any_draco |= encoding.primitives[u].is_draco;
  }
  drop_lost_bindings(doc, encoding);
  if (source.gltf) {
    embed_external_images(doc, *source.gltf, format == MeshFormat::kGlb,
                          [&](std::string_view bytes) { return added.view(bytes, 0); });
  }
  const std::string data = pack_buffer(doc, source, added);
  finish_document(doc, data, any_draco, format, report_json);
  if (format == MeshFormat::kGltf) {
    std::string text = doc.dump(1);
    text.push_back('\n');
    return text;
  }
  return glb_container(doc.dump(), data);
}

}  // namespace nonobtuse
