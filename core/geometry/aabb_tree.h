// A compact bounding-volume hierarchy over a flat copy of a triangle mesh, for
// exact closest-point queries: the Hausdorff measure of core/quality and the
// projection onto the input surface of the remeshers both use it.
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstdint>
#include <limits>
#include <vector>

namespace nonobtuse {

struct ClosestPoint {
  Vec3 point{0, 0, 0};    // closest point on the surface
  uint32_t triangle = 0;  // index into the mesh's triangles
  double sqr_distance = std::numeric_limits<double>::infinity();
  Vec3 barycentric{0, 0, 0};  // of `point` in that triangle
};

class AabbTree {
 public:
  AabbTree() = default;
  // Copies the triangles' corner positions; `mesh` may be destroyed afterwards.
  // Degenerate triangles are kept (their closest point is still exact).
  explicit AabbTree(const TriangleMesh& mesh);

  bool empty() const { return triangles_.empty(); }
  size_t size() const { return triangles_.size(); }

  // Exact closest point on the whole surface. \pre !empty().
  ClosestPoint closest_point(const Vec3& query) const;
  // Same, but only triangles closer than sqrt(max_sqr_distance) are considered;
  // returns sqr_distance = infinity when there is none. A good bound (e.g. the
  // previous query's distance plus the step) makes coherent queries much faster.
  ClosestPoint closest_point(const Vec3& query, double max_sqr_distance) const;

 private:
  struct Node {
    Vec3 lo, hi;         // box
    uint32_t first = 0;  // leaf: first triangle; inner: index of the right child
    uint32_t count = 0;  // leaf: number of triangles; inner: 0 (left child is next)
  };
  struct Tri {
    Vec3 a, b, c;
    uint32_t id;
    bool is_degenerate;  // (numerically) zero area: measured against its edges instead
  };
  uint32_t build(std::vector<uint32_t>& order, const std::vector<Vec3>& centroids, uint32_t begin,
                 uint32_t end);

  std::vector<Tri> triangles_;
  std::vector<Node> nodes_;
};

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5); also returns its barycentric coordinates (weights of a, b, c).
// Zero-area triangles (repeated vertices, collinear corners, or a height below
// ~1.5e-8 of the longest edge) are measured as the union of their three edges:
// the result is finite and exact up to that height.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               Vec3* barycentric = nullptr);

}  // namespace nonobtuse
