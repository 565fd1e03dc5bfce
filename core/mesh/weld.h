// Welding vertices that share a position: glTF splits vertices at attribute seams (UVs,
// normals) and STL stores every corner separately, but remeshing needs one vertex per surface
// point to see the topology. Every reader that welds uses this rule, so one surface welds to the
// same mesh whatever its container.
//
// The rule: two positions are one point when their coordinates compare equal, which is bitwise
// equality except that +0.0 and -0.0 are the same point. The first occurrence's position (its
// bits, so possibly -0.0) is kept, and welded vertices are numbered in first-seen order.
// \pre finite coordinates (the readers refuse NaN and Inf before welding).
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstddef>
#include <cstdint>
#include <memory>

namespace nonobtuse {

// Merges vertices with equal coordinates in first-seen order (unreferenced vertices included).
TriangleMesh weld_by_position(const TriangleMesh& mesh);

// The same rule for readers that meet positions one at a time (STL's corners), without first
// building the unwelded soup.
class PositionWelder {
 public:
  // Welded positions are appended to `positions`, which must outlive the welder and start empty.
  explicit PositionWelder(std::vector<Vec3>& positions);
  ~PositionWelder();
  PositionWelder(const PositionWelder&) = delete;
  PositionWelder& operator=(const PositionWelder&) = delete;

  // Expects about `n` distinct positions.
  void reserve(size_t n);
  // The index of `p`'s point, appending `p` when the point is new. Indices are uint32: a caller
  // that may meet 2^32 points checks positions.size() after each add.
  uint32_t add(const Vec3& p);

 private:
  class Index;  // the hash map from point to index
  std::unique_ptr<Index> index_;
  std::vector<Vec3>& positions_;
};

}  // namespace nonobtuse
