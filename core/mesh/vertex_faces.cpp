#include "mesh/vertex_faces.h"

namespace nonobtuse {

VertexFaces vertex_faces(const TriangleMesh& mesh) {
  const size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
  VertexFaces r;
  r.first.assign(nv + 1, 0);
  for (const Triangle& t : mesh.triangles) {
    for (uint32_t v : t) ++r.first[v + 1];
  }
  for (size_t v = 0; v < nv; ++v) r.first[v + 1] += r.first[v];
  r.faces.resize(r.first[nv]);
  std::vector<uint32_t> fill(r.first.begin(), r.first.end() - 1);
  for (size_t f = 0; f < nf; ++f) {
    for (uint32_t v : mesh.triangles[f]) r.faces[fill[v]++] = static_cast<uint32_t>(f);
  }
  return r;
}

}  // namespace nonobtuse
