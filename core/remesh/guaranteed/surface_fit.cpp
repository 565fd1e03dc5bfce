#include "remesh/guaranteed/surface_fit.h"

#include <algorithm>
#include <cmath>

namespace nonobtuse {

SurfaceFit::SurfaceFit(const TriangleMesh& input, const AabbTree& tree, double falloff)
    : input_(input), tree_(tree), falloff2_(falloff * falloff), around_(vertex_faces(input)) {
  planes_.resize(input.triangles.size(), Eigen::Vector4d::Zero());
  for (uint32_t f = 0; f < input.triangles.size(); ++f) {
    const Triangle& t = input.triangles[f];
    const Vec3 &a = input.positions[t[0]], &b = input.positions[t[1]], &c = input.positions[t[2]];
    const Vec3 normal = (b - a) % (c - a);
    const double len = normal.norm();
    if (len > 0 && std::isfinite(len)) {
      const Vec3 u = normal / len;
      planes_[f] = {u[0], u[1], u[2], -(u | a)};
    }
  }
}

ClosestPoint SurfaceFit::closest(const Vec3& x, uint32_t hint) const {
  if (hint < input_.triangles.size()) {
    const Triangle& t = input_.triangles[hint];
    const double d2 = (closest_point_on_triangle(x, input_.positions[t[0]], input_.positions[t[1]],
                                                 input_.positions[t[2]]) -
                       x)
                          .sqrnorm();
    // Above the hint's distance by more than the rounding of either
    // computation: the search finds what the unbounded one would (it prunes
    // only subtrees that could not hold a closer triangle or a tie).
    const ClosestPoint cp = tree_.closest_point(x, d2 * (1 + 1e-9) + 1e-24 * (1 + x.sqrnorm()));
    if (std::isfinite(cp.sqr_distance)) return cp;
  }
  return tree_.closest_point(x);
}

Quadric SurfaceFit::quadric_near(const Vec3& x, ClosestPoint* closest, uint32_t hint) const {
  Quadric q;
  if (tree_.empty()) return q;
  const ClosestPoint cp = this->closest(x, hint);
  if (closest) *closest = cp;
  // The triangle's corner fans overlap: a face is counted once.
  uint32_t near[96];
  int k = 0;
  for (uint32_t v : input_.triangles[cp.triangle]) {
    for (uint32_t i = around_.first[v]; i < around_.first[v + 1] && k < 96; ++i) {
      near[k++] = around_.faces[i];
    }
  }
  std::sort(near, near + k);
  k = static_cast<int>(std::unique(near, near + k) - near);
  double planes = 0;
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector4d& p = planes_[near[i]];
    if (p.head<3>().squaredNorm() == 0) continue;
    double w = 1;
    if (falloff2_ > 0 && near[i] != cp.triangle) {
      const Triangle& t = input_.triangles[near[i]];
      const Vec3 c = closest_point_on_triangle(x, input_.positions[t[0]], input_.positions[t[1]],
                                               input_.positions[t[2]]);
      w = std::exp(-((x - c).sqrnorm() - cp.sqr_distance) / falloff2_);
      if (!(w > 1e-6)) continue;
    }
    const Eigen::Vector3d n = p.head<3>();
    q.A += w * n * n.transpose();
    q.b -= w * p[3] * n;
    q.c += w * p[3] * p[3];
    planes += w;
  }
  if (planes == 0) {  // only degenerate faces around: the closest point itself
    const Eigen::Vector3d c(cp.point[0], cp.point[1], cp.point[2]);
    q.A = Eigen::Matrix3d::Identity();
    q.b = c;
    q.c = c.squaredNorm();
    return q;
  }
  q.A /= planes;
  q.b /= planes;
  q.c /= planes;
  return q;
}

}  // namespace nonobtuse
