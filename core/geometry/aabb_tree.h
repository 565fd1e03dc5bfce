// A compact bounding-volume hierarchy over a flat copy of a triangle mesh, for
// exact closest-point queries: the Hausdorff measure of core/quality and the
// projection onto the input surface of the remeshers both use it.
#pragma once

#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"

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

// Where a closest point lies on its triangle, read off its barycentric weights (one within 1e-7
// of 0 counts as 0): inside (also for the degenerate all-zero case), on the edge from corner `a`
// to corner `b` (the third weight 0), or at corner `a` (the other two 0).
struct TrianglePart {
  enum Kind { kInside, kEdge, kCorner } kind = kInside;
  int a = 0, b = 0;
};
TrianglePart triangle_part(const Vec3& barycentric);

class AabbTree {
 public:
  AabbTree() = default;
  // Copies the triangles' corner positions; `mesh` may be destroyed afterwards.
  // Degenerate triangles are kept (their closest point is still exact).
  // With two threads or more (`parallelism`) the root's two subtrees are built at once, giving the
  // same tree as one thread does.
  explicit AabbTree(const TriangleMesh& mesh, Parallelism parallelism = {});
  // Same tree, with a label per triangle (labels[i] for mesh triangle i, e.g. its attribute
  // chart) that closest_point_labelled() can restrict a query to: one tree then answers for
  // every label as separate trees of each label's triangles would (up to which of several
  // equally close triangles is returned). Unlabelled queries are those of the tree without.
  AabbTree(const TriangleMesh& mesh, const std::vector<uint32_t>& labels,
           Parallelism parallelism = {});

  bool empty() const { return triangles_.empty(); }
  size_t size() const { return triangles_.size(); }

  // Exact closest point on the whole surface; sqr_distance = infinity if empty().
  // Known slow case: long needles crossing the model diagonally (e.g. a fan of
  // thousands around one vertex) have large overlapping boxes, so queries among
  // them test most of those triangles.
  // Queries are const and allocate nothing: any number of threads may share a tree.
  // O(log F) for a query near the surface, about 1 µs on 100k faces.
  ClosestPoint closest_point(const Vec3& query) const;
  // Same, but only triangles closer than sqrt(max_sqr_distance) are considered;
  // returns sqr_distance = infinity when there is none. A good bound makes
  // coherent queries much faster: e.g. the previous query's distance plus the
  // step, or (tighter) the distance to the previous answer's triangle, slightly
  // widened (x (1 + 1e-12)) so that rounding cannot exclude the answer itself.
  ClosestPoint closest_point(const Vec3& query, double max_sqr_distance) const;
  // True if some triangle is within sqrt(max_sqr_distance) of the query:
  // stops at the first one found (much cheaper than the closest point).
  bool any_within(const Vec3& query, double max_sqr_distance) const;
  // closest_point(query, max_sqr_distance) among the triangles labelled `label` alone.
  // Subtrees of other labels only are skipped whole. \pre built with labels.
  ClosestPoint closest_point_labelled(
      const Vec3& query, uint32_t label,
      double max_sqr_distance = std::numeric_limits<double>::infinity()) const;
  // any_within(query, max_sqr_distance) among the triangles not labelled `label`: e.g. whether
  // a point's closest triangles all have one label. \pre built with labels.
  bool any_other_label_within(const Vec3& query, uint32_t label, double max_sqr_distance) const;

 private:
  // An inner node holds the boxes of both children, so that one cache line
  // decides which to visit. Boxes are floats relative to origin_, rounded outwards.
  struct alignas(64) Node {
    float lo[3][2], hi[3][2];  // [axis][child]
    uint32_t child[2];         // inner child: node index; leaf child: first triangle
    uint8_t count[2];          // 0 for an inner child, else the leaf's triangle count
    uint16_t label[2];         // the label of all the child's triangles, or kMixedLabel
  };
  static constexpr uint16_t kMixedLabel = 0xffff;  // also every label >= it
  // A triangle with everything that does not depend on the query precomputed.
  struct Tri {
    Vec3 a, b, c;
    Vec3 n;                          // (b - a) x (c - a)
    double ab2, ac2, ab_ac, inv_n2;  // |ab|^2, |ac|^2, ab . ac, 1 / |n|^2
    uint32_t id;                     // index in the mesh
    bool is_degenerate;              // (numerically) zero area: measured by its edges
  };
  struct Range {
    uint32_t index;  // node index, or first triangle of a leaf
    uint32_t count;  // 0 for a node
  };
  struct Builder;
  // closest_point, or with kAnyWithin the first triangle within the bound.
  // Which triangles a search considers.
  enum class Filter { kAll, kLabel, kOtherLabels };
  // With kLabel, among the triangles labelled `label` alone; with kOtherLabels, the others.
  template <bool kAnyWithin, Filter kFilter = Filter::kAll>
  ClosestPoint search(const Vec3& query, double max_sqr_distance, uint32_t label = 0) const;

  std::vector<Tri> triangles_;
  std::vector<Node> nodes_;
  std::vector<uint32_t> labels_;  // per entry of triangles_ (empty without labels)
  Range root_{0, 0};
  Vec3 origin_{0, 0, 0};                      // centre of the root box
  Vec3 root_lo_{0, 0, 0}, root_hi_{0, 0, 0};  // root box, relative to origin_
};

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5); also returns its barycentric coordinates (weights of a, b, c).
// Zero-area triangles (repeated vertices, collinear corners, or a height below
// ~1.5e-8 of the longest edge) are measured as the union of their three edges:
// the result is finite and exact up to that height.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               Vec3* barycentric = nullptr);

}  // namespace nonobtuse
