#include "gltf_fixtures.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <system_error>
#include <unordered_map>

namespace nonobtuse::test {

namespace fs = std::filesystem;
using nlohmann::json;

std::map<std::string, ValidatorReport> run_validator(const std::vector<std::string>& files) {
  std::string command = "node '" + std::string(NONOBTUSE_TEST_TOOLS) + "/validate_gltf.mjs'";
  for (const std::string& f : files) command += " '" + f + "'";
  command += " 2>&1";
  std::map<std::string, ValidatorReport> reports;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return reports;
  }
  std::string output;
  char chunk[4096];
  while (size_t n = fread(chunk, 1, sizeof chunk, pipe)) output.append(chunk, n);
  pclose(pipe);
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("file")) continue;
    ValidatorReport r;
    r.errors = j.value("errors", -1);
    r.warnings = j.value("warnings", -1);
    r.messages = j.value("messages", json::array()).dump();
    reports[j["file"].get<std::string>()] = r;
  }
  EXPECT_EQ(reports.size(), files.size()) << "validator output:\n" << output;
  return reports;
}

void expect_valid(const std::map<std::string, ValidatorReport>& reports, const std::string& file) {
  auto it = reports.find(file);
  ASSERT_NE(it, reports.end()) << "no validator report for " << file;
  EXPECT_EQ(it->second.errors, 0) << file << ": " << it->second.messages;
}

std::string model_test_name(const testing::TestParamInfo<const char*>& info) {
  std::string name = info.param;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

TempDir::TempDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  std::replace(name.begin(), name.end(), '/', '_');
  // The process id too: two builds' suites (Release and ASan) run side by side
  // would otherwise share, and remove, each other's directory.
  path_ = fs::path(testing::TempDir()) / ("nonobtuse_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

GlbParts split_glb(const std::string& bytes) {
  GlbParts parts;
  uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  parts.doc = json::parse(bytes.substr(20, json_length));
  const size_t bin_at = 20 + json_length;
  if (bin_at + 8 <= bytes.size()) {
    uint32_t bin_length = 0;
    std::memcpy(&bin_length, bytes.data() + bin_at, 4);
    parts.bin = bytes.substr(bin_at + 8, bin_length);
  }
  return parts;
}

GlbParts split_glb_checked(const std::string& bytes) {
  uint32_t header[5];
  std::memcpy(header, bytes.data(), 20);
  EXPECT_EQ(header[0], 0x46546C67u);
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], bytes.size());
  EXPECT_EQ(header[4], 0x4E4F534Au);
  const size_t bin_at = 20 + header[3];
  if (bin_at + 8 <= bytes.size()) {
    uint32_t bin_header[2];
    std::memcpy(bin_header, bytes.data() + bin_at, 8);
    EXPECT_EQ(bin_header[1], 0x004E4942u);
  }
  return split_glb(bytes);
}

WriteOptions write_options(MeshFormat format, bool draco, int bits) {
  WriteOptions options;
  options.format = format;
  options.draco = draco;
  options.draco_position_bits = bits;
  return options;
}

std::string make_glb(const std::string& json_text, std::string bin) {
  std::string text = json_text;
  while (text.size() % 4 != 0) text.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out;
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(static_cast<uint32_t>(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  u32(static_cast<uint32_t>(text.size()));
  u32(0x4E4F534A);
  out += text;
  if (!bin.empty()) {
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942);
    out += bin;
  }
  return out;
}

std::string make_glb(const json& doc, std::string bin) {
  return make_glb(doc.dump(), std::move(bin));
}

double float_rounded(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

Vec3 rounded_to_float(const Vec3& p) {
  return Vec3(float_rounded(p[0]), float_rounded(p[1]), float_rounded(p[2]));
}

Triangle canonical(Triangle t) {
  while (t[0] != std::min({t[0], t[1], t[2]})) t = {t[1], t[2], t[0]};
  return t;
}

std::vector<Triangle> canonical_sorted(std::vector<Triangle> tris) {
  for (Triangle& t : tris) t = canonical(t);
  std::sort(tris.begin(), tris.end());
  return tris;
}

std::vector<uint32_t> match_points(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                                   double tol, double* max_err) {
  const double cell = 2 * tol;
  struct CellHash {
    size_t operator()(const std::array<int64_t, 3>& c) const {
      return static_cast<size_t>(c[0] * 73856093 ^ c[1] * 19349663 ^ c[2] * 83492791);
    }
  };
  auto cell_of = [&](const Vec3& p) {
    return std::array<int64_t, 3>{static_cast<int64_t>(std::floor(p[0] / cell)),
                                  static_cast<int64_t>(std::floor(p[1] / cell)),
                                  static_cast<int64_t>(std::floor(p[2] / cell))};
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<uint32_t>, CellHash> grid;
  for (size_t i = 0; i < to.size(); ++i) grid[cell_of(to[i])].push_back(static_cast<uint32_t>(i));
  std::vector<uint32_t> match(from.size(), UINT32_MAX);
  *max_err = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const std::array<int64_t, 3> c = cell_of(from[i]);
    double best = INFINITY;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (uint32_t j : it->second) {
            const Vec3 d = from[i] - to[j];
            const double cheb = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
            if (cheb <= tol && d.sqrnorm() < best) {
              best = d.sqrnorm();
              match[i] = j;
            }
          }
        }
      }
    }
    if (match[i] != UINT32_MAX) {
      const Vec3 d = from[i] - to[match[i]];
      *max_err = std::max({*max_err, std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
    }
  }
  return match;
}

TriangleMesh referenced_float_copy(const TriangleMesh& mesh) {
  std::vector<uint32_t> remap(mesh.positions.size(), UINT32_MAX);
  TriangleMesh out;
  for (const Triangle& t : mesh.triangles) {
    Triangle r;
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] == UINT32_MAX) {
        remap[t[k]] = static_cast<uint32_t>(out.positions.size());
        out.positions.push_back(rounded_to_float(mesh.positions[t[k]]));
      }
      r[k] = remap[t[k]];
    }
    out.triangles.push_back(r);
  }
  return out;
}

double half_step(const TriangleMesh& mesh, int bits) {
  Vec3 lo = mesh.positions[0], hi = lo;
  for (const Vec3& p : mesh.positions) {
    lo.minimize(p);
    hi.maximize(p);
  }
  const Vec3 extent = hi - lo;
  const double range = std::max({extent[0], extent[1], extent[2]});
  const double magnitude = std::max(lo.l8_norm(), hi.l8_norm());
  return range / ((1 << bits) - 1) / 2 + 2 * magnitude * std::ldexp(1.0, -24);
}

void expect_quantised_copy(const TriangleMesh& decoded, const TriangleMesh& reference, int bits) {
  const TriangleMesh ref = referenced_float_copy(reference);
  ASSERT_EQ(decoded.triangles.size(), ref.triangles.size());
  ASSERT_EQ(decoded.positions.size(), ref.positions.size());
  const double tol = half_step(ref, bits);
  double max_err = 0;
  const std::vector<uint32_t> match = match_points(decoded.positions, ref.positions, tol, &max_err);
  size_t unmatched = 0;
  for (size_t i = 0; i < match.size(); ++i) {
    if (match[i] == UINT32_MAX && unmatched++ < 5) {
      ADD_FAILURE() << "decoded vertex " << i << " " << decoded.positions[i]
                    << " is farther than half a step (" << tol << ") from every input vertex";
    }
  }
  ASSERT_EQ(unmatched, 0u) << "decoded vertices farther than half a step (" << tol
                           << ") from every input vertex";
  EXPECT_LE(max_err, tol);
  std::vector<uint32_t> sorted = match;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
      << "two decoded vertices matched the same input vertex";
  std::vector<Triangle> mapped;
  for (const Triangle& t : decoded.triangles)
    mapped.push_back({match[t[0]], match[t[1]], match[t[2]]});
  EXPECT_EQ(canonical_sorted(mapped), canonical_sorted(ref.triangles))
      << "the decoded triangles are not the input's (or their winding changed)";
}

namespace {

size_t count_of(const json& doc, const char* list) {
  return doc.contains(list) && doc[list].is_array() ? doc[list].size() : 0;
}

void expect_index(const json& doc, const json& ref, const char* list, const std::string& where) {
  EXPECT_TRUE(ref.is_number_unsigned() && ref.get<size_t>() < count_of(doc, list))
      << where << " = " << ref.dump() << " does not resolve in " << list;
}

// Every "index" of a textureInfo anywhere under `j` (materials and their extensions).
void expect_texture_infos(const json& doc, const json& j, const std::string& where) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == "index" && j.contains("texCoord"))
        expect_index(doc, v, "textures", where + ".index");
      if (k.ends_with("Texture") && v.is_object() && v.contains("index")) {
        expect_index(doc, v["index"], "textures", where + "." + k);
      }
      expect_texture_infos(doc, v, where + "." + k);
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) expect_texture_infos(doc, j[i], where);
  }
}

}  // namespace

void expect_no_dangling_index(const json& doc, bool is_glb) {
  for (const json& a : doc.value("accessors", json::array())) {
    if (a.contains("bufferView")) expect_index(doc, a["bufferView"], "bufferViews", "accessor");
  }
  for (const json& v : doc.value("bufferViews", json::array()))
    expect_index(doc, v["buffer"], "buffers", "bufferView.buffer");
  for (const json& m : doc.value("meshes", json::array())) {
    for (const json& p : m["primitives"]) {
      for (const auto& [name, ref] : p["attributes"].items())
        expect_index(doc, ref, "accessors", "attribute " + name);
      if (p.contains("indices")) expect_index(doc, p["indices"], "accessors", "indices");
      if (p.contains("material")) expect_index(doc, p["material"], "materials", "material");
      for (const json& t : p.value("targets", json::array()))
        for (const auto& [name, ref] : t.items()) expect_index(doc, ref, "accessors", "target");
      if (p.contains("extensions") && p["extensions"].contains("KHR_draco_mesh_compression"))
        expect_index(doc, p["extensions"]["KHR_draco_mesh_compression"]["bufferView"],
                     "bufferViews", "draco");
    }
  }
  for (const json& t : doc.value("textures", json::array())) {
    if (t.contains("source")) expect_index(doc, t["source"], "images", "texture.source");
    if (t.contains("sampler")) expect_index(doc, t["sampler"], "samplers", "texture.sampler");
  }
  for (const json& img : doc.value("images", json::array())) {
    if (img.contains("bufferView")) expect_index(doc, img["bufferView"], "bufferViews", "image");
    if (img.contains("uri")) {
      const std::string uri = img["uri"].get<std::string>();
      EXPECT_EQ(uri.rfind("data:", 0), 0u) << "image uri '" << uri << "' is relative";
    }
    EXPECT_TRUE(img.contains("uri") || img.contains("bufferView"));
  }
  expect_texture_infos(doc, doc.value("materials", json::array()), "materials");
  for (const json& n : doc.value("nodes", json::array())) {
    if (n.contains("mesh")) expect_index(doc, n["mesh"], "meshes", "node.mesh");
    if (n.contains("skin")) expect_index(doc, n["skin"], "skins", "node.skin");
    if (n.contains("camera")) expect_index(doc, n["camera"], "cameras", "node.camera");
    for (const json& c : n.value("children", json::array())) expect_index(doc, c, "nodes", "child");
  }
  for (const json& s : doc.value("skins", json::array())) {
    for (const json& j : s["joints"]) expect_index(doc, j, "nodes", "skin.joints");
    if (s.contains("inverseBindMatrices"))
      expect_index(doc, s["inverseBindMatrices"], "accessors", "skin.inverseBindMatrices");
    if (s.contains("skeleton")) expect_index(doc, s["skeleton"], "nodes", "skin.skeleton");
  }
  for (const json& a : doc.value("animations", json::array())) {
    for (const json& s : a["samplers"]) {
      expect_index(doc, s["input"], "accessors", "animation sampler input");
      expect_index(doc, s["output"], "accessors", "animation sampler output");
    }
    for (const json& c : a["channels"]) {
      if (c["target"].contains("node")) expect_index(doc, c["target"]["node"], "nodes", "target");
      EXPECT_TRUE(c["sampler"].get<size_t>() < a["samplers"].size());
    }
  }
  for (const json& s : doc.value("scenes", json::array()))
    for (const json& n : s.value("nodes", json::array())) expect_index(doc, n, "nodes", "scene");
  if (doc.contains("scene")) expect_index(doc, doc["scene"], "scenes", "scene");
  for (const json& b : doc.value("buffers", json::array())) {
    if (is_glb) continue;
    EXPECT_EQ(b.value("uri", std::string()).rfind("data:", 0), 0u);
  }
}

MorphedSphere morphed_sphere(int levels) {
  MorphedSphere s;
  s.mesh = icosphere(levels);
  const size_t n = s.mesh.positions.size();
  std::vector<uint32_t> upper;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = rounded_to_float(s.mesh.positions[i]);
    s.mesh.positions[i] = p;
    s.inflate.push_back(rounded_to_float(p * 0.1));
    s.inflate_normal.push_back(rounded_to_float(Vec3(0.1 * p[2], 0, -0.1 * p[0])));
    s.lift.push_back(p[2] > 0 ? rounded_to_float(Vec3(0, 0, 0.3 * p[2])) : Vec3(0, 0, 0));
    if (p[2] > 0) upper.push_back(static_cast<uint32_t>(i));
  }
  std::string bin;
  json views = json::array();
  auto add_view = [&](const std::string& bytes, bool vertices) {
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
    if (vertices) v["target"] = 34962;
    bin += bytes;
    views.push_back(v);
    return views.size() - 1;
  };
  auto vec3_bytes = [](const std::vector<Vec3>& v) {
    std::string bytes;
    for (const Vec3& p : v)
      for (int k = 0; k < 3; ++k) append_values<float>(bytes, {static_cast<float>(p[k])});
    return bytes;
  };
  auto bounds = [](const std::vector<Vec3>& v, json& accessor) {
    Vec3 lo = v[0], hi = v[0];
    for (const Vec3& p : v) {
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    accessor["min"] = {static_cast<float>(lo[0]), static_cast<float>(lo[1]),
                       static_cast<float>(lo[2])};
    accessor["max"] = {static_cast<float>(hi[0]), static_cast<float>(hi[1]),
                       static_cast<float>(hi[2])};
  };
  auto vec3_accessor = [&](const std::vector<Vec3>& v, bool with_bounds) {
    json a = {{"bufferView", add_view(vec3_bytes(v), true)},
              {"componentType", 5126},
              {"count", v.size()},
              {"type", "VEC3"}};
    if (with_bounds) bounds(v, a);
    return a;
  };
  json accessors = json::array();
  accessors.push_back(vec3_accessor(s.mesh.positions, true));
  accessors.push_back(vec3_accessor(s.mesh.positions, false));  // unit sphere: normal = position
  accessors.push_back(vec3_accessor(s.inflate, true));
  accessors.push_back(vec3_accessor(s.inflate_normal, false));
  std::string upper_indices, upper_values;
  for (uint32_t i : upper) {
    append_values<uint32_t>(upper_indices, {i});
    for (int k = 0; k < 3; ++k)
      append_values<float>(upper_values, {static_cast<float>(s.lift[i][k])});
  }
  json lift = {
      {"componentType", 5126},
      {"count", n},
      {"type", "VEC3"},
      {"sparse",
       {{"count", upper.size()},
        {"indices", {{"bufferView", add_view(upper_indices, false)}, {"componentType", 5125}}},
        {"values", {{"bufferView", add_view(upper_values, false)}}}}}};
  bounds(s.lift, lift);
  accessors.push_back(lift);
  std::string index_bytes;
  for (const Triangle& t : s.mesh.triangles)
    append_values<uint16_t>(index_bytes, {static_cast<uint16_t>(t[0]), static_cast<uint16_t>(t[1]),
                                          static_cast<uint16_t>(t[2])});
  json indices = {{"bufferView", add_view(index_bytes, false)},
                  {"componentType", 5123},
                  {"count", 3 * s.mesh.triangles.size()},
                  {"type", "SCALAR"}};
  views.back()["target"] = 34963;
  accessors.push_back(indices);
  const json doc = {{"asset", {{"version", "2.0"}}},
                    {"scene", 0},
                    {"scenes", {{{"nodes", {0}}}}},
                    {"nodes", {{{"mesh", 0}, {"weights", {0.5, 0.75}}}}},
                    {"meshes",
                     {{{"primitives",
                        {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                          {"indices", 5},
                          {"targets", {{{"POSITION", 2}, {"NORMAL", 3}}, {{"POSITION", 4}}}}}}},
                       {"weights", {0.25, 0.5}},
                       {"extras", {{"targetNames", {"inflate", "lift"}}}}}}},
                    {"accessors", accessors},
                    {"bufferViews", views},
                    {"buffers", {{{"byteLength", bin.size()}}}}};
  s.glb = make_glb(doc, bin);
  return s;
}

}  // namespace nonobtuse::test
