// Open input for the guaranteed method (issue 17): the midpoint surface of a
// winding-number grid is always closed, so an open input's surface is
// extracted where its winding number jumps across it, then cut back to the
// part that lies on the input. The midpoint surface's triangles keep their
// angles when neighbours are removed, so the cut surface is in bound as it
// stands; fit_boundary (boundary_fit.h) then moves its boundary onto the
// input's boundary curves.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/stage_reports.h"  // OpenSurfaceReport

#include <cstdint>
#include <vector>

namespace nonobtuse {

// Where the winding number of an open input separates its two sides. Across
// a surface it jumps by exactly 1, from c - 1/2 to c + 1/2, where c (the
// jump's centre) is 1/2 on a closed part, near 1/2 on a surface with small
// holes (the bunny), 0 on a lone flat sheet and about 0.25-0.35 on a
// hemisphere. Measured just off both sides of a spread of faces; the
// midpoint of the 10th and 90th percentiles of c, so that a grid threshold
// there keeps at least ~0.4 from either side almost everywhere. `spread`
// (if given) receives that percentile range: above ~0.6 some part of the
// input has no common threshold with the rest. Orientation is repaired on a
// copy first, as classify_inside_outside does. 0.5 for an empty input.
double winding_jump_centre(const TriangleMesh& input, double* spread = nullptr);

// The input's boundary edges (undirected edges with one face), as curves to
// measure and project onto.
class BoundaryCurves {
 public:
  explicit BoundaryCurves(const TriangleMesh& input);

  size_t edges() const { return edges_.size(); }
  // Sorted undirected edge keys, min * 2^32 + max.
  const std::vector<uint64_t>& edge_keys() const { return edges_; }
  size_t loops() const { return loops_; }
  bool is_boundary_vertex(uint32_t v) const { return v < vertex_.size() && vertex_[v]; }
  bool is_boundary_edge(uint32_t a, uint32_t b) const;
  // Closest point of the boundary curves to q (q itself when there are none);
  // `sqr_distance` (if given) its squared distance.
  Vec3 closest_point(const Vec3& q, double* sqr_distance = nullptr) const;
  // Distance from q to the curves (0 when there are none).
  double distance(const Vec3& q) const;

 private:
  std::vector<uint64_t> edges_;  // sorted keys min * 2^32 + max
  std::vector<uint8_t> vertex_;
  size_t loops_ = 0;
  AabbTree segments_;  // one degenerate triangle (a, b, b) per boundary edge
};

struct OpenCutOptions {
  double h = 1;               // the grid's cell size
  double max_distance = 1.5;  // cells: triangles whose centroid is farther from the input go
  double restore_within = 3;  // cells: see cut_to_input
};

// The part of `closed` (a closed midpoint surface) that lies on `input`: a
// triangle stays when its centroid is within max_distance of the input and
// its closest input point is not on the input's boundary (there it lies on
// the cap or the spanning surface the winding number adds beyond the
// boundary). A connected run of removed triangles none of which lies beyond
// the boundary and all within restore_within is a dropout on the input and
// comes back. Vertices where the kept triangles meet in several fans get
// their removed triangles back, so the result is a 2-manifold with
// boundary; unreferenced vertices are dropped.
TriangleMesh cut_to_input(const TriangleMesh& closed, const AabbTree& input_tree,
                          const TriangleMesh& input, const BoundaryCurves& curves,
                          const OpenCutOptions& options, OpenSurfaceReport* report = nullptr);

// Flips every triangle of `out` when most of its area faces away from the
// nearest input triangle's normal: the grid orients by its own repaired copy
// of the input, which may be the reverse of the caller's sheet.
bool orient_like_input(TriangleMesh& out, const TriangleMesh& input, const AabbTree& input_tree);

}  // namespace nonobtuse
