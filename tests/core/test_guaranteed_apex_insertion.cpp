// Apex insertion (the guaranteed method's last resort for misses): a vertex
// raised over a face or an edge towards an input tip the fitted surface cuts
// off, or sunk towards a dent it spans, with every new triangle in
// [30°, 90°] as stored in float32 and the surface still closed.
#include "remesh/guaranteed/apex_insertion.h"

#include "fixtures.h"
#include "geometry/aabb_tree.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/deform_to_fit.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/guaranteed/surface_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace nonobtuse {
namespace {

// The unit sphere's midpoint surface at cell 0.2, fitted to the sphere.
TriMesh fitted_sphere() {
  const TriangleMesh sphere = test::icosphere(5);
  const AabbTree tree(sphere);
  const SurfaceFit fit(sphere, tree);
  const VoxelGrid grid = classify_inside_outside(
      sphere, {.cell_size = 0.2, .absolute_cell_size = true, .float_exact = true});
  TriMesh mesh = to_openmesh(extract_midpoint_surface(grid));
  deform_to_fit(mesh, fit, {});
  return mesh;
}

// The sphere with its vertex nearest `direction` moved to `radius`.
TriangleMesh sphere_with_spike(const Vec3& direction, double radius, Vec3* tip) {
  TriangleMesh m = test::icosphere(5);
  size_t best = 0;
  for (size_t i = 0; i < m.positions.size(); ++i)
    if ((m.positions[i] | direction) > (m.positions[best] | direction)) best = i;
  m.positions[best] *= radius / m.positions[best].norm();
  *tip = m.positions[best];
  return m;
}

void expect_closed_in_bound(const TriMesh& mesh, size_t faces_before, size_t inserted) {
  const TriangleMesh m = from_openmesh(mesh);
  const MeshQuality q = measure_quality(m);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.inconsistently_oriented_edges, 0u);
  EXPECT_EQ(q.triangles_outside_bound, 0u) << q;
  EXPECT_GE(q.min_angle_deg, 30.0);
  EXPECT_LE(q.max_angle_deg, 90.0);
  EXPECT_EQ(q.faces, faces_before + 2 * inserted);  // 1-to-3 and 2-to-4 both add two
  for (const Vec3& p : m.positions) EXPECT_EQ(round_to_float(p), p);
}

// The largest miss of insert_apexes' two kinds: an input vertex far from
// the mesh, a face centroid far from the input.
double largest_miss(const TriMesh& mesh, const TriangleMesh& input) {
  const TriangleMesh m = from_openmesh(mesh);
  const AabbTree to_mesh(m), to_input(input);
  double d2 = 0;
  for (const Vec3& p : input.positions) d2 = std::max(d2, to_mesh.closest_point(p).sqr_distance);
  for (const Triangle& t : m.triangles) {
    const Vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
    d2 = std::max(d2, to_input.closest_point(c).sqr_distance);
  }
  return std::sqrt(d2);
}

double distance_to(const TriMesh& mesh, const Vec3& p) {
  const TriangleMesh m = from_openmesh(mesh);
  return std::sqrt(AabbTree(m).closest_point(p).sqr_distance);
}

struct Spike {
  // The moved input vertex's radius, beyond the fitted surface's own
  // misses: > 1 a tip, < 1 a dent.
  double radius;
};

class ApexInsertion : public ::testing::TestWithParam<Spike> {};

TEST_P(ApexInsertion, ReachesTowardsTheMissInsideTheBound) {
  TriMesh mesh = fitted_sphere();
  const size_t faces = mesh.n_faces();
  // Only the moved vertex is missed by more than the fit leaves elsewhere.
  const double fitted = largest_miss(mesh, test::icosphere(5));
  Vec3 tip;
  // Off the grid's axes, so that the miss is over a generic face.
  const double radius = GetParam().radius > 1 ? 1 + fitted + GetParam().radius - 1
                                              : 1 - fitted - (1 - GetParam().radius);
  const TriangleMesh input = sphere_with_spike(Vec3(0.3, 0.5, 0.81).normalized(), radius, &tip);
  const AabbTree tree(input);
  const double before = distance_to(mesh, tip);
  ASSERT_GT(before, 1.2 * fitted);
  ApexReport r;
  std::vector<Vec3> targets;
  const std::vector<uint32_t> added =
      insert_apexes(mesh, input, tree, {.min_distance = 1.1 * fitted}, &r, &targets);
  const double after = distance_to(mesh, tip);
  std::printf(
      "  fit leaves %.4f; radius %.3f: miss %.4f -> %.4f; %zu misses, %zu face and %zu edge "
      "splits, %zu infeasible\n",
      fitted, radius, before, after, r.misses, r.face_splits, r.edge_splits, r.infeasible);
  ASSERT_GE(added.size(), 1u);
  EXPECT_EQ(added.size(), r.face_splits + r.edge_splits);
  ASSERT_EQ(targets.size(), added.size());
  expect_closed_in_bound(mesh, faces, added.size());
  EXPECT_LT(after, 0.5 * before);
}

INSTANTIATE_TEST_SUITE_P(TipAndDent, ApexInsertion, ::testing::Values(Spike{1.04}, Spike{0.96}),
                         [](const ::testing::TestParamInfo<Spike>& info) {
                           return info.param.radius > 1 ? std::string("Tip") : std::string("Dent");
                         });

TEST(ApexInsertionNothingMissed, LeavesAFittedSurfaceAlone) {
  TriMesh mesh = fitted_sphere();
  const size_t faces = mesh.n_faces();
  const TriangleMesh input = test::icosphere(5);
  const AabbTree tree(input);
  ApexReport r;
  const double fitted = largest_miss(mesh, input);
  EXPECT_TRUE(insert_apexes(mesh, input, tree, {.min_distance = 1.01 * fitted}, &r).empty());
  EXPECT_EQ(r.misses, 0u);
  EXPECT_EQ(mesh.n_faces(), faces);
}

}  // namespace
}  // namespace nonobtuse
