// The local method's fallback refinement (internal to local_remeshing.cpp):
// once the repair rounds stall with faces left over θmax, the region around
// them is subdivided, so that the next rounds have vertices to work with
// where the stalled ones had none (a cube's face of two right triangles
// between four fixed corners; a part thinner than the target edge).
#pragma once

#include "mesh/openmesh_convert.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse::local {

// Splits every edge of the faces at the vertices of `faces` at its midpoint
// and flips the edges a split draws towards an old vertex wherever the flip
// joins two new vertices: each face of that region becomes four similar ones
// (no angle changes, but where a curve's
// midpoint goes onto the curve), and a face next to it with one or two edges split
// becomes two or three, as red-green refinement closes a region. Curves
// (e:curve) stay on both halves of a split curve edge. Returns the number of
// edges split. \pre the mesh has status flags, and no deleted elements are
// referenced by `faces`.
size_t refine_around(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                     const CurveProjector& curves, const std::vector<OpenMesh::FaceHandle>& faces);

// Splits the longest edge of each of `faces` at its midpoint, the new vertex
// joined to the vertices opposite it (bisection): the largest angle is cut
// in two, which a vertex on a straight stretch of boundary with two faces
// (one of them >= 90° wherever it moves) needs, where similar children
// (refine_around) keep it whole. Returns the number of edges split.
size_t bisect_longest(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                      const CurveProjector& curves, const std::vector<OpenMesh::FaceHandle>& faces);

}  // namespace nonobtuse::local
