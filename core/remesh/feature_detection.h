// Sharp features and boundaries as constrained curves: which edges a remesher
// must keep (never flip, split only along themselves, collapse only along
// themselves), how they chain into curves between corners, and where a vertex
// on such a curve projects back onto the input's curve.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

namespace nonobtuse {

inline constexpr int32_t kNoCurve = -1;

struct FeatureOptions {
  // Degrees in [0, 180], default 60: an interior edge whose two face normals
  // differ by more than this is a feature edge; 180 disables feature edges.
  double feature_angle_deg = 60;
  // Mesh units, >= 0, default 0 (keep all): a feature curve shorter than this
  // that ends freely (a vertex with no other constrained edge) or closes on
  // itself is dropped, repeatedly, so that scan noise does not pin slivers.
  // Boundary curves are never dropped.
  double min_curve_length = 0;
  // Degrees in [0, 180], default 60: where a curve turns by more than this at
  // a vertex, the vertex is a corner (its two edges start two curves), so a
  // remesher keeps the bend instead of sliding the vertex off it.
  double corner_angle_deg = 60;
  // Edges to keep as curves whatever their dihedral angle, never pruned: where
  // the input's attributes jump (UV seams, hard normal edges), so that output
  // edges follow them and every output face lies in one chart. An edge is found
  // by its two end positions (equal as mesh/weld.h compares points); segments
  // that match no edge are ignored.
  std::span<const Segment> seams = {};
};

// The constrained edges of one mesh, chained into curves. A curve is a maximal
// chain of constrained edges (feature or boundary) whose inner vertices have
// exactly two constrained edges and no sharp bend; it ends at corners or
// closes on itself.
struct FeatureSet {
  std::vector<int32_t> edge_curve;  // per edge index of the mesh: curve id, or kNoCurve
  size_t curves = 0;                // curve ids are 0 .. curves-1
  size_t feature_edges = 0;         // interior edges over the feature angle, kept
  size_t pruned_edges = 0;          // over the angle but on a curve dropped as too short
  size_t boundary_edges = 0;        // every boundary edge is constrained
  size_t seam_edges = 0;            // interior, under the angle, kept as FeatureOptions::seams
  size_t corners = 0;  // vertices with 1 or >= 3 constrained edges, or where a curve bends
  std::vector<uint8_t> vertex_is_corner;  // per vertex index: 1 for those corners
};

// Marks the feature and boundary edges of `mesh` and chains them into curves,
// in a deterministic order (by vertex, then edge index). An edge next to a
// zero-area face has no defined dihedral angle and is never a feature edge.
// \pre mesh has no deleted elements. Throws std::invalid_argument if an option
// is out of range.
FeatureSet detect_features(const TriMesh& mesh, const FeatureOptions& options = {});

// Closest points on the curves of the mesh the FeatureSet was detected on (the
// remesher's input): each curve's segments are kept in their own tree, so a
// vertex on curve c never snaps to a neighbouring curve at a corner.
class CurveProjector {
 public:
  CurveProjector() = default;
  // Copies the segments; `mesh` may change or be destroyed afterwards.
  CurveProjector(const TriMesh& mesh, const FeatureSet& features);

  size_t curves() const { return trees_.size(); }
  // Closest point to q on curve `curve`. \pre 0 <= curve < curves().
  Vec3 closest_point(int32_t curve, const Vec3& q) const;

 private:
  std::vector<AabbTree> trees_;
};

std::ostream& operator<<(std::ostream& os, const FeatureSet& f);

}  // namespace nonobtuse
