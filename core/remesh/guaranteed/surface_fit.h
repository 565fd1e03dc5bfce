// The fitting term of the guaranteed method's vertex moves (seed 002): the
// quadric of the input planes around the input triangle closest to a point,
// shared by deform-to-fit and the nonobtuse decimation.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/triangle_mesh.h"
#include "mesh/vertex_faces.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace nonobtuse {

// Sum of squared distances to k planes, x^T A x - 2 b^T x + c, divided by k:
// the mean squared distance, commensurate with a squared length.
struct Quadric {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double c = 0;
  double operator()(const Eigen::Vector3d& x) const { return x.dot(A * x) - 2 * b.dot(x) + c; }
  Quadric& operator+=(const Quadric& o) {
    A += o.A;
    b += o.b;
    c += o.c;
    return *this;
  }
};

class SurfaceFit {
 public:
  // Keeps references: `input` and `tree` (built over `input`) outlive this.
  // `falloff` (mesh units, >= 0): see quadric_near; 0 weighs all planes equally.
  SurfaceFit(const TriangleMesh& input, const AabbTree& tree, double falloff = 0);

  // The planes of the input triangle T closest to x and of every triangle
  // sharing a corner with T, as their weighted mean quadric: T weighs 1, a
  // neighbour at distance d from x (T at d0) exp(-(d^2 - d0^2) / falloff^2),
  // all 1 when falloff is 0 (seed 002). Equal weights pull x off the surface
  // where the input's facets are coarse and curved (the mean of tangent planes
  // lies outside a convex part); the falloff keeps the neighbours for x near
  // T's edges and corners only. Zero quadric for an empty input. Also returns
  // the closest point. `hint`: an input triangle near x (e.g. the closest
  // one to x's last position) or kNoHint; any hint gives the same result,
  // a near one only sooner (its distance bounds the search).
  static constexpr uint32_t kNoHint = UINT32_MAX;
  Quadric quadric_near(const Vec3& x, ClosestPoint* closest = nullptr,
                       uint32_t hint = kNoHint) const;
  const AabbTree& tree() const { return tree_; }

 private:
  ClosestPoint closest(const Vec3& x, uint32_t hint) const;

  const TriangleMesh& input_;
  const AabbTree& tree_;
  double falloff2_ = 0;
  VertexFaces around_;
  std::vector<Eigen::Vector4d> planes_;  // unit normal, offset; zero for a degenerate face
};

}  // namespace nonobtuse
