// glTF writer. It rebuilds the document around the remeshed primitives: old
// accessors and buffer views that only the replaced geometry used are dropped,
// everything still referenced (images, animations, skins, point and line
// primitives) is copied into one new buffer and renumbered, so the output is
// self-contained and passes the Khronos validator.
#include "io/mesh_writer.h"

#include "io/draco_codec.h"
#include "io/gltf_source.h"
#include "io/obj_format.h"
#include "io/off_format.h"
#include "io/ply_format.h"
#include "io/stl_format.h"
#include "mesh/normals.h"
#include "mesh/weld.h"

#include <cassert>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr int kFloat = 5126;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr const char* kDraco = "KHR_draco_mesh_compression";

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

WriteResult write_gltf(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                       const WriteOptions& options) {
  WriteResult result;
  json doc;
  std::vector<std::pair<int, int>> slots;  // (mesh, primitive) of each unit
  if (source.gltf) {
    doc = source.gltf->json;
    for (const MeshUnit& u : source.units) slots.emplace_back(u.gltf_mesh, u.gltf_primitive);
  } else {
    doc = fresh_document(source);
    for (size_t i = 0; i < source.units.size(); ++i) slots.emplace_back(static_cast<int>(i), 0);
  }
  if (!doc.contains("accessors") || !doc["accessors"].is_array()) doc["accessors"] = json::array();
  if (!doc.contains("bufferViews") || !doc["bufferViews"].is_array())
    doc["bufferViews"] = json::array();
  const size_t old_accessors = doc["accessors"].size();
  const size_t old_views = doc["bufferViews"].size();

  json new_accessors = json::array();
  std::vector<std::string> new_view_bytes;  // data of the views this writer adds
  std::vector<int> new_view_targets;
  auto add_view = [&](std::string bytes, int target) {
    new_view_bytes.push_back(std::move(bytes));
    new_view_targets.push_back(target);
    return old_views + new_view_bytes.size() - 1;
  };
  auto add_accessor = [&](json a) {
    new_accessors.push_back(std::move(a));
    return old_accessors + new_accessors.size() - 1;
  };

  std::vector<char> mesh_lost_skin(doc["meshes"].size(), 0),
      mesh_lost_targets(doc["meshes"].size(), 0);
  bool any_draco = false;
  for (size_t u = 0; u < outputs.size(); ++u) {
    const TriangleMesh& mesh = outputs[u];
    const auto [m, p] = slots[u];
    json& prim = doc["meshes"][m]["primitives"][p];
    if (prim.contains("attributes") &&
        (prim["attributes"].contains("JOINTS_0") || prim["attributes"].contains("WEIGHTS_0"))) {
      mesh_lost_skin[m] = 1;
    }
    if (prim.contains("targets")) mesh_lost_targets[m] = 1;
    json fresh = json::object();
    for (const char* keep : {"material", "extras", "extensions"}) {
      if (prim.contains(keep)) fresh[keep] = prim[keep];
    }
    if (fresh.contains("extensions")) {
      fresh["extensions"].erase(kDraco);
      if (fresh["extensions"].empty()) fresh.erase("extensions");
    }
    const std::vector<Vec3> normals = vertex_normals(mesh);
    TriangleMesh decoded;
    if (options.draco) {
      const DracoEncoded enc = encode_draco(mesh, normals, options.draco_position_bits);
      DracoDecoded back = decode_draco(enc.bytes, "output " + source.units[u].name);
      decoded = std::move(back.mesh);
      const size_t points = decoded.positions.size();
      const std::vector<float> xyz = to_floats(decoded.positions);
      json pos = vec3_accessor(xyz, points, true);
      json nor = vec3_accessor(xyz, points, false);
      json idx = {{"componentType", points > 65535 ? kUnsignedInt : kUnsignedShort},
                  {"count", decoded.triangles.size() * 3},
                  {"type", "SCALAR"}};
      fresh["attributes"] = {{"POSITION", add_accessor(pos)}, {"NORMAL", add_accessor(nor)}};
      fresh["indices"] = add_accessor(idx);
      fresh["extensions"][kDraco] = {
          {"bufferView", add_view(enc.bytes, 0)},
          {"attributes", {{"POSITION", enc.position_id}, {"NORMAL", enc.normal_id}}}};
      any_draco = true;
      result.max_position_shift = -1;
    } else {
      const std::vector<float> xyz = to_floats(mesh.positions);
      const std::vector<float> nxyz = to_floats(normals);
      json pos = vec3_accessor(xyz, mesh.positions.size(), true);
      pos["bufferView"] = add_view(std::string(as_bytes(xyz)), kArrayBuffer);
      json nor = vec3_accessor(nxyz, normals.size(), false);
      nor["bufferView"] = add_view(std::string(as_bytes(nxyz)), kArrayBuffer);
      json idx = {{"count", mesh.triangles.size() * 3}, {"type", "SCALAR"}};
      if (mesh.positions.size() <= 65535) {
        std::vector<uint16_t> ix;
        ix.reserve(mesh.triangles.size() * 3);
        for (const Triangle& t : mesh.triangles)
          for (uint32_t v : t) ix.push_back(static_cast<uint16_t>(v));
        idx["componentType"] = kUnsignedShort;
        idx["bufferView"] = add_view(std::string(as_bytes(ix)), kElementArrayBuffer);
      } else {
        std::vector<uint32_t> ix;
        ix.reserve(mesh.triangles.size() * 3);
        for (const Triangle& t : mesh.triangles)
          for (uint32_t v : t) ix.push_back(v);
        idx["componentType"] = kUnsignedInt;
        idx["bufferView"] = add_view(std::string(as_bytes(ix)), kElementArrayBuffer);
      }
      fresh["attributes"] = {{"POSITION", add_accessor(pos)}, {"NORMAL", add_accessor(nor)}};
      fresh["indices"] = add_accessor(idx);
      decoded.positions.resize(mesh.positions.size());
      for (size_t i = 0; i < mesh.positions.size(); ++i) {
        decoded.positions[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        result.max_position_shift =
            std::max(result.max_position_shift, (decoded.positions[i] - mesh.positions[i]).norm());
      }
      decoded.triangles = mesh.triangles;
    }
    prim = std::move(fresh);
    // A reader welds equal positions (float32 rounding or quantisation can merge vertices).
    append(result.decoded, weld_by_position(decoded));
  }

  // Skins and morph weights of meshes whose every primitive lost the attributes they need.
  for (size_t m = 0; m < mesh_lost_skin.size(); ++m) {
    bool joints_left = false, targets_left = false;
    for (const json& prim : doc["meshes"][m]["primitives"]) {
      joints_left |= prim.contains("attributes") && prim["attributes"].contains("JOINTS_0");
      targets_left |= prim.contains("targets");
    }
    const bool drop_skin = mesh_lost_skin[m] && !joints_left;
    const bool drop_weights = mesh_lost_targets[m] && !targets_left;
    if (drop_weights) doc["meshes"][m].erase("weights");
    if ((drop_skin || drop_weights) && doc.contains("nodes")) {
      for (json& node : doc["nodes"]) {
        if (!node.contains("mesh") || node["mesh"] != m) continue;
        if (drop_skin && node.contains("skin")) {
          node.erase("skin");
          result.warnings.push_back("node '" + node.value("name", std::string()) +
                                    "': skin removed, its mesh lost JOINTS/WEIGHTS in remeshing");
        }
        if (drop_weights) node.erase("weights");
      }
    }
  }

  compact(doc, "accessors", new_accessors, for_each_accessor_ref);

  // Buffer views: copy the surviving old ones' bytes, then the new ones, into one buffer.
  json new_views = json::array();
  for (size_t i = 0; i < new_view_bytes.size(); ++i) new_views.push_back(json{{"__new", i}});
  compact(doc, "bufferViews", new_views, for_each_buffer_view_ref);
  BinaryBuilder bin;
  for (json& view : doc["bufferViews"]) {
    if (view.contains("__new")) {
      const size_t i = view["__new"].get<size_t>();
      view = bin.add(new_view_bytes[i], new_view_targets[i]);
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
  std::string data = bin.take();
  if (data.empty()) {
    doc.erase("buffers");
  } else {
    json buffer = {{"byteLength", data.size()}};
    if (options.format == MeshFormat::kGltf) {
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

  doc["asset"]["generator"] = "nonobtuse";
  if (!options.report_json.empty()) {
    json& extras = doc["asset"]["extras"];
    if (!extras.is_object()) extras = json::object();
    extras["nonobtuse_report"] = json::parse(options.report_json);
  }

  if (options.format == MeshFormat::kGltf) {
    result.bytes = doc.dump(1);
    result.bytes.push_back('\n');
  } else {
    result.bytes = glb_container(doc.dump(), data);
  }
  return result;
}

}  // namespace

WriteResult write_mesh(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                       const WriteOptions& options) {
  if (outputs.size() != source.units.size()) {
    throw std::invalid_argument("write_mesh: one output mesh per input unit is required");
  }
  if (options.draco && (options.draco_position_bits < 1 || options.draco_position_bits > 30)) {
    throw std::invalid_argument("Draco position quantisation must be 1..30 bits");
  }
  if (options.format == MeshFormat::kGlb || options.format == MeshFormat::kGltf) {
    return write_gltf(source, outputs, options);
  }
  WriteResult result;
  for (const TriangleMesh& mesh : outputs) append(result.decoded, mesh);
  if (source.gltf) {
    result.warnings.push_back(
        std::string("the ") + to_string(options.format) +
        " output keeps only the geometry: scenes, nodes, materials and extras of "
        "the glTF input are not written");
  }
  if (options.draco) result.warnings.push_back("--draco applies to glTF output only; ignored");
  switch (options.format) {
    case MeshFormat::kObj:
      result.bytes = write_obj(result.decoded);
      break;
    case MeshFormat::kPly:
      result.bytes = write_ply(result.decoded);
      break;
    case MeshFormat::kOff:
      result.bytes = write_off(result.decoded);
      break;
    case MeshFormat::kStl:
      result.bytes = write_stl(result.decoded);
      for (Vec3& p : result.decoded.positions) {
        // Through a volatile: g++ 12.2's SLP vectorizer folds a plain (double)(float) round
        // trip of adjacent coordinates into a no-op (-O2 and up), leaving p unrounded.
        for (int c = 0; c < 3; ++c) {
          volatile float f = static_cast<float>(p[c]);
          p[c] = f;
        }
      }
      break;
    default:
      throw std::invalid_argument("write_mesh: cannot write this format");
  }
  return result;
}

}  // namespace nonobtuse
