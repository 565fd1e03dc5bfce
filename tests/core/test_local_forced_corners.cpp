// Faces the input forces below θmin (issue 15): a corner between two lines
// the output keeps, boundary edges or sharp features, at less than θmin can
// only be filled with angles below θmin. The report counts those as forced
// and says the bound is met when nothing else is left.
#include "remesh/local_remeshing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace nonobtuse {
namespace {

// A closed pyramid on an equilateral base of side 1 whose three side faces
// meet at the apex at `apex_deg` each: every edge is a sharp feature, and
// the faces at the apex keep an angle of at most apex_deg there.
TriangleMesh spike(double apex_deg) {
  const double r = 1 / std::sqrt(3.0);  // the base's circumradius
  const double slant = 0.5 / std::tan(apex_deg / 2 * std::numbers::pi / 180);
  const double height = std::sqrt(slant * slant - r * r);
  TriangleMesh m;
  for (int i = 0; i < 3; ++i) {
    const double a = 2 * std::numbers::pi * i / 3;
    m.positions.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  m.positions.emplace_back(0.0, 0.0, height);
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return m;
}

TEST(LocalRemeshing, FacesAtAFeatureCornerSharperThanThetaMinAreForced) {
  const TriangleMesh in = spike(20);
  LocalReport r;
  remesh_local(in, {.target_edge_length = 0.25}, {}, &r);
  EXPECT_EQ(r.obtuse_left, 0u) << r;
  EXPECT_GE(r.forced_below_min, 3u) << r;
  EXPECT_EQ(r.below_min_left, r.forced_below_min) << r;
  EXPECT_TRUE(r.bound_met) << r;
}

}  // namespace
}  // namespace nonobtuse
