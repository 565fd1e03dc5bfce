// Gauss-Seidel sweeps over a mesh's vertices on several threads, with the
// sequential sweep's result. In such a sweep each vertex's step reads its
// one-ring as the steps before it left it and writes only its own vertex
// (relaxation, deform-to-fit). Put each vertex one level above every ring
// vertex before it in the order: the vertices of a level share no edge, so
// a level can run at once, and each step still sees its ring exactly as the
// sequential sweep would. Run the levels with parallel_levels.
#pragma once

#include "mesh/openmesh_convert.h"
#include "parallel/parallel_for.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

// The levels of a sweep over `order` (distinct vertex indices): `items`
// receives positions in `order`, level by level, and `level_begin` where each
// level starts in `items`. On one thread, or where the levels average fewer
// than `min_level_size` vertices (each level costs the threads a wait), one
// level in order: the sequential sweep itself. Returns the threads the levels
// may use (1 for the sequential sweep).
Parallelism ring_sweep_levels(const TriMesh& mesh, const std::vector<uint32_t>& order,
                              Parallelism parallelism, size_t min_level_size,
                              std::vector<uint32_t>& items, std::vector<size_t>& level_begin);

}  // namespace nonobtuse
