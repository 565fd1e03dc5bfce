// The boundary of an open output (issue 17): cut_to_input (open_surface.h)
// leaves it along midpoint-surface edges up to about a cell inside the
// input's boundary; here each boundary vertex moves towards the input's
// boundary curves inside the feasible region of its open fan, as every
// other move of the method, so the bound holds after each move. Where moves
// cannot get there, boundary_growth.h merges and grows.
#pragma once

#include "mesh/openmesh_convert.h"
#include "remesh/guaranteed/open_surface.h"
#include "remesh/guaranteed/ring_check.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace nonobtuse {

// The neighbours of boundary vertex v from one boundary neighbour to the
// other, consecutive ones sharing a face: the open fan fan_move_ok checks.
// False where v's fan is not one open run (v interior, or pinched).
bool open_fan(const TriMesh& mesh, TriMesh::VertexHandle v, std::vector<Vec3>& ring);

// Corners of the input's boundary curves: vertices where the curve turns by
// more than min_turn_deg, measured between the points `scale` back and ahead
// along it (so that a scan's jagged boundary has none at the grid's scale),
// the sharpest within that reach. Vertices where boundary curves meet are
// not corners: a repaired input has them where its parts were cut apart.
std::vector<Vec3> boundary_corners(const TriangleMesh& input, const BoundaryCurves& curves,
                                   double scale, double min_turn_deg);

// Output boundary vertex -> the input corner it goes to: each corner to the
// nearest boundary vertex within `radius`, a vertex to its nearest corner.
using CornerTargets = std::unordered_map<uint32_t, Vec3>;
CornerTargets match_corners(const TriMesh& mesh, const std::vector<Vec3>& corners, double radius);

// One pass over the boundary vertices: each moves to the point of its
// feasible region closest to its target, its corner in `corners` or else its
// closest point on `curves` (backing off along the step when the float32
// check refuses it). Returns the moves made; `touched` (if given) receives
// the moved vertices and their neighbours, whose interior fit the move
// changed.
size_t fit_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                    std::vector<uint32_t>* touched = nullptr,
                    const CornerTargets* corners = nullptr);

// Boundary vertices that stick out beyond the input (farther than
// `min_distance` from its surface: over a hole, past a sheet's edge), where
// no move within the bound reaches the curve (an ear's apex cannot join its
// base on it), lose their fan of at most 3 faces when that leaves the mesh
// a 2-manifold with no vertex lost but theirs: removing faces keeps every
// angle. Returns the faces removed; unreferenced vertices stay.
size_t trim_protruding(TriangleMesh& mesh, const AabbTree& input_tree, double min_distance);

// Whether `cp`, a closest point on `out` (from_openmesh_keeping_indices of
// `mesh`), lies on a boundary edge or vertex of `mesh`: an input point
// missed there is the boundary fit's to reach, and pulling or raising
// interior vertices towards it only leaves cones.
bool on_mesh_boundary(const TriMesh& mesh, const TriangleMesh& out, const ClosestPoint& cp);

// Distance of the output's boundary vertices to `curves`, into the report's
// boundary fields (vertices, max and mean distance).
void measure_boundary(const TriMesh& mesh, const BoundaryCurves& curves, OpenSurfaceReport& r);

}  // namespace nonobtuse
