// The fitting term of the guaranteed method's vertex moves (seed 002): the
// quadric of the input planes around the input triangle closest to a point,
// shared by deform-to-fit and the nonobtuse decimation.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/triangle_mesh.h"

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
  SurfaceFit(const TriangleMesh& input, const AabbTree& tree);

  // The planes of the input triangle T closest to x and of every triangle
  // sharing a corner with T, equally weighted, as their mean quadric. Zero
  // quadric for an empty input. Also returns the closest point.
  Quadric quadric_near(const Vec3& x, ClosestPoint* closest = nullptr) const;
  const AabbTree& tree() const { return tree_; }

 private:
  const TriangleMesh& input_;
  const AabbTree& tree_;
  std::vector<uint32_t> first_face_;  // CSR: faces of vertex i are faces_[first_face_[i] .. [i+1])
  std::vector<uint32_t> faces_;
  std::vector<Eigen::Vector4d> planes_;  // unit normal, offset; zero for a degenerate face
};

}  // namespace nonobtuse
