// Welding vertices that have bit-identical positions: glTF splits vertices at
// attribute seams (UVs, normals) and STL stores every corner separately, but
// remeshing needs one vertex per surface point to see the topology.
#pragma once

#include "mesh/triangle_mesh.h"

namespace nonobtuse {

// Merges vertices with exactly equal coordinates, keeping the first
// occurrence's position in first-seen order (unreferenced vertices included).
TriangleMesh weld_by_position(const TriangleMesh& mesh);

}  // namespace nonobtuse
