// Inside/outside classification of a regular grid by the generalized winding
// number: the first stage of the `guaranteed` method, whose grid
// extract_midpoint_surface() turns into the initial mesh.
#pragma once

#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/stage_reports.h"  // InsideOutsideReport
#include "remesh/guaranteed/voxel_grid.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

struct InsideOutsideOptions {
  double cell_size = 0.01;          // cube edge h: fraction of the bbox diagonal, > 0; default 1%
  bool absolute_cell_size = false;  // true: cell_size is in mesh units
  int padding = 2;                  // outside layers of cells around the bbox, >= 1; default 2
  // Winding number >= this is inside, in (-1, 1); default 0.5 (closed parts).
  // A lone open sheet separates its sides around 0 (winding_jump_centre).
  double threshold = 0.5;
  // Re-orient faces against the majority of their edge-connected patch
  // (and everything if the whole input is inside out) before measuring; default on.
  bool repair_orientation = true;
  // Far-field ratio β: a BVH cluster of radius r is one first-order expansion
  // for samples farther than β r from its centre, >= 1; larger is slower and
  // more accurate (max error ~0.02 at 2.5 on the shared meshes); default 2.5
  double far_field_ratio = 2.5;
  // Snap h and the origin to multiples of a power of two so that every grid
  // point and cube-edge midpoint is exactly a float32 (what glTF stores) and
  // differences of them multiply exactly in double: the midpoint surface's
  // angles then survive storage exactly (its right angles stay 90°). Moves
  // the grid by ~1e-7 of its extent at most; default off.
  bool float_exact = false;
  size_t max_samples = 100'000'000;  // hard limit; beyond it h grows (with a warning); default 1e8
};

// Samples a grid of cube size h over the input's bounding box (of the
// vertices faces use), padded by `padding` cells on every side and centred on
// the box (shifted by ~2% of a cell so that samples miss flat faces through
// its centre or at whole cells from it), and marks each sample inside when the generalized winding
// number of the input there is >= threshold (Jacobson et al. 2013).
//
// Robustness. The winding number jumps by exactly 1 across every face and is
// otherwise smooth, so duplicated faces (w = 2 inside) change nothing, holes
// much smaller than h are bridged as if capped by a minimal surface (w ~ 1
// inside the hole's cap, falling to 0.5 only within about the hole's size of
// its centre), and repaired flipped faces change nothing. Without repair, a
// flipped face inverts the side of samples closer to it than about its size.
// Open meshes: a hole is closed where more of the surface surrounds a sample
// than not (w >= 0.5), i.e. small and medium holes are capped (the bunny's
// base is); a surface that encloses little (a single sheet, a hemisphere)
// gives a nearly empty grid, and report.open_edges says how open the input was
// so the caller can refuse such input.
//
// Cost. A BVH over the faces carries each cluster's dipole and first moment
// (Barill et al. 2018, order 1), so one winding number costs O(log F)
// far-field terms plus the exact solid angles of the O(1) faces near the
// sample (~10 us on the 70k-face bunny). Few samples need one:
//  - an octree over the grid fills every block that no face's bounding box
//    touches and whose 8 corners and centre agree (margin 0.25) from those 9
//    values: the winding number is harmonic there and, for closed input,
//    constant;
//  - next to the surface, a sample is derived from a known neighbour: plus
//    the exact jump (+-1 per face crossed by the grid edge between them, from
//    a BVH ray query), plus the change of the smooth part, which is 0 for
//    closed input and otherwise bounded by the Biot-Savart field of the open
//    edges; the bound accumulates along the chain, and the sample is
//    evaluated instead when the chain's bound exceeds 0.2, when it could put
//    the sample on the other side of the threshold, or when the grid edge
//    passes within 1e-9 of the diagonal of a face's edge or plane.
// Total O(F log F + S_near (log F + C) + E log F): S_near samples next to the
// surface (~ area / h^2), C open-edge clusters of 16 near the sample, and E
// evaluations (the octree's block corners, plus one per ~10 near samples on
// open input). Measured on one core: a 200^3 grid on the open 70k-face bunny
// in ~1.2 s (120k evaluations, 350k propagated; 0.15 s more to extract);
// closed 5-20k-face meshes at 150-220^3 in ~0.3 s. Memory: 8 bytes per
// sample while running, 1 in the result.
//
// Empty input gives an empty grid (all dims 0). \pre finite positions,
// indices in range; options in range (asserted).
VoxelGrid classify_inside_outside(const TriangleMesh& mesh,
                                  const InsideOutsideOptions& options = {},
                                  InsideOutsideReport* report = nullptr);

// Flips faces so that each patch of faces joined through two-face edges is
// consistently oriented, following the majority of the patch by area; then
// flips everything if the total signed volume is negative. Non-manifold edges
// separate patches; a non-orientable patch keeps its spanning-tree orientation.
// Returns the number of faces flipped. O(F log F).
size_t repair_orientation(TriangleMesh& mesh);

// The generalized winding number of `mesh` at any point (a BVH with dipole
// far field, as in classify_inside_outside). Thread-safe queries; the mesh
// may be destroyed after construction.
class WindingNumber {
 public:
  explicit WindingNumber(const TriangleMesh& mesh, double far_field_ratio = 2.5);
  double operator()(const Vec3& q) const;
  // w[i] for q[i], i < n, with one traversal: cheaper than n calls when the
  // points are close together (e.g. the 8 corners of a grid cube).
  void evaluate(const Vec3* q, size_t n, double* w) const;
  // True if no face's bounding box meets the box [lo, hi].
  bool box_is_empty(const Vec3& lo, const Vec3& hi) const;

  // The jump of the winding number from p to p + length * e_axis (length > 0)
  // across the faces this axis-parallel segment crosses: +1 per face entered
  // from its front, -1 per face left through its front. False when the
  // segment passes within `tolerance` (a length) of a face's edge or corner
  // or ends within it of a face's plane, where the count is not decidable.
  bool jump(const Vec3& p, int axis, double length, double tolerance, int* jump) const;
  // Upper bound on how much the smooth (non-jump) part of the winding number
  // changes along that segment: the winding number's gradient off the faces
  // is the Biot-Savart field of the open edges, |grad w| <= sum |e| / (4 pi d_e^2).
  // 0 for closed input; infinity next to an open edge.
  double smooth_change_bound(const Vec3& p, int axis, double length) const;
  // The same, or infinity as soon as `rejects(b)` holds for the bound b of the terms summed so
  // far: for a test that can only turn true as the bound grows, the same verdict, without the
  // rest of the sum where it rejects (nearly all derivations next to open edges). Defined in
  // inside_outside.cpp, its only user.
  template <class Rejects>
  double smooth_change_bound_unless(const Vec3& p, int axis, double length,
                                    const Rejects& rejects) const;
  size_t open_edges() const { return open_.size(); }

 private:
  struct Node {
    Vec3 lo, hi;                    // bounding box of the faces' corners
    Vec3 centre;                    // area-weighted centroid
    Vec3 area_normal;               // sum of 0.5 (b - a) x (c - a)
    double moment[9] = {};          // sum of area normal n (x) (x - centre) over faces, row-major
    double radius = 0;              // max distance from centre to a corner
    uint32_t first = 0, count = 0;  // leaf: faces [first, first + count); inner: count = 0
    uint32_t child[2] = {0, 0};
  };
  struct Face {
    Vec3 a, b, c;
    Vec3 centroid, area_normal;  // 0.5 (b - a) x (c - a)
    double radius2 = 0;          // squared distance from centroid to the farthest corner
  };
  struct OpenEdge {
    Vec3 a, b;
    double weight;  // length times the unbalanced multiplicity
  };
  struct OpenCluster {  // consecutive open edges [first, first + count)
    Vec3 centre;
    double radius = 0, weight = 0;
    uint32_t first = 0, count = 0;
  };
  // Construction, in order: the open edges (faces that do not cancel) and
  // their clusters, the BVH over the faces (returns the face order it
  // sorted them into, which faces_ then follows), and each node's far field.
  void collect_open_edges(const TriangleMesh& mesh);
  void cluster_open_edges();
  std::vector<uint32_t> build_hierarchy(const std::vector<Vec3>& centroid);
  void summarise_nodes();

  std::vector<Node> nodes_;
  std::vector<Face> faces_;
  std::vector<OpenEdge> open_;
  std::vector<OpenCluster> open_clusters_;
  double far_field_ratio_;
};

// Reference: the sum of all faces' exact solid angles / 4 pi. O(F).
double winding_number_brute_force(const TriangleMesh& mesh, const Vec3& q);

}  // namespace nonobtuse
