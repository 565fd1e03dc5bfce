// Sharp features for the guaranteed method (seed 001, Section 4): the
// midpoint surface rounds the input's creases off at the grid's scale, so
// output vertices next to an input feature curve are matched to it and
// deform-to-fit pulls them onto it (corners onto the corner point), each
// move still inside its feasible region.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "remesh/feature_detection.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace nonobtuse {

class FeatureSnapping {
 public:
  // Detects the feature curves of `input` (dihedral angle over
  // feature_angle_deg, and the attribute seams; boundaries do not count: they
  // are fitted on their own). Input OpenMesh cannot represent (non-manifold)
  // gets no features.
  FeatureSnapping(const TriangleMesh& input, double feature_angle_deg,
                  std::span<const Segment> seams = {});
  ~FeatureSnapping();

  size_t feature_edges() const { return feature_edges_; }
  size_t corners() const { return corner_points_.size(); }

  // Matches vertices of `mesh` to the input's corners (the nearest vertex
  // within `radius`), then to its curves (the nearest vertex of every sample
  // `spacing` apart along each curve, within `radius`), each vertex once.
  // Returns the number of vertices matched.
  size_t match(const TriMesh& mesh, double spacing, double radius);
  // The vertices the last match() matched, in increasing order.
  std::vector<uint32_t> matched() const;

  // Where matched vertex v at x should go: the corner, or the closest point
  // of its curve. False for an unmatched vertex.
  bool target(int vertex, const Vec3& x, Vec3* point) const;

 private:
  struct CurveSegment {
    Vec3 a, b;
    int32_t curve;
  };
  size_t feature_edges_ = 0;
  std::vector<CurveSegment> segments_;
  std::vector<Vec3> corner_points_;
  std::unique_ptr<CurveProjector> curves_;
  std::vector<int32_t> match_;  // per vertex: curve id, -2 - corner index, or kNoCurve
};

}  // namespace nonobtuse
