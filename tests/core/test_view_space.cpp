// The bound as a viewer sees it: glTF node transforms read from the scene graph
// (io/gltf_scene.h), the space each unit is remeshed in (pipeline/view_space.h), and a job whose
// mesh is drawn under a non-uniform scale meeting the bound in world space.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/gltf_scene.h"
#include "io/mesh_document.h"
#include "mesh/affine_transform.h"
#include "mesh/input_error.h"
#include "pipeline/remesh_job.h"
#include "pipeline/view_space.h"
#include "quality/mesh_quality.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace nonobtuse {
namespace {

using nlohmann::json;

Eigen::Affine3d scaling(double x, double y, double z) {
  return Eigen::Affine3d(Eigen::Scaling(x, y, z));
}

Eigen::Affine3d rotation(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Affine3d(Eigen::AngleAxisd(angle, axis.normalized()));
}

TEST(ViewSpace, SimilaritiesKeepAnglesOthersDoNot) {
  EXPECT_TRUE(is_similarity(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(is_similarity(2.5 * rotation(0.7, {1, 2, 3}).linear()));
  EXPECT_TRUE(is_similarity(scaling(-1, 1, 1).linear()));  // a mirror
  EXPECT_FALSE(is_similarity(scaling(1, 1.01, 1).linear()));
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 0.1;
  EXPECT_FALSE(is_similarity(shear));
  EXPECT_FALSE(is_similarity(Eigen::Matrix3d::Zero()));
}

TEST(ViewSpace, OwnSpaceWithoutNodesOrUnderSimilarities) {
  EXPECT_EQ(choose_view_space({}).space, UnitSpace::kOwn);
  Eigen::Affine3d moved = rotation(1.1, {0, 1, 1}) * scaling(3, 3, 3);
  moved.translation() = Eigen::Vector3d(5, -2, 7);
  const ViewSpace view = choose_view_space({moved, scaling(-2, 2, 2)});
  EXPECT_EQ(view.space, UnitSpace::kOwn);
  EXPECT_EQ(view.served, 2u);
  EXPECT_TRUE(view.warning.empty());
}

TEST(ViewSpace, NonUniformScaleGivesItsWorldSpaceUpToAUniformScale) {
  const Eigen::Affine3d node = rotation(0.4, {1, 0, 0}) * scaling(1, 4, 1);
  const ViewSpace view = choose_view_space({node, node});
  ASSERT_EQ(view.space, UnitSpace::kWorld);
  EXPECT_EQ(view.served, 2u);
  EXPECT_TRUE(view.warning.empty());
  EXPECT_NEAR(view.to_world.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(view.to_world.translation().isZero());
  // The node's view of the remeshed mesh differs from the remeshing space by a similarity.
  EXPECT_TRUE(is_similarity(node.linear() * view.to_world.linear().inverse()));
}

TEST(ViewSpace, MirroredNonUniformScaleKeepsTheWindingAndTheAngles) {
  const Eigen::Affine3d node = scaling(-1, 3, 1);
  const ViewSpace view = choose_view_space({node});
  ASSERT_EQ(view.space, UnitSpace::kWorld);
  EXPECT_GT(view.to_world.linear().determinant(), 0);
  EXPECT_TRUE(is_similarity(node.linear() * view.to_world.linear().inverse()));
}

TEST(ViewSpace, TheLargestGroupIsServedAndTheRestIsNamed) {
  const ViewSpace view =
      choose_view_space({scaling(1, 2, 1), scaling(3, 1, 1), scaling(2, 4, 2), scaling(0, 1, 1)});
  ASSERT_EQ(view.space, UnitSpace::kWorld);
  EXPECT_EQ(view.instances, 4u);
  EXPECT_EQ(view.served, 2u);  // (1,2,1) and (2,4,2) differ by a uniform scale
  EXPECT_TRUE(is_similarity(scaling(1, 2, 1).linear() * view.to_world.linear().inverse()));
  EXPECT_NE(view.warning.find("the other 1 are not bounded"), std::string::npos) << view.warning;
  EXPECT_NE(view.warning.find("1 nodes draw it flattened"), std::string::npos) << view.warning;
}

// --- the scene graph

json two_meshes() {
  return json::array({json::object(), json::object()});
}

TEST(GltfScene, WorldMatricesComposeDownTheTree) {
  const double h = std::sqrt(0.5);  // a quarter turn about z: (x, y, z, w) = (0, 0, h, h)
  const json doc = {
      {"meshes", two_meshes()},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes",
       {{{"translation", {1, 2, 3}}, {"scale", {2, 2, 2}}, {"children", {1, 2}}},
        {{"rotation", {0, 0, h, h}}, {"mesh", 0}},
        {{"matrix", {1, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"mesh", 1}},
        {{"mesh", 1}}}},  // in no scene: drawn by no one
  };
  const MeshInstances got = read_mesh_instances(doc, "t.gltf");
  ASSERT_EQ(got.by_mesh.size(), 2u);
  ASSERT_EQ(got.by_mesh[0].size(), 1u);
  ASSERT_EQ(got.by_mesh[1].size(), 1u);
  // x goes to y, then doubled and moved.
  const Eigen::Vector3d p0 = got.by_mesh[0][0] * Eigen::Vector3d(1, 0, 0);
  EXPECT_TRUE(p0.isApprox(Eigen::Vector3d(1, 4, 3), 1e-12)) << p0.transpose();
  const Eigen::Vector3d p1 = got.by_mesh[1][0] * Eigen::Vector3d(0, 1, 0);
  EXPECT_TRUE(p1.isApprox(Eigen::Vector3d(21, 8, 3), 1e-12)) << p1.transpose();
}

TEST(GltfScene, SkinnedNodesAndParentlessDocumentsWithoutScenes) {
  const json doc = {
      {"meshes", two_meshes()},
      {"nodes", {{{"mesh", 0}, {"scale", {1, 5, 1}}, {"skin", 0}}, {{"mesh", 1}}}},
  };
  const MeshInstances got = read_mesh_instances(doc, "t.gltf");
  EXPECT_TRUE(got.by_mesh[0].empty());   // glTF ignores a skinned node's transform
  EXPECT_EQ(got.by_mesh[1].size(), 1u);  // no scenes: every root is drawn
}

void expect_refused(const json& nodes, InputErrorCode code, const std::string& says) {
  const json doc = {{"meshes", two_meshes()}, {"nodes", nodes}};
  try {
    read_mesh_instances(doc, "t.gltf");
    ADD_FAILURE() << "accepted " << nodes.dump();
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(GltfScene, NodeTreesThatAreNoForestAreRefused) {
  expect_refused({{{"children", {1}}}, {{"children", {0}}}}, InputErrorCode::kMalformed,
                 "its own ancestor");
  expect_refused({{{"children", {0}}}}, InputErrorCode::kMalformed, "more than one parent");
  expect_refused({{{"children", {2}}}, {{"children", {2}}}, json::object()},
                 InputErrorCode::kMalformed, "nodes[2] has more than one parent");
  expect_refused({{{"children", {7}}}}, InputErrorCode::kOutOfRange, "nodes[0].children");
  expect_refused({{{"mesh", 5}}}, InputErrorCode::kOutOfRange, "nodes[0].mesh");
  expect_refused({{{"matrix", {1, 2, 3}}}}, InputErrorCode::kMalformed, "16 numbers");
  expect_refused({{{"scale", {1, "x", 1}}}}, InputErrorCode::kMalformed, "scale[1]");
}

TEST(GltfScene, ADeepChainIsWalkedWithoutRecursion) {
  json nodes = json::array();
  const size_t depth = 100'000;
  for (size_t i = 0; i + 1 < depth; ++i) nodes.push_back({{"children", {i + 1}}});
  nodes.push_back({{"mesh", 0}, {"scale", {1, 2, 1}}});
  const MeshInstances got = read_mesh_instances({{"meshes", two_meshes()}, {"nodes", nodes}}, "t");
  ASSERT_EQ(got.by_mesh[0].size(), 1u);
  EXPECT_FALSE(is_similarity(got.by_mesh[0][0].linear()));
}

// --- a job under a non-uniform scale

// `mesh` as a GLB whose one node draws it under `node` (a glTF node object without "mesh").
std::string glb_drawn_by(const TriangleMesh& mesh, const json& node) {
  MeshDocument plain;
  plain.format = MeshFormat::kGlb;
  plain.units.push_back({});
  plain.units[0].mesh = mesh;
  test::GlbParts parts =
      test::split_glb(write_mesh(plain, {mesh}, test::write_options(MeshFormat::kGlb)).bytes);
  for (auto& [key, value] : node.items()) parts.doc["nodes"][0][key] = value;
  return test::make_glb(parts.doc, parts.bin);
}

JobResult run_local(const std::string& glb) {
  JobOptions options;
  options.remesh.method = RemeshMethod::kLocal;
  options.remesh.target_faces = 2000;
  return run_remesh_job([&] { return read_mesh_bytes(glb, "t.glb", MeshFormat::kGlb); }, options);
}

// The output file re-read, its one unit as its node draws it.
MeshQuality quality_as_drawn(const std::string& bytes, const Eigen::Affine3d& node) {
  const MeshDocument out = read_mesh_bytes(bytes, "out.glb", MeshFormat::kGlb);
  EXPECT_EQ(out.units.size(), 1u);
  return measure_quality(transformed(out.units.at(0).mesh, node), QualityOptions{});
}

TEST(ViewSpaceJob, AStretchedNodeGetsTheBoundInWorldSpace) {
  const TriangleMesh sphere = test::icosphere(3);
  const Eigen::Affine3d node = scaling(1, 3, 1);
  const JobResult stretched = run_local(glb_drawn_by(sphere, {{"scale", {1, 3, 1}}}));
  ASSERT_EQ(stretched.report.units.size(), 1u);
  EXPECT_EQ(stretched.report.units[0].space, UnitSpace::kWorld);
  EXPECT_EQ(stretched.report.units[0].instances, 1u);
  EXPECT_TRUE(stretched.report.bound_met);
  const MeshQuality seen = quality_as_drawn(stretched.bytes, node);
  EXPECT_EQ(seen.obtuse_triangles, 0u);
  EXPECT_GE(seen.min_angle_deg, 30.0);
  EXPECT_EQ(seen.faces, stretched.report.output.faces);

  // The node tree is the input's: the scale stays on the node, the mesh is in its own space.
  const json doc = test::split_glb(stretched.bytes).doc;
  EXPECT_EQ(doc["nodes"][0]["scale"], json({1, 3, 1}));
  const MeshQuality own = measure_quality(
      read_mesh_bytes(stretched.bytes, "out.glb", MeshFormat::kGlb).units.at(0).mesh, {});
  EXPECT_GT(own.obtuse_triangles + own.triangles_below_min_angle, 0u);

  // Remeshed in its own space, the same mesh would break the bound as the node draws it.
  const JobResult plain = run_local(glb_drawn_by(sphere, json::object()));
  EXPECT_EQ(plain.report.units[0].space, UnitSpace::kOwn);
  const MeshQuality distorted = quality_as_drawn(plain.bytes, node);
  EXPECT_GT(distorted.obtuse_triangles, 0u);
}

TEST(ViewSpaceJob, ASimilarityNodeLeavesTheOutputAsInItsOwnSpace) {
  const TriangleMesh sphere = test::icosphere(3);
  const JobResult turned =
      run_local(glb_drawn_by(sphere, {{"rotation", {0, 0.6, 0, 0.8}}, {"scale", {2, 2, 2}}}));
  const JobResult plain = run_local(glb_drawn_by(sphere, json::object()));
  EXPECT_EQ(turned.report.units[0].space, UnitSpace::kOwn);
  EXPECT_EQ(turned.report.units[0].instances, 1u);
  const MeshDocument a = read_mesh_bytes(turned.bytes, "a.glb", MeshFormat::kGlb);
  const MeshDocument b = read_mesh_bytes(plain.bytes, "b.glb", MeshFormat::kGlb);
  EXPECT_EQ(a.units.at(0).mesh.positions, b.units.at(0).mesh.positions);
  EXPECT_EQ(a.units.at(0).mesh.triangles, b.units.at(0).mesh.triangles);
}

}  // namespace
}  // namespace nonobtuse
