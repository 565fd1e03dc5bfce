// Grid component repair: pieces and voids of the inside/outside grid that
// the input does not have are joined to the body or opened to the exterior
// through the shortest chain of samples, and nothing else changes.
#include "remesh/guaranteed/grid_components.h"

#include "fixtures.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/midpoint_cubes.h"

#include <gtest/gtest.h>

namespace nonobtuse {
namespace {

// A 12 x 10 x 10 grid of unit cells with the block [2, 6] x [2, 6] x [2, 6]
// inside.
VoxelGrid block_grid() {
  VoxelGrid g(Vec3(0, 0, 0), 1.0, {12, 10, 10});
  for (int k = 2; k <= 6; ++k)
    for (int j = 2; j <= 6; ++j)
      for (int i = 2; i <= 6; ++i) g.set(i, j, k, true);
  return g;
}

// The input: one closed box around the block (one component), or two.
TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m = test::cube(2);
  for (Vec3& p : m.positions)
    for (int a = 0; a < 3; ++a) p[a] = lo[a] + p[a] * (hi[a] - lo[a]);
  return m;
}

size_t surface_components(const VoxelGrid& g) {
  const TriangleMesh s = extract_midpoint_surface(g);
  const MeshQuality q = measure_quality(s);
  EXPECT_EQ(q.boundary_edges, 0u);
  EXPECT_EQ(q.triangles_outside_bound, 0u);
  return q.components;
}

TEST(GridComponents, AFloatingPieceIsJoinedThroughTheGap) {
  VoxelGrid g = block_grid();
  g.set(8, 4, 4, true);  // one outside sample, (7, 4, 4), between it and the block
  const TriangleMesh input = box(Vec3(1.5, 1.5, 1.5), Vec3(8.5, 6.5, 6.5));
  const AabbTree tree(input);
  ASSERT_EQ(surface_components(g), 2u);
  GridComponentReport r;
  EXPECT_EQ(repair_grid_components(g, tree, 1, {}, &r), 1u);
  EXPECT_EQ(r.pieces, 2u);
  EXPECT_EQ(r.voids, 0u);
  EXPECT_EQ(r.joined, 1u);
  EXPECT_TRUE(g.is_inside(7, 4, 4));
  EXPECT_EQ(g.count_inside(), 125u + 2u);
  EXPECT_EQ(surface_components(g), 1u);
}

// A rod of two samples along the block's top edge, touching it only across
// cube edges: the chain joins one end, and the other diagonal gets its
// elbow too, or the surface would cut between the rod and the block there.
TEST(GridComponents, EveryDiagonalOfAJoinedPieceIsBridged) {
  VoxelGrid g = block_grid();
  g.set(3, 7, 7, true);
  g.set(4, 7, 7, true);
  const TriangleMesh input = box(Vec3(1.5, 1.5, 1.5), Vec3(6.5, 7.5, 7.5));
  const AabbTree tree(input);
  ASSERT_EQ(surface_components(g), 2u);
  GridComponentReport r;
  EXPECT_EQ(repair_grid_components(g, tree, 1, {}, &r), 2u) << "one chain sample, one elbow";
  EXPECT_EQ(r.joined, 1u);
  for (int i : {3, 4}) {
    EXPECT_TRUE(g.is_inside(i, 7, 6) || g.is_inside(i, 6, 7)) << "rod sample " << i;
  }
  EXPECT_EQ(surface_components(g), 1u);
}

TEST(GridComponents, ASealedVoidIsOpenedToTheExterior) {
  VoxelGrid g = block_grid();
  g.set(4, 4, 5, false);  // two inside layers above it, (4, 4, 6) the last
  const TriangleMesh input = box(Vec3(1.5, 1.5, 1.5), Vec3(6.5, 6.5, 6.5));
  const AabbTree tree(input);
  ASSERT_EQ(surface_components(g), 2u);
  GridComponentReport r;
  const size_t flipped = repair_grid_components(g, tree, 1, {}, &r);
  EXPECT_EQ(r.voids, 1u);
  EXPECT_EQ(r.opened, 1u);
  EXPECT_EQ(flipped, 1u) << "one inside sample separates the void from the exterior";
  EXPECT_EQ(surface_components(g), 1u);
}

TEST(GridComponents, ComponentsTheInputHasStay) {
  VoxelGrid g = block_grid();
  g.set(8, 4, 4, true);
  const TriangleMesh a = box(Vec3(1.5, 1.5, 1.5), Vec3(6.5, 6.5, 6.5));
  TriangleMesh input = a;
  append(input, box(Vec3(7.6, 3.5, 3.5), Vec3(8.5, 4.5, 4.5)));
  const AabbTree tree(input);
  const std::vector<uint8_t> before = g.inside;
  GridComponentReport r;
  EXPECT_EQ(repair_grid_components(g, tree, 2, {}, &r), 0u);
  EXPECT_EQ(r.pieces, 2u);
  EXPECT_TRUE(g.inside == before);
}

TEST(GridComponents, APieceBeyondTheChainLengthIsLeft) {
  VoxelGrid g = block_grid();
  g.set(10, 4, 4, true);  // three outside samples to the block
  const TriangleMesh input = box(Vec3(1.5, 1.5, 1.5), Vec3(10.5, 6.5, 6.5));
  const AabbTree tree(input);
  GridComponentReport r;
  EXPECT_EQ(repair_grid_components(g, tree, 1, {.max_chain = 2}, &r), 0u);
  EXPECT_EQ(r.unresolved, 1u);
  EXPECT_EQ(repair_grid_components(g, tree, 1, {.max_chain = 3}, &r), 3u);
  EXPECT_EQ(r.joined, 1u);
  EXPECT_EQ(surface_components(g), 1u);
}

}  // namespace
}  // namespace nonobtuse
