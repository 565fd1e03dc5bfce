// Positions as the file stores them (mesh/position_storage.h): where storing could turn a face's
// angles by the margin, the local method scores what the writer stores (float32 in the unit's own
// space), so the bound holds on the file read back however small the faces are next to their
// coordinates.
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
  for (int c = 0; c < 3; ++c) EXPECT_LE(std::abs(r[c] - p[c]), storage.max_shift(p));
}

TEST(PositionStorage, OnlyFacesSmallNextToTheirCoordinatesMayTurn) {
  const PositionStorage storage = PositionStorage::float32();
  const double margin = 0.01 * M_PI / 180;
  const Vec3 a(0.5, 0.5, 0.5), b = a + Vec3(1e-2, 0, 0), c = a + Vec3(0, 1e-2, 0);
  EXPECT_LT(storage.max_turn(a, b, c), margin);
  const Vec3 d = a + Vec3(1e-4, 0, 0), e = a + Vec3(0, 1e-4, 0);
  EXPECT_GT(storage.max_turn(a, d, e), margin);
  EXPECT_EQ(PositionStorage::exact().max_turn(a, d, e), 0.0);
}

// A small sphere far from the origin: its faces are ~1e-5 of their coordinates, where float32
// rounding turns angles by degrees, far more than the method's fixed 0.01° margin. Scored as
// stored, the output meets the bound as the file holds it.
TEST(PositionStorage, LocalMeetsTheBoundOnTinyFacesFarFromTheOrigin) {
  TriangleMesh in = test::icosphere(3);
  for (Vec3& p : in.positions) p = Vec3(100, 100, 100) + 0.01 * p;
  LocalReport r;
  const TriangleMesh out = remesh_local(in, {.target_edge_length = 0.002}, {}, &r);
  ASSERT_FALSE(out.triangles.empty());
  TriangleMesh stored = out;
  for (Vec3& p : stored.positions) p = PositionStorage::float32().round(p);
  for (const Vec3& p : stored.positions) {
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(is_float(p[c])) << p;
  }
  EXPECT_TRUE(r.bound_met) << r;
  const MeshQuality q = measure_quality(stored);
  EXPECT_EQ(q.obtuse_triangles, 0u) << r;
  EXPECT_EQ(q.triangles_below_min_angle, 0u) << r;
  EXPECT_EQ(q.degenerate_faces, 0u);
}

}  // namespace
}  // namespace nonobtuse
