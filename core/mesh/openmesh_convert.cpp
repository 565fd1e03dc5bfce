// OpenMesh's add_face refuses faces that would make an edge or a vertex
// non-manifold, but it only says so on its global error stream and leaves a
// half-built mesh. So the input is checked first, with plain arrays: the
// directed edges for edges with three or more faces and for inconsistent
// orientation, then the corners around each vertex for bow-ties. Once those
// pass, every add_face succeeds whatever the face order.
#include "mesh/openmesh_convert.h"

#include "mesh/input_error.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();

[[noreturn]] void refuse(const std::string& what) {
  // Bad data, not a bad call: the CLI exits 3 and the server answers 4xx.
  throw InputError(InputErrorCode::kUnsupported,
                   "non-manifold input: " + what +
                       "; remeshing needs an oriented 2-manifold (with or without boundary)");
}

std::string pair_name(uint32_t a, uint32_t b) {
  std::ostringstream os;
  os << '(' << a << ", " << b << ')';
  return os.str();
}

void check_edges(const std::vector<Triangle>& faces) {
  // Key: undirected edge in the high bits, direction in bit 0.
  std::vector<uint64_t> keys;
  keys.reserve(3 * faces.size());
  for (const Triangle& t : faces) {
    for (int i = 0; i < 3; ++i) {
      const uint32_t u = t[i], v = t[(i + 1) % 3];
      const uint64_t lo = std::min(u, v), hi = std::max(u, v);
      keys.push_back(((lo << 32 | hi) << 1) | (u < v ? 1u : 0u));
    }
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && (keys[j] >> 1) == (keys[i] >> 1)) ++j;
    const uint64_t edge = keys[i] >> 1;
    const auto a = static_cast<uint32_t>(edge >> 32), b = static_cast<uint32_t>(edge);
    if (j - i > 2) refuse("edge " + pair_name(a, b) + " has " + std::to_string(j - i) + " faces");
    if (j - i == 2 && (keys[i] & 1) == (keys[i + 1] & 1)) {
      refuse("edge " + pair_name(a, b) +
             " is traversed the same way by two faces (inconsistent orientation or a duplicated "
             "face)");
    }
    i = j;
  }
}

// \pre check_edges passed, so each directed edge belongs to at most one face.
void check_vertices(const std::vector<Triangle>& faces, size_t vertex_count) {
  struct Corner {
    uint32_t prev, next;  // the face's other two vertices, in its order
  };
  std::vector<uint32_t> offset(vertex_count + 1, 0);
  for (const Triangle& t : faces) {
    for (uint32_t v : t) ++offset[v + 1];
  }
  for (size_t v = 0; v < vertex_count; ++v) offset[v + 1] += offset[v];
  std::vector<Corner> corners(offset.back());
  std::vector<uint32_t> fill(offset.begin(), offset.end() - 1);
  for (const Triangle& t : faces) {
    for (int i = 0; i < 3; ++i) corners[fill[t[i]]++] = {t[(i + 2) % 3], t[(i + 1) % 3]};
  }
  std::vector<uint8_t> has_pred(corners.size(), 0);
  for (size_t v = 0; v < vertex_count; ++v) {
    const auto begin = corners.begin() + offset[v], end = corners.begin() + offset[v + 1];
    if (begin == end) continue;
    std::sort(begin, end, [](const Corner& x, const Corner& y) { return x.prev < y.prev; });
    // The corner after c (turning around v) is the one whose face holds the
    // directed edge c.next -> v, i.e. whose prev is c.next.
    auto successor = [&](const Corner& c) {
      auto it = std::lower_bound(begin, end, c.next,
                                 [](const Corner& x, uint32_t p) { return x.prev < p; });
      return (it != end && it->prev == c.next) ? it : end;
    };
    size_t open_fans = 0;
    for (auto it = begin; it != end; ++it) {
      const auto s = successor(*it);
      if (s != end) has_pred[s - corners.begin()] = 1;
    }
    auto start = begin;
    for (auto it = begin; it != end; ++it) {
      if (!has_pred[it - corners.begin()]) {
        if (open_fans++ == 0) start = it;
      }
    }
    size_t visited = 1;
    for (auto it = successor(*start); it != end && it != start; it = successor(*it)) ++visited;
    if (open_fans > 1 || visited != static_cast<size_t>(end - begin)) {
      refuse("the faces around vertex " + std::to_string(v) +
             " form more than one fan (a bow-tie vertex)");
    }
  }
}

}  // namespace

TriMesh to_openmesh(const TriangleMesh& mesh, ConversionReport* report) {
  ConversionReport local;
  ConversionReport& r = report ? *report : local;
  r = {};

  std::vector<Triangle> faces;
  faces.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    assert(t[0] < mesh.positions.size() && t[1] < mesh.positions.size() &&
           t[2] < mesh.positions.size());
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      ++r.repeated_index_faces;
      continue;
    }
    faces.push_back(t);
  }
  check_edges(faces);
  check_vertices(faces, mesh.positions.size());

  std::vector<uint32_t> remap(mesh.positions.size(), kUnused);
  for (const Triangle& t : faces) {
    for (uint32_t v : t) remap[v] = 0;
  }
  TriMesh out;
  uint32_t used = 0;
  for (uint32_t& m : remap) {
    if (m != kUnused) m = used++;
  }
  r.unreferenced_vertices = mesh.positions.size() - used;
  out.reserve(used, 3 * faces.size() / 2 + 3, faces.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (remap[v] != kUnused) out.add_vertex(mesh.positions[v]);
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    const Triangle& t = faces[f];
    const auto fh = out.add_face(OpenMesh::VertexHandle(static_cast<int>(remap[t[0]])),
                                 OpenMesh::VertexHandle(static_cast<int>(remap[t[1]])),
                                 OpenMesh::VertexHandle(static_cast<int>(remap[t[2]])));
    // The checks above are meant to rule this out; keep a clear error if they miss a case.
    if (!fh.is_valid()) refuse("OpenMesh could not add face " + std::to_string(f));
  }
  return out;
}

TriangleMesh from_openmesh(const TriMesh& mesh) {
  TriangleMesh out;
  std::vector<uint32_t> remap(mesh.n_vertices(), kUnused);
  out.positions.reserve(mesh.n_vertices());
  const bool has_status = mesh.has_vertex_status() && mesh.has_face_status();
  for (size_t i = 0; i < mesh.n_vertices(); ++i) {
    const OpenMesh::VertexHandle v(static_cast<int>(i));
    if (has_status && mesh.status(v).deleted()) continue;
    remap[i] = static_cast<uint32_t>(out.positions.size());
    out.positions.push_back(mesh.point(v));
  }
  out.triangles.reserve(mesh.n_faces());
  for (size_t i = 0; i < mesh.n_faces(); ++i) {
    const OpenMesh::FaceHandle f(static_cast<int>(i));
    if (has_status && mesh.status(f).deleted()) continue;
    Triangle t{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      assert(k < 3);
      t[k++] = remap[v.idx()];
    }
    assert(k == 3);
    out.triangles.push_back(t);
  }
  return out;
}

void append_warnings(const ConversionReport& report, std::vector<std::string>& warnings) {
  if (report.unreferenced_vertices > 0) {
    warnings.push_back(std::to_string(report.unreferenced_vertices) +
                       " unreferenced vertices dropped");
  }
  if (report.repeated_index_faces > 0) {
    warnings.push_back(std::to_string(report.repeated_index_faces) +
                       " faces with a repeated vertex index dropped");
  }
}

TriangleMesh from_openmesh_keeping_indices(const TriMesh& mesh,
                                           std::vector<OpenMesh::FaceHandle>* faces) {
  TriangleMesh out;
  out.positions.reserve(mesh.n_vertices());
  for (size_t i = 0; i < mesh.n_vertices(); ++i)
    out.positions.push_back(mesh.point(OpenMesh::VertexHandle(static_cast<int>(i))));
  if (faces) faces->clear();
  out.triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {  // skips deleted faces
    Triangle t{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      assert(k < 3);
      t[k++] = static_cast<uint32_t>(v.idx());
    }
    assert(k == 3);
    out.triangles.push_back(t);
    if (faces) faces->push_back(f);
  }
  return out;
}

}  // namespace nonobtuse
