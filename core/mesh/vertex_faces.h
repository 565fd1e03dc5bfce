// The faces around each vertex of an indexed mesh, in compressed rows.
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstdint>
#include <vector>

namespace nonobtuse {

struct VertexFaces {
  // Faces of vertex v: faces[first[v]] .. faces[first[v + 1] - 1], in
  // increasing order; a face repeating a vertex is listed that many times.
  std::vector<uint32_t> first;
  std::vector<uint32_t> faces;
};

// \pre every index < mesh.positions.size().
VertexFaces vertex_faces(const TriangleMesh& mesh);

}  // namespace nonobtuse
