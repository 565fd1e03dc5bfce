#include "mesh/position_storage.h"

#include <cmath>

namespace nonobtuse {

PositionStorage::PositionStorage(bool float32, const std::optional<Eigen::Affine3d>& to_world)
    : float32_(float32), to_world_(to_world) {
  // The inverse as the writer computes it (mesh_writer.cpp, in_own_spaces).
  if (to_world_) {
    to_stored_ = to_world_->inverse();
    stretch_ = to_world_->linear().norm();
  }
}

double PositionStorage::max_shift(const Vec3& p) const {
  if (!float32_) return 0;
  Eigen::Vector3d q(p[0], p[1], p[2]);
  if (to_stored_) q = *to_stored_ * q;
  // Each stored coordinate moves by at most 2⁻²⁴ of itself (half a float32 ulp); the smallest
  // normal float keeps the bound above zero at the origin.
  constexpr double kHalfUlp = 0x1p-24, kTiny = 0x1p-126;
  const double m = std::max(q.cwiseAbs().maxCoeff(), kTiny);
  return std::sqrt(3.0) * kHalfUlp * m * stretch_;
}

Vec3 PositionStorage::round(const Vec3& p) const {
  if (!float32_) return p;
  Eigen::Vector3d q(p[0], p[1], p[2]);
  if (to_stored_) q = *to_stored_ * q;
  for (int c = 0; c < 3; ++c) {
    // Through a volatile, as mesh_writer.cpp does: g++ 12's SLP vectorizer can fold a plain
    // (double)(float) round trip of adjacent coordinates into a no-op.
    volatile float f = static_cast<float>(q[c]);
    q[c] = f;
  }
  if (to_world_) q = *to_world_ * q;
  return Vec3(q[0], q[1], q[2]);
}

}  // namespace nonobtuse
