// Uniform subdivision of every face into n x n similar faces: the exact
// refinement (every new vertex on the input's own faces) that lets a remesher
// start from edges near its target length instead of bisecting a coarse mesh
// down to it.
#pragma once

#include "mesh/openmesh_convert.h"

#include <cstdint>
#include <vector>

namespace nonobtuse {

struct Subdivision {
  TriMesh mesh;
  // For each edge of `mesh`, the edge of the input it lies on, or -1 for an
  // edge inside an input face.
  std::vector<int32_t> parent_edge;
};

// Splits each edge of `mesh` into n equal parts and each face into the n^2
// faces of its barycentric grid, oriented as the face. Vertices, edges and
// faces are numbered in the order the input's faces first reach them, so
// that elements close on the surface are close in memory (the input's own
// vertices included: a vertex first reached by a late face comes late).
// \pre n >= 1; no deleted elements.
Subdivision subdivide_uniformly(const TriMesh& mesh, int n);

}  // namespace nonobtuse
