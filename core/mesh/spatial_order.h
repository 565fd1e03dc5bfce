// Renumbering of a halfedge mesh in a space-filling-curve order, so that
// elements close on the surface are close in memory.
#pragma once

#include "mesh/openmesh_convert.h"

namespace nonobtuse {

// Renumbers the vertices in Morton (Z-curve) order of their positions, and
// edges and faces in the order of their lowest-numbered vertex; every
// property moves with its element. Splits append vertices at the end and
// garbage collection fills holes with the last elements, so after a pass
// over a large mesh neighbours lie megabytes apart: at a million faces the
// isotropic passes ran 3-5x slower than on the same mesh renumbered.
// Deterministic (ties keep their old order). \pre no deleted elements.
void reorder_spatially(TriMesh& mesh);

}  // namespace nonobtuse
