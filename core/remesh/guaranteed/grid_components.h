// Parts about a cell thick fall apart on the grid in two ways the input does
// not have: a finger sampled inside only at its tip becomes a floating
// piece (an inside component of its own), and a pocket whose mouth is
// narrower than a cell (a nostril, a mouth under a lip) becomes a sealed
// void (an outside component cut off from the exterior). Either is a
// surface component the input does not have, spanning air or cutting off
// what lies beyond, and no vertex move can undo it. Each extra piece is
// joined to the body through the outside samples nearest the input, each
// extra void opened to the exterior through the inside samples nearest it:
// the shortest such chain of a few samples. A joined piece that still
// touches the body across cube edges elsewhere (a rim one sample thick along
// its length) gets an elbow sample at each such diagonal too: the table
// would cut it, and the surface would run through the material between.
#pragma once

#include "geometry/aabb_tree.h"
#include "remesh/guaranteed/stage_reports.h"  // GridComponentReport
#include "remesh/guaranteed/voxel_grid.h"

#include <cstddef>

namespace nonobtuse {

struct GridComponentOptions {
  int max_chain = 3;  // samples flipped per join or opening at most, >= 1; default 3
};

// Joins or opens, smallest first, the components of `grid` beyond the
// `input_components` of the input (a closed surface with that many
// components, `input_tree` built over it; the largest piece always stays).
// Returns the samples flipped; 0 leaves the grid unchanged.
size_t repair_grid_components(VoxelGrid& grid, const AabbTree& input_tree, size_t input_components,
                              const GridComponentOptions& options = {},
                              GridComponentReport* report = nullptr);

}  // namespace nonobtuse
