#include "remesh/guaranteed/ring_check.h"

#include "quality/mesh_quality.h"

#include <cmath>

namespace nonobtuse {

Vec3 round_to_float(const Vec3& p) {
  Vec3 r;
  for (int c = 0; c < 3; ++c) {
    // Through a volatile: g++ 12's SLP vectorizer can fold a plain
    // double -> float -> double round trip away.
    volatile float f = static_cast<float>(p[c]);
    r[c] = f;
  }
  return r;
}

namespace {

bool in_bound(const TriangleAngles& a, const RingCheckOptions& o) {
  return a.min_deg >= o.min_angle_deg + o.margin_deg && a.max_deg <= o.max_angle_deg - o.margin_deg;
}

// The cosines the cheap test compares with, taken once per fan.
struct BoundCosines {
  double hi, lo, turn;
  explicit BoundCosines(const RingCheckOptions& o)
      : hi(std::cos((o.max_angle_deg - o.margin_deg) * M_PI / 180) + 1e-12),
        lo(std::cos((o.min_angle_deg + o.margin_deg) * M_PI / 180) - 1e-12),
        turn(std::cos(o.max_normal_turn_deg * M_PI / 180)) {}
};

// A cheap sufficient test: every corner's cosine clearly inside the cosines
// of the shrunk bound (1e-12 of slack, far beyond the rounding of either
// computation), so triangle_angles' atan2 is needed only near the bound.
bool clearly_in_bound(const Vec3& a, const Vec3& b, const Vec3& c, const BoundCosines& k) {
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const double lab = ab.norm(), lbc = bc.norm(), lca = ca.norm();
  if (!(lab > 0 && lbc > 0 && lca > 0)) return false;
  const double cos_a = -(ab | ca) / (lab * lca), cos_b = -(ab | bc) / (lab * lbc),
               cos_c = -(bc | ca) / (lbc * lca);
  for (double x : {cos_a, cos_b, cos_c})
    if (!(x >= k.hi && x <= k.lo)) return false;
  return true;
}

bool change_ok(const Vec3& a0, const Vec3& b0, const Vec3& c0, const Vec3& a1, const Vec3& b1,
               const Vec3& c1, const RingCheckOptions& o, const BoundCosines& k) {
  if (clearly_in_bound(a1, b1, c1, k)) {
    // in bound; only the normal's turn is left to check
  } else if (const TriangleAngles after = triangle_angles(a1, b1, c1); !in_bound(after, o)) {
    const TriangleAngles before = triangle_angles(a0, b0, c0);
    // Already near the bound: it may stay there, but only without getting
    // worse (up to a drift far below the report's 1e-6° tolerance).
    constexpr double kDrift = 1e-10;
    if (after.max_deg > std::max(before.max_deg + kDrift, o.max_angle_deg - o.margin_deg) ||
        after.min_deg < std::min(before.min_deg - kDrift, o.min_angle_deg + o.margin_deg) ||
        after.max_deg > o.max_angle_deg + kDrift * 10 ||
        after.min_deg < o.min_angle_deg - kDrift * 10)
      return false;
  }
  const Vec3 n0 = (b0 - a0) % (c0 - a0), n1 = (b1 - a1) % (c1 - a1);
  return (n0 | n1) > k.turn * n0.norm() * n1.norm();
}

}  // namespace

bool triangle_change_ok(const Vec3& a0, const Vec3& b0, const Vec3& c0, const Vec3& a1,
                        const Vec3& b1, const Vec3& c1, const RingCheckOptions& o) {
  return change_ok(a0, b0, c0, a1, b1, c1, o, BoundCosines(o));
}

bool fan_move_ok(const Vec3& from, const Vec3& to, const std::vector<Vec3>& ring, bool closed,
                 const RingCheckOptions& o) {
  const BoundCosines cosines(o);
  const size_t k = ring.size();
  const size_t n = closed ? k : k - 1;
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = ring[i];
    const Vec3& q = ring[(i + 1) % k];
    if (!change_ok(from, p, q, to, p, q, o, cosines)) return false;
  }
  return true;
}

bool fan_in_bound(const Vec3& centre, const std::vector<Vec3>& ring, bool closed,
                  const RingCheckOptions& o) {
  const BoundCosines cosines(o);
  const size_t k = ring.size();
  const size_t n = closed ? k : k - 1;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 &p = ring[i], &q = ring[(i + 1) % k];
    if (!clearly_in_bound(centre, p, q, cosines) && !in_bound(triangle_angles(centre, p, q), o))
      return false;
  }
  return true;
}

}  // namespace nonobtuse
