// Positions as the file stores them (mesh/position_storage.h): what the local method scores must
// be what the writer stores, float32 in the unit's own space, so the bound holds on the file read
// back however small the faces are next to their coordinates.
#include "fixtures.h"
#include "mesh/affine_transform.h"
#include "mesh/position_storage.h"
#include "quality/angle_bounds.h"
#include "quality/mesh_quality.h"
#include "remesh/local_remeshing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nonobtuse {
namespace {

bool is_float(double x) {
  return static_cast<double>(static_cast<float>(x)) == x;
}

TEST(PositionStorage, Float32RoundsEachCoordinateAndExactKeepsThem) {
  const Vec3 p(0.1, 1.0 / 3.0, -123.456789);
  const Vec3 r = PositionStorage::float32().round(p);
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(is_float(r[c]));
    EXPECT_EQ(r[c], static_cast<double>(static_cast<float>(p[c])));
  }
  EXPECT_EQ(PositionStorage::exact().round(p), p);
  EXPECT_TRUE(PositionStorage::exact().is_exact());
  EXPECT_FALSE(PositionStorage::float32().is_exact());
}

TEST(PositionStorage, ThroughAWorldTransformItIsWhatTheWriterStoresAndDecodes) {
  // The writer stores to_world⁻¹·p as float32 and the report maps that back through to_world
  // (mesh_writer.cpp): the rounded point is that, bit for bit, and rounding it again keeps it.
  Eigen::Affine3d to_world = Eigen::Affine3d::Identity();
  to_world.linear() << 1, 0.3, 0, 0, 4, 0, 0, 0, 0.25;
  const PositionStorage storage = PositionStorage::float32(to_world);
  const Vec3 p(0.123456789, -2.718281828, 31.41592653);
  std::vector<Vec3> stored = {p};
  transform_positions(stored, 0, 1, to_world.inverse());
  for (int c = 0; c < 3; ++c) {
    volatile float f = static_cast<float>(stored[0][c]);  // see mesh_writer.cpp on g++ 12
    stored[0][c] = f;
  }
  transform_positions(stored, 0, 1, to_world);
  const Vec3 r = storage.round(p);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(r[c], stored[0][c]) << c;
  EXPECT_EQ(storage.round(r), r);
}

// A small sphere far from the origin: its faces are ~1e-4 of their coordinates, where float32
// rounding turns angles by hundredths of a degree, more than the method's fixed 0.01° margin.
// Scored as stored, the output's positions are float32 values and meet the bound as they are.
TEST(PositionStorage, LocalMeetsTheBoundOnTinyFacesFarFromTheOrigin) {
  TriangleMesh in = test::icosphere(3);
  for (Vec3& p : in.positions) p = Vec3(100, 100, 100) + 0.01 * p;
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.002}, {}, &r);
  ASSERT_FALSE(out.triangles.empty());
  for (const Vec3& p : out.positions) {
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(is_float(p[c])) << p;
  }
  const MeshQuality q = measure_quality(out);
  EXPECT_EQ(q.obtuse_triangles, 0u) << r;
  EXPECT_EQ(q.triangles_below_min_angle, 0u) << r;
  EXPECT_EQ(q.degenerate_faces, 0u);
}

}  // namespace
}  // namespace nonobtuse
