// Exact acceptance test of every vertex move of the guaranteed method. The
// QP's linearised region already keeps the ring in bound in exact arithmetic;
// this test runs on the position as it will be stored (float32, as glTF
// writes it), so rounding can never carry an angle across the bound.
#pragma once

#include "mesh/triangle_mesh.h"

#include <vector>

namespace nonobtuse {

struct RingCheckOptions {
  double min_angle_deg = 30;  // θmin; default 30
  double max_angle_deg = 90;  // θmax; default 90
  // New triangles stay this far inside the bound, unless (deform moves only)
  // the triangle was already closer and does not get worse; default 0.001°.
  double margin_deg = 1e-3;
  // A triangle's normal may turn by at most this much in one move; default 60°.
  double max_normal_turn_deg = 60;
};

// The nearest float32-representable point (what the writers store).
Vec3 round_to_float(const Vec3& p);

// True if triangle (a0, b0, c0) may become (a1, b1, c1): within the bound
// (or, when it was already within the margin of it, not worse), its normal
// turned by at most the limit.
bool triangle_change_ok(const Vec3& a0, const Vec3& b0, const Vec3& c0, const Vec3& a1,
                        const Vec3& b1, const Vec3& c1, const RingCheckOptions& options = {});

// True if moving the centre of the fan (v, ring[i], ring[i + 1]) from `from`
// to `to` keeps each triangle within the bound (or, when it was already
// within the margin of it, not worse) and does not turn its normal by more
// than the limit. `closed`: the fan includes (v, ring.back(), ring.front()).
bool fan_move_ok(const Vec3& from, const Vec3& to, const std::vector<Vec3>& ring, bool closed,
                 const RingCheckOptions& options = {});

// True if every triangle of the fan around `centre` is within the bound
// shrunk by the margin (new triangles, e.g. after an edge collapse).
bool fan_in_bound(const Vec3& centre, const std::vector<Vec3>& ring, bool closed,
                  const RingCheckOptions& options = {});

}  // namespace nonobtuse
