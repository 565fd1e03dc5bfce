// Where boundary moves (boundary_fit.h) cannot reach the input's boundary
// curves (the cut took a row too many, an ear or a notch jams a fan), the
// open output's boundary changes shape instead: vertices merge and
// triangles grow, each new or changed triangle checked in bound as stored,
// as every other step of the guaranteed method.
#pragma once

#include "remesh/guaranteed/boundary_fit.h"

#include <cstdint>
#include <vector>

namespace nonobtuse {

// Boundary vertices the fit leaves farther than `min_distance` from `curves`
// (an ear's apex, a notch whose fan cannot straighten inside the bound)
// merge with a boundary neighbour, placed where the merged fan stays in
// bound, when that brings the boundary closer to the curves: the farthest of
// the boundary vertices and edge midpoints involved, and of the curve points
// they stood for, from the other side, gets smaller. Returns the collapses;
// `touched` as for fit_boundary. Deleted elements stay marked.
size_t collapse_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                         double min_distance, std::vector<uint32_t>* touched = nullptr);

// Where the boundary lies inside the input's boundary curves by more than
// `min_distance` (the cut took a row too many, the fit cannot stretch the
// fan that far), it grows: a notch vertex whose boundary neighbours can
// close over it gets the triangle between them, and a boundary edge gets an
// ear whose apex lies towards the curve. Each new triangle is in bound,
// turns by at most 60° from its neighbour, leaves every fan angle sum below
// a full turn, and brings the boundary closer to the curves. Returns the
// triangles added; `touched` as for fit_boundary.
// An ear may also have its apex on one of `corners` (the input corners no
// output vertex reached) within two cells of its edge. A notch's ends may
// slide along the curve to close it, but not the vertices `pinned` to a
// corner.
size_t extend_boundary(TriMesh& mesh, const BoundaryCurves& curves, const RingCheckOptions& bound,
                       double min_distance, std::vector<uint32_t>* touched = nullptr,
                       const std::vector<Vec3>& corners = {},
                       const CornerTargets* pinned = nullptr);

}  // namespace nonobtuse
