// Parts of the input thinner than a grid cell (fins, ears, tails, slots)
// can fall between the samples, so the midpoint surface misses them by whole
// cells and no vertex move can bring it back there. Every input point that
// the midpoint surface misses by more than a distance flips the sample
// nearest to it (an outside sample next to a thin fin becomes inside, an
// inside one in a thin slot outside), and the surface is extracted again.
#pragma once

#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "remesh/guaranteed/stage_reports.h"  // ThinPartReport
#include "remesh/guaranteed/voxel_grid.h"

#include <cstddef>
#include <vector>

namespace nonobtuse {

struct ThinPartOptions {
  // Input points farther than this from the surface flip their nearest
  // sample, as a multiple of the cell size h; default 0.75: a surface the
  // grid resolves is within about h / 2 of the midpoint surface.
  double max_distance_cells = 0.75;
  // Growth passes (each grows a part by at least one layer of samples
  // where points are still missed); default 4.
  int max_passes = 4;
  Parallelism parallelism = {};  // for the searches; the result is the same for any count
};

// Measures the input's points against `surface` (extracted from `grid`) and
// flips, in `grid`, the sample nearest to each point missed by more than the
// distance (each sample at most once, none outside the grid). Returns the
// number of flipped samples; 0 means the surface is unchanged. Their indices
// in grid.inside are appended to `flipped_samples` (if given): flipping them
// again undoes the recovery.
size_t recover_thin_parts(const TriangleMesh& input, const TriangleMesh& surface, VoxelGrid& grid,
                          const ThinPartOptions& options = {}, ThinPartReport* report = nullptr,
                          std::vector<size_t>* flipped_samples = nullptr);

}  // namespace nonobtuse
