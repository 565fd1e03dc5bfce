#include "io/gltf_scene.h"

#include "mesh/input_error.h"

#include <cmath>
#include <cstdint>

namespace nonobtuse {

using nlohmann::json;

namespace {

constexpr size_t kNoParent = SIZE_MAX;

[[noreturn]] void fail(InputErrorCode code, const std::string& message) {
  throw InputError(code, message);
}

std::string node_where(size_t i) {
  return "nodes[" + std::to_string(i) + "]";
}

// Whether `v` is an index below `count` (parsed JSON holds unsigned numbers, a document built in
// code signed ones).
bool is_index(const json& v, size_t count) {
  return v.is_number_integer() && v.get<int64_t>() >= 0 &&
         static_cast<uint64_t>(v.get<int64_t>()) < count;
}

// `count` finite numbers from `node[key]`, or false when the node has no such field.
bool numbers(const json& node, const char* key, size_t count, const std::string& where,
             const std::string& name, double* out) {
  auto it = node.find(key);
  if (it == node.end()) return false;
  if (!it->is_array() || it->size() != count) {
    fail(InputErrorCode::kMalformed, name + ": " + where + "." + key + " is not an array of " +
                                         std::to_string(count) + " numbers");
  }
  for (size_t k = 0; k < count; ++k) {
    const json& v = (*it)[k];
    if (!v.is_number()) {
      fail(InputErrorCode::kMalformed,
           name + ": " + where + "." + key + "[" + std::to_string(k) + "] is not a number");
    }
    out[k] = v.get<double>();
    if (!std::isfinite(out[k])) {
      fail(InputErrorCode::kNonFinite,
           name + ": " + where + "." + key + "[" + std::to_string(k) + "] is not finite");
    }
  }
  return true;
}

// The node's local transform: its column-major `matrix`, else T * R * S.
Eigen::Affine3d local_transform(const json& node, const std::string& where,
                                const std::string& name) {
  double m[16];
  if (numbers(node, "matrix", 16, where, name, m)) {
    Eigen::Matrix4d full = Eigen::Map<const Eigen::Matrix4d>(m);  // Eigen is column-major too
    Eigen::Affine3d a;
    a.matrix() = full;  // glTF requires the last row to be (0, 0, 0, 1)
    return a;
  }
  double t[3] = {0, 0, 0}, r[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
  numbers(node, "translation", 3, where, name, t);
  numbers(node, "rotation", 4, where, name, r);
  numbers(node, "scale", 3, where, name, s);
  Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);  // glTF stores (x, y, z, w)
  if (q.norm() > 0) q.normalize();               // exporters write float-rounded unit quaternions
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  a.translate(Eigen::Vector3d(t[0], t[1], t[2]));
  a.rotate(q);
  a.scale(Eigen::Vector3d(s[0], s[1], s[2]));
  return a;
}

// Each node's parent, after checking that the children lists make a forest.
std::vector<size_t> parents_of(const json& nodes, const std::string& name) {
  std::vector<size_t> parent(nodes.size(), kNoParent);
  for (size_t i = 0; i < nodes.size(); ++i) {
    auto children = nodes[i].find("children");
    if (children == nodes[i].end()) continue;
    if (!children->is_array())
      fail(InputErrorCode::kMalformed, name + ": " + node_where(i) + ".children is not an array");
    for (const json& c : *children) {
      if (!is_index(c, nodes.size())) {
        fail(InputErrorCode::kOutOfRange,
             name + ": " + node_where(i) + ".children holds " + c.dump() + ", no node index");
      }
      const size_t child = c.get<size_t>();
      if (parent[child] != kNoParent || child == i) {
        fail(InputErrorCode::kMalformed, name + ": " + node_where(child) +
                                             " has more than one parent (the node tree must be a "
                                             "forest)");
      }
      parent[child] = i;
    }
  }
  // With one parent each, a cycle is a chain that never reaches a root.
  std::vector<uint8_t> state(nodes.size(), 0);  // 0 unseen, 1 on the current chain, 2 rooted
  for (size_t i = 0; i < nodes.size(); ++i) {
    size_t n = i;
    while (n != kNoParent && state[n] == 0) state[n] = 1, n = parent[n];
    if (n != kNoParent && state[n] == 1)
      fail(InputErrorCode::kMalformed, name + ": " + node_where(n) + " is its own ancestor");
    for (n = i; n != kNoParent && state[n] == 1; n = parent[n]) state[n] = 2;
  }
  return parent;
}

std::vector<size_t> scene_roots(const json& doc, const std::vector<size_t>& parent,
                                const std::string& name) {
  std::vector<size_t> roots;
  auto scenes = doc.find("scenes");
  if (scenes == doc.end() || !scenes->is_array()) {
    for (size_t i = 0; i < parent.size(); ++i)
      if (parent[i] == kNoParent) roots.push_back(i);
    return roots;
  }
  for (size_t s = 0; s < scenes->size(); ++s) {
    const json& scene = (*scenes)[s];
    auto list = scene.is_object() ? scene.find("nodes") : scene.end();
    if (!scene.is_object() || list == scene.end()) continue;
    if (!list->is_array())
      fail(InputErrorCode::kMalformed,
           name + ": scenes[" + std::to_string(s) + "].nodes is not an array");
    for (const json& r : *list) {
      if (!is_index(r, parent.size())) {
        fail(InputErrorCode::kOutOfRange, name + ": scenes[" + std::to_string(s) +
                                              "].nodes holds " + r.dump() + ", no node index");
      }
      roots.push_back(r.get<size_t>());
    }
  }
  return roots;
}

}  // namespace

MeshInstances read_mesh_instances(const json& doc, const std::string& name) {
  MeshInstances out;
  auto meshes = doc.find("meshes");
  out.by_mesh.resize(meshes != doc.end() && meshes->is_array() ? meshes->size() : 0);
  auto nodes_it = doc.find("nodes");
  if (nodes_it == doc.end()) return out;
  if (!nodes_it->is_array()) fail(InputErrorCode::kMalformed, name + ": 'nodes' is not an array");
  const json& nodes = *nodes_it;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (!nodes[i].is_object())
      fail(InputErrorCode::kMalformed, name + ": " + node_where(i) + " is not an object");
  }
  const std::vector<size_t> parent = parents_of(nodes, name);
  // A scene may list a node another scene (or the same one) lists too: each node's world
  // matrix is the same wherever it is reached, so it counts once.
  std::vector<uint8_t> seen(nodes.size(), 0);
  std::vector<std::pair<size_t, Eigen::Affine3d>> stack;
  for (size_t root : scene_roots(doc, parent, name)) {
    if (parent[root] != kNoParent) {
      fail(InputErrorCode::kMalformed,
           name + ": a scene lists " + node_where(root) + ", which is not a root node");
    }
    stack.emplace_back(root, Eigen::Affine3d::Identity());
    while (!stack.empty()) {
      auto [n, above] = stack.back();
      stack.pop_back();
      if (seen[n]) continue;
      seen[n] = 1;
      const json& node = nodes[n];
      const Eigen::Affine3d world = above * local_transform(node, node_where(n), name);
      if (auto mesh = node.find("mesh"); mesh != node.end()) {
        if (!is_index(*mesh, out.by_mesh.size())) {
          fail(InputErrorCode::kOutOfRange,
               name + ": " + node_where(n) + ".mesh " + mesh->dump() + " does not exist");
        }
        if (!node.contains("skin")) out.by_mesh[mesh->get<size_t>()].push_back(world);
      }
      if (node.contains("extensions") && node["extensions"].is_object() &&
          node["extensions"].contains("EXT_mesh_gpu_instancing")) {
        out.warnings.push_back(node_where(n) +
                               " draws its mesh with EXT_mesh_gpu_instancing: the bound holds "
                               "in the node's space, not under each instance's own scale");
      }
      if (auto children = node.find("children"); children != node.end()) {
        for (auto c = children->rbegin(); c != children->rend(); ++c)
          stack.emplace_back(c->get<size_t>(), world);
      }
    }
  }
  return out;
}

}  // namespace nonobtuse
