// The input's orientation around a point, for the local method's repairs
// (internal to local_remeshing.cpp): what a face folded over is turned back
// towards.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/triangle_mesh.h"
#include "mesh/vertex_faces.h"

#include <cstdint>
#include <vector>

namespace nonobtuse::local {

// The input's orientation around a point, at the scale of the target
// length: the area-weighted normal of the input faces near the closest one
// (those sharing a vertex with it, and outwards while a vertex is within
// `radius` of its centroid), computed per input face when first asked. A
// scan's sub-length folds (a 177.6° sliver standing across a 0.02 L step of
// the bunny) weigh nothing in it. References `input` and `surface` (a tree
// over it), which must outlive it.
class InputOrientation {
 public:
  InputOrientation(const TriangleMesh& input, const AabbTree& surface, double radius)
      : input_(input), surface_(surface), radius2_(radius * radius) {}

  // The unit orientation near p, or (0, 0, 0) where the input has none at
  // this scale (across a crease, around a thin part).
  Vec3 normal_near(const Vec3& p);

 private:
  void build();
  Vec3 smoothed(uint32_t t);

  const TriangleMesh& input_;
  const AabbTree& surface_;
  const double radius2_;
  VertexFaces around_;
  std::vector<uint32_t> queue_;  // the BFS
  std::vector<Vec3> normal_;
  std::vector<uint8_t> known_;
  std::vector<uint32_t> face_seen_, vertex_seen_;
  uint32_t stamp_ = 0;
};

}  // namespace nonobtuse::local
