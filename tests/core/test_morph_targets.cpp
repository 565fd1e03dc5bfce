// Morph targets through remeshing (issue 16, item 1): a primitive's POSITION and NORMAL deltas are
// read beside its attributes (sparse ones too), interpolated onto the output like them and written
// back as `targets`, with mesh.weights, targetNames and node weights as they were. Checked on a
// hand-made morphed sphere (gltf_fixtures.h), reading the output's bytes directly.
#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "pipeline/remesh_job.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <tuple>

namespace nonobtuse {
namespace {

using nlohmann::json;

// The float32 VEC3 elements of a tightly packed accessor of our writer's output.
std::vector<Vec3> read_vec3(const test::GlbParts& glb, size_t accessor) {
  const json& a = glb.doc["accessors"][accessor];
  EXPECT_EQ(a["componentType"], 5126);
  EXPECT_EQ(a["type"], "VEC3");
  const json& view = glb.doc["bufferViews"][a["bufferView"].get<size_t>()];
  const size_t offset = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  std::vector<Vec3> out(a["count"].get<size_t>());
  for (size_t i = 0; i < out.size(); ++i) {
    float xyz[3];
    std::memcpy(xyz, glb.bin.data() + offset + 12 * i, 12);
    out[i] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  return out;
}

JobResult remesh(const std::string& glb, RemeshMethod method, bool draco = false) {
  JobOptions options;
  options.remesh.method = method;
  // Far from the input's 320 faces, so that the local method does remesh the sphere (an input
  // already inside the bound at its own size comes back as is).
  if (method != RemeshMethod::kNone) options.remesh.target_faces = 2000;
  options.write.draco = draco;
  options.measure_distance = false;
  return run_remesh_job([&] { return read_mesh_bytes(glb, "morphed.glb", MeshFormat::kGlb); },
                        options);
}

bool any_warning_with(const RunReport& report, const std::string& word) {
  return std::any_of(report.warnings.begin(), report.warnings.end(),
                     [&](const std::string& w) { return w.find(word) != std::string::npos; });
}

// The input's deltas (`inflate`, `inflate_normal`, `lift`) at every output vertex.
struct OutputDeltas {
  std::vector<Vec3> positions, inflate, inflate_normal, lift;
};

OutputDeltas output_deltas(const test::GlbParts& out) {
  const json& prim = out.doc["meshes"][0]["primitives"][0];
  OutputDeltas d;
  d.positions = read_vec3(out, prim["attributes"]["POSITION"].get<size_t>());
  d.inflate = read_vec3(out, prim["targets"][0]["POSITION"].get<size_t>());
  d.inflate_normal = read_vec3(out, prim["targets"][0]["NORMAL"].get<size_t>());
  d.lift = read_vec3(out, prim["targets"][1]["POSITION"].get<size_t>());
  return d;
}

void expect_morph_bindings_kept(const json& doc) {
  EXPECT_EQ(doc["meshes"][0]["weights"], json({0.25, 0.5}));
  EXPECT_EQ(doc["meshes"][0]["extras"]["targetNames"], json({"inflate", "lift"}));
  EXPECT_EQ(doc["nodes"][0]["weights"], json({0.5, 0.75}));
}

TEST(MorphTargets, ReadBesideTheAttributesSparseIncluded) {
  const test::MorphedSphere s = test::morphed_sphere(2);
  const MeshDocument doc = read_mesh_bytes(s.glb, "morphed.glb", MeshFormat::kGlb);
  ASSERT_EQ(doc.units.size(), 1u);
  EXPECT_TRUE(std::none_of(doc.warnings.begin(), doc.warnings.end(), [](const std::string& w) {
    return w.find("target") != std::string::npos;
  }));
  const VertexAttributes& a = doc.units[0].vertex_attributes;
  // Three delta channels besides NORMAL; the sphere has no seam, so one attribute vertex per
  // position.
  EXPECT_EQ(a.channels.size(), 4u);
  EXPECT_EQ(a.size(), s.mesh.positions.size());
}

TEST(MorphTargets, MethodNoneKeepsTheDeltasExactly) {
  const test::MorphedSphere s = test::morphed_sphere(2);
  const JobResult r = remesh(s.glb, RemeshMethod::kNone);
  EXPECT_FALSE(any_warning_with(r.report, "target")) << r.report.warnings.front();
  const test::GlbParts out = test::split_glb(r.bytes);
  const json& prim = out.doc["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim.contains("targets"));
  ASSERT_EQ(prim["targets"].size(), 2u);
  EXPECT_TRUE(prim["targets"][0].contains("POSITION"));
  EXPECT_TRUE(prim["targets"][0].contains("NORMAL"));
  EXPECT_TRUE(prim["targets"][1].contains("POSITION"));
  EXPECT_FALSE(prim["targets"][1].contains("NORMAL"));  // the input's target 1 had none
  expect_morph_bindings_kept(out.doc);

  const OutputDeltas d = output_deltas(out);
  ASSERT_EQ(d.positions.size(), s.mesh.positions.size());
  std::map<std::tuple<double, double, double>, size_t> input_vertex;
  for (size_t i = 0; i < s.mesh.positions.size(); ++i) {
    const Vec3& p = s.mesh.positions[i];
    input_vertex[{p[0], p[1], p[2]}] = i;
  }
  for (size_t v = 0; v < d.positions.size(); ++v) {
    const Vec3& p = d.positions[v];
    const auto it = input_vertex.find({p[0], p[1], p[2]});
    ASSERT_NE(it, input_vertex.end()) << "output vertex " << v << " is no input vertex";
    EXPECT_EQ(d.inflate[v], s.inflate[it->second]) << v;
    EXPECT_EQ(d.inflate_normal[v], s.inflate_normal[it->second]) << v;
    EXPECT_EQ(d.lift[v], s.lift[it->second]) << v;
  }
}

// The largest difference, over the output vertices, between a delta and the input's delta
// interpolated at the vertex's closest input point, relative to the largest input delta.
double relative_error(const OutputDeltas& d, const std::vector<Vec3> OutputDeltas::*which,
                      const test::MorphedSphere& s, const std::vector<Vec3>& input) {
  const AabbTree tree(s.mesh);
  double largest = 0, worst = 0;
  for (const Vec3& x : input) largest = std::max(largest, x.norm());
  for (size_t v = 0; v < d.positions.size(); ++v) {
    const ClosestPoint cp = tree.closest_point(d.positions[v]);
    const Triangle& t = s.mesh.triangles[cp.triangle];
    Vec3 expected(0, 0, 0);
    for (int k = 0; k < 3; ++k) expected += input[t[k]] * cp.barycentric[k];
    worst = std::max(worst, ((d.*which)[v] - expected).norm());
  }
  return worst / largest;
}

TEST(MorphTargets, DefaultMethodInterpolatesTheDeltas) {
  const test::MorphedSphere s = test::morphed_sphere(2);
  const JobResult r = remesh(s.glb, RemeshMethod::kLocal);
  EXPECT_FALSE(any_warning_with(r.report, "target"));
  const test::GlbParts out = test::split_glb(r.bytes);
  const json& prim = out.doc["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim.contains("targets"));
  ASSERT_EQ(prim["targets"].size(), 2u);
  expect_morph_bindings_kept(out.doc);
  const OutputDeltas d = output_deltas(out);
  EXPECT_GT(d.positions.size(), 2 * s.mesh.positions.size());  // really remeshed
  ASSERT_EQ(d.inflate.size(), d.positions.size());
  ASSERT_EQ(d.lift.size(), d.positions.size());
  const double inflate = relative_error(d, &OutputDeltas::inflate, s, s.inflate);
  const double normal = relative_error(d, &OutputDeltas::inflate_normal, s, s.inflate_normal);
  const double lift = relative_error(d, &OutputDeltas::lift, s, s.lift);
  const auto g = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", x);
    return std::string(text);
  };
  RecordProperty("inflate_relative_error", g(inflate));
  RecordProperty("normal_relative_error", g(normal));
  RecordProperty("lift_relative_error", g(lift));
  EXPECT_LT(inflate, 1e-4);
  EXPECT_LT(normal, 1e-4);
  EXPECT_LT(lift, 1e-4);
  // The deltas are not renormalised: inflating stays 0.1 along the (unit) normal, up to the
  // chord's shortening between input vertices.
  for (const Vec3& x : d.inflate) EXPECT_NEAR(x.norm(), 0.1, 0.005);
}

TEST(MorphTargets, TangentDeltasAreDroppedWithAWarningAndTheTargetCountKept) {
  const test::MorphedSphere s = test::morphed_sphere(1);
  test::GlbParts in = test::split_glb(s.glb);
  // Target 1 gets TANGENT deltas (any VEC3 accessor of the right count will do).
  in.doc["meshes"][0]["primitives"][0]["targets"][1]["TANGENT"] = 3;
  const JobResult r = remesh(test::make_glb(in.doc, in.bin), RemeshMethod::kNone);
  EXPECT_TRUE(any_warning_with(r.report, "TANGENT deltas are dropped"));
  const json doc = test::split_glb(r.bytes).doc;
  const json& prim = doc["meshes"][0]["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), 2u);
  EXPECT_FALSE(prim["targets"][1].contains("TANGENT"));
}

// KHR_mesh_quantization lets deltas be normalized integers: they read as their normalized values
// and come back as float32.
TEST(MorphTargets, QuantizedDeltasReadAsTheirNormalizedValues) {
  const test::MorphedSphere s = test::morphed_sphere(1);
  test::GlbParts in = test::split_glb(s.glb);
  json& doc = in.doc;
  std::vector<Vec3> expected;
  std::string shorts;
  for (const Vec3& d : s.inflate) {
    Vec3 e;
    for (int k = 0; k < 3; ++k) {
      const auto q = static_cast<int16_t>(std::lround(d[k] * 32767));
      test::append_values<int16_t>(shorts, {q});
      e[k] = test::float_rounded(q / 32767.0);
    }
    test::append_values<int16_t>(shorts, {0});  // vertex elements are 4-byte aligned
    expected.push_back(e);
  }
  while (in.bin.size() % 4 != 0) in.bin.push_back('\0');
  doc["bufferViews"].push_back({{"buffer", 0},
                                {"byteOffset", in.bin.size()},
                                {"byteLength", shorts.size()},
                                {"byteStride", 8},
                                {"target", 34962}});
  in.bin += shorts;
  doc["buffers"][0]["byteLength"] = in.bin.size();
  json& target = doc["accessors"][2];
  target["bufferView"] = doc["bufferViews"].size() - 1;
  target["componentType"] = 5122;
  target["normalized"] = true;
  Vec3 lo = expected[0], hi = expected[0];
  for (const Vec3& e : expected) lo.minimize(e), hi.maximize(e);
  target["min"] = {lo[0], lo[1], lo[2]};
  target["max"] = {hi[0], hi[1], hi[2]};
  doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  const JobResult r = remesh(test::make_glb(doc, in.bin), RemeshMethod::kNone);
  const test::GlbParts out = test::split_glb(r.bytes);
  EXPECT_FALSE(out.doc.contains("extensionsRequired"));  // nothing quantized is left
  const OutputDeltas d = output_deltas(out);
  ASSERT_EQ(d.positions.size(), s.mesh.positions.size());
  for (size_t v = 0; v < d.positions.size(); ++v) {
    size_t i = 0;
    while (i < s.mesh.positions.size() && s.mesh.positions[i] != d.positions[v]) ++i;
    ASSERT_LT(i, s.mesh.positions.size());
    EXPECT_EQ(d.inflate[v], expected[i]) << v;
  }
}

// glTF wants one target count for all primitives of a mesh: when one primitive's targets cannot
// be read, its sibling's go too, and so do the weights, which would count targets no longer
// there.
TEST(MorphTargets, AMeshKeepsOneTargetCountAcrossItsPrimitives) {
  const test::MorphedSphere s = test::morphed_sphere(1);
  test::GlbParts in = test::split_glb(s.glb);
  json& prims = in.doc["meshes"][0]["primitives"];
  prims.push_back(prims[0]);
  prims[1]["targets"][1]["POSITION"] = 5;  // the indices: no VEC3 per vertex
  const JobResult r = remesh(test::make_glb(in.doc, in.bin), RemeshMethod::kNone);
  EXPECT_TRUE(any_warning_with(r.report, "morph targets are dropped"));
  const json doc = test::split_glb(r.bytes).doc;
  for (const json& prim : doc["meshes"][0]["primitives"]) EXPECT_FALSE(prim.contains("targets"));
  EXPECT_FALSE(doc["meshes"][0].contains("weights"));
  EXPECT_FALSE(doc["nodes"][0].contains("weights"));
  test::expect_no_dangling_index(doc, true);
}

TEST(MorphTargets, DracoOutputLeavesTheMorphedPrimitivePlain) {
  const test::MorphedSphere s = test::morphed_sphere(2);
  const JobResult r = remesh(s.glb, RemeshMethod::kLocal, true);
  EXPECT_TRUE(any_warning_with(r.report, "without Draco compression, to keep its morph targets"));
  const test::GlbParts out = test::split_glb(r.bytes);
  const json& prim = out.doc["meshes"][0]["primitives"][0];
  EXPECT_FALSE(prim.contains("extensions") &&
               prim["extensions"].contains("KHR_draco_mesh_compression"));
  EXPECT_FALSE(out.doc.contains("extensionsRequired"));
  ASSERT_EQ(prim["targets"].size(), 2u);
  const OutputDeltas d = output_deltas(out);
  EXPECT_LT(relative_error(d, &OutputDeltas::lift, s, s.lift), 1e-4);
}

TEST(MorphTargets, WrittenFilesResolveAndPassTheValidator) {
  test::TempDir dir;
  const test::MorphedSphere s = test::morphed_sphere(2);
  std::vector<std::string> files = {(dir.path() / "input.glb").string()};
  test::spit(files[0], s.glb);
  for (RemeshMethod method : {RemeshMethod::kNone, RemeshMethod::kLocal}) {
    for (bool draco : {false, true}) {
      const JobResult r = remesh(s.glb, method, draco);
      const std::string path =
          (dir.path() / (std::string(to_string(method)) + (draco ? "_draco" : "") + ".glb"))
              .string();
      test::spit(path, r.bytes);
      files.push_back(path);
      SCOPED_TRACE(path);
      test::expect_no_dangling_index(test::split_glb(r.bytes).doc, true);
    }
  }
  const auto reports = test::run_validator(files);
  for (const std::string& f : files) {
    test::expect_valid(reports, f);
    const auto it = reports.find(f);
    if (it != reports.end()) {
      EXPECT_EQ(it->second.warnings, 0) << f << ": " << it->second.messages;
    }
  }
}

}  // namespace
}  // namespace nonobtuse
