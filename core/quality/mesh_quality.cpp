// Quality measurement of an indexed triangle mesh.
//
// Angles use atan2(|e1 x e2|, e1 . e2) rather than acos of the normalised dot
// product: acos loses half the digits near 0° and 180° and is ill-conditioned
// exactly where the bound is decided for thin triangles (Kahan, "Miscalculating
// Area and Angles of a Needle-like Triangle", 2014).
//
// Topology is derived without a halfedge structure, so that broken input
// (non-manifold edges, bow-ties, flipped faces) is measured rather than
// rejected: the 3F directed face edges are bucketed by their smaller vertex
// (counting sort, O(V + F)) and each bucket is sorted by the larger vertex, so
// every undirected edge becomes a run of consecutive keys. Corners (face,
// vertex) that share an edge are then joined in a union-find; the classes at a
// vertex are its fans, which gives bow-ties and boundary loops.
#include "quality/mesh_quality.h"

#include "parallel/parallel_for.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>

namespace nonobtuse {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

struct CornerAngles {
  std::array<double, 3> deg{};  // at a, b, c
  double double_area = 0;       // |e1 x e2|
  bool degenerate = false;
};

CornerAngles corner_angles(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  // Corner i is spanned by the two edges leaving it.
  const double cross_a = OpenMesh::cross(ab, -ca).norm();
  const double cross_b = OpenMesh::cross(bc, -ab).norm();
  const double cross_c = OpenMesh::cross(ca, -bc).norm();
  const double l_ab = ab.sqrnorm(), l_bc = bc.sqrnorm(), l_ca = ca.sqrnorm();

  // The corner opposite the longest edge is spanned by the two shorter ones,
  // so its cross product has the least cancellation: use it for area and the
  // degeneracy test.
  double longest = l_bc, cross = cross_a;
  if (l_ca > longest) longest = l_ca, cross = cross_b;
  if (l_ab > longest) longest = l_ab, cross = cross_c;

  CornerAngles out;
  out.double_area = cross;
  // is_degenerate's rule (mesh/triangle_mesh.h) on the products at hand.
  // Written as !(x > tol) so NaN/Inf coordinates fall on the degenerate side.
  out.degenerate = l_ab == 0 || l_bc == 0 || l_ca == 0 || !(cross > kDegenerateCrossRel * longest);
  if (out.degenerate) {
    out.deg = {0, 0, 180};
    return out;
  }
  out.deg[0] = std::atan2(cross_a, OpenMesh::dot(ab, -ca)) * kRadToDeg;
  out.deg[1] = std::atan2(cross_b, OpenMesh::dot(bc, -ab)) * kRadToDeg;
  out.deg[2] = std::atan2(cross_c, OpenMesh::dot(ca, -bc)) * kRadToDeg;
  return out;
}

TriangleAngles min_max(const CornerAngles& ca) {
  const auto [lo, hi] = std::minmax({ca.deg[0], ca.deg[1], ca.deg[2]});
  return {lo, hi};
}

// Angles are only trusted to kAngleToleranceDeg, so one that far below a bin
// edge counts in the upper bin: an exact 60° or 90° that atan2 returns as
// 59.99999999999999° must not land a bin low.
size_t histogram_bin(double deg) {
  return std::min<size_t>(17, static_cast<size_t>((deg + kAngleToleranceDeg) / 10));
}

// Union-find with path halving; union by smaller index keeps it deterministic.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) {
    for (size_t i = 0; i < n; ++i) parent_[i] = static_cast<uint32_t>(i);
  }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(uint32_t x, uint32_t y) {
    x = find(x), y = find(y);
    if (x == y) return;
    if (x > y) std::swap(x, y);
    parent_[y] = x;
  }
  bool is_root(uint32_t x) const { return parent_[x] == x; }

 private:
  std::vector<uint32_t> parent_;
};

// Faces per chunk of measure_angles.
constexpr size_t kFacesPerChunk = 16384;

// The angle statistics of a run of faces.
struct AngleSums {
  size_t degenerate = 0, obtuse = 0, below = 0, outside = 0;
  double area = 0, sum_min = 0, min_deg = 180, max_deg = 0;
  std::array<size_t, 18> histogram{};

  void add(const CornerAngles& ca, const QualityOptions& options) {
    const TriangleAngles mm = min_max(ca);
    degenerate += ca.degenerate;
    area += 0.5 * ca.double_area;
    min_deg = std::min(min_deg, mm.min_deg);
    max_deg = std::max(max_deg, mm.max_deg);
    sum_min += mm.min_deg;
    const bool is_over = is_obtuse(mm.max_deg, options.max_angle_deg);
    const bool is_under = is_below_min(mm.min_deg, options.min_angle_deg);
    obtuse += is_over;
    below += is_under;
    outside += is_over || is_under;
    for (double d : ca.deg) ++histogram[histogram_bin(d)];
  }
  void merge(const AngleSums& o) {
    degenerate += o.degenerate, obtuse += o.obtuse, below += o.below, outside += o.outside;
    area += o.area, sum_min += o.sum_min;
    min_deg = std::min(min_deg, o.min_deg);
    max_deg = std::max(max_deg, o.max_deg);
    for (size_t i = 0; i < histogram.size(); ++i) histogram[i] += o.histogram[i];
  }
};

}  // namespace

TriangleAngles triangle_angles(const Vec3& a, const Vec3& b, const Vec3& c) {
  return min_max(corner_angles(a, b, c));
}

bool is_obtuse(double max_deg, double max_angle_deg) {
  return max_deg > max_angle_deg + kAngleToleranceDeg;
}

bool is_below_min(double min_deg, double min_angle_deg) {
  return min_deg < min_angle_deg - kAngleToleranceDeg;
}

size_t count_components(const TriangleMesh& mesh) {
  DisjointSets sets(mesh.positions.size());
  for (const Triangle& t : mesh.triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[0], t[2]);
  }
  const std::vector<uint8_t> referenced = referenced_vertices(mesh);
  size_t n = 0;
  for (size_t v = 0; v < referenced.size(); ++v) n += referenced[v] && sets.is_root(uint32_t(v));
  return n;
}

MeshQuality measure_angles(const TriangleMesh& mesh, const QualityOptions& options,
                           Parallelism parallelism) {
  MeshQuality q;
  q.min_angle_bound_deg = options.min_angle_deg;
  q.max_angle_bound_deg = options.max_angle_deg;
  q.vertices = mesh.positions.size();
  q.faces = mesh.triangles.size();
  q.unreferenced_vertices = q.vertices;
  if (mesh.triangles.empty()) return q;
  const auto& pos = mesh.positions;
  const size_t nv = pos.size();
  // Chunks of a fixed size, summed in their order: the same numbers for any thread count.
  std::vector<AngleSums> chunks(chunk_count(mesh.triangles.size(), kFacesPerChunk));
  parallel_chunks(mesh.triangles.size(), kFacesPerChunk, parallelism,
                  [&](size_t chunk, size_t begin, size_t end) {
                    AngleSums& c = chunks[chunk];
                    for (size_t f = begin; f < end; ++f) {
                      const Triangle& t = mesh.triangles[f];
                      assert(t[0] < nv && t[1] < nv && t[2] < nv);
                      (void)nv;
                      c.add(corner_angles(pos[t[0]], pos[t[1]], pos[t[2]]), options);
                    }
                  });
  AngleSums all;
  for (const AngleSums& c : chunks) all.merge(c);
  q.degenerate_faces = all.degenerate;
  q.area = all.area;
  q.min_angle_deg = all.min_deg;
  q.max_angle_deg = all.max_deg;
  q.mean_min_angle_deg = all.sum_min / static_cast<double>(q.faces);
  q.obtuse_triangles = all.obtuse;
  q.triangles_below_min_angle = all.below;
  q.triangles_outside_bound = all.outside;
  q.angle_histogram = all.histogram;
  return q;
}

MeshQuality measure_quality(const TriangleMesh& mesh, const QualityOptions& options,
                            Parallelism parallelism) {
  MeshQuality q = measure_angles(mesh, options, parallelism);
  if (mesh.triangles.empty()) return q;

  const auto& pos = mesh.positions;
  const auto& tris = mesh.triangles;
  const size_t nv = pos.size();
  const size_t nf = tris.size();
  // Corners and directed edges are numbered 3f + k in 32 bits.
  assert(nf <= std::numeric_limits<uint32_t>::max() / 3);
  assert(nv <= std::numeric_limits<uint32_t>::max());

  const std::vector<uint8_t> referenced = referenced_vertices(mesh);
  q.components = count_components(mesh);
  size_t n_referenced = 0;
  bool first = true;
  for (size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    ++n_referenced;
    if (first) {
      q.bbox_min = q.bbox_max = pos[v];
      first = false;
    } else {
      q.bbox_min.minimize(pos[v]);
      q.bbox_max.maximize(pos[v]);
    }
  }
  q.unreferenced_vertices = nv - n_referenced;
  q.bbox_diagonal = (q.bbox_max - q.bbox_min).norm();

  // Undirected edges: counting sort of the directed edges by smaller vertex.
  // Key = larger vertex << 32 | corner of the edge's start (3f + k); the edge
  // runs from t[k] to t[k+1].
  std::vector<uint32_t> bucket(nv + 1, 0);
  for (const Triangle& t : tris) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = t[k], w = t[(k + 1) % 3];
      if (u != w) ++bucket[std::min(u, w) + 1];
    }
  }
  for (size_t v = 0; v < nv; ++v) bucket[v + 1] += bucket[v];
  std::vector<uint64_t> keys(bucket[nv]);
  {
    std::vector<uint32_t> fill(bucket.begin(), bucket.end() - 1);
    for (uint32_t f = 0; f < nf; ++f) {
      const Triangle& t = tris[f];
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t u = t[k], w = t[(k + 1) % 3];
        if (u == w) continue;
        keys[fill[std::min(u, w)]++] = (uint64_t{std::max(u, w)} << 32) | (3 * f + k);
      }
    }
  }

  // Corners of one face at one vertex (a repeated index) are one corner of the fan.
  DisjointSets corner_sets(3 * nf);
  for (uint32_t f = 0; f < nf; ++f) {
    const Triangle& t = tris[f];
    if (t[0] == t[1]) corner_sets.unite(3 * f, 3 * f + 1);
    if (t[1] == t[2]) corner_sets.unite(3 * f + 1, 3 * f + 2);
    if (t[2] == t[0]) corner_sets.unite(3 * f + 2, 3 * f);
  }
  auto next_corner = [](uint32_t c) { return c - c % 3 + (c % 3 + 1) % 3; };
  auto start_vertex = [&](uint32_t c) { return tris[c / 3][c % 3]; };

  std::vector<uint32_t> valence(nv, 0);
  std::vector<std::array<uint32_t, 2>> boundary;  // corners at lo, hi of each boundary edge
  size_t n_edges = 0;
  double length_sum = 0;
  q.edge_length.min = std::numeric_limits<double>::infinity();
  for (uint32_t lo = 0; lo < nv; ++lo) {
    const auto begin = keys.begin() + bucket[lo], end = keys.begin() + bucket[lo + 1];
    std::sort(begin, end);
    for (auto run = begin; run != end;) {
      const uint32_t hi = static_cast<uint32_t>(*run >> 32);
      auto run_end = run;
      while (run_end != end && static_cast<uint32_t>(*run_end >> 32) == hi) ++run_end;
      const size_t incident = static_cast<size_t>(run_end - run);

      ++n_edges;
      ++valence[lo];
      ++valence[hi];
      const double length = (pos[hi] - pos[lo]).norm();
      length_sum += length;
      q.edge_length.min = std::min(q.edge_length.min, length);
      q.edge_length.max = std::max(q.edge_length.max, length);

      // Corners of this incidence at lo and at hi.
      auto corners = [&](uint64_t key) -> std::array<uint32_t, 2> {
        const uint32_t c = static_cast<uint32_t>(key);
        return start_vertex(c) == lo ? std::array{c, next_corner(c)}
                                     : std::array{next_corner(c), c};
      };
      const auto c0 = corners(*run);
      if (incident == 1) {
        ++q.boundary_edges;
        boundary.push_back(c0);
      } else if (incident == 2) {
        const bool same_direction = start_vertex(static_cast<uint32_t>(run[0])) ==
                                    start_vertex(static_cast<uint32_t>(run[1]));
        q.inconsistently_oriented_edges += same_direction;
      } else {
        ++q.non_manifold_edges;
      }
      for (auto it = run + 1; it != run_end; ++it) {
        const auto ci = corners(*it);
        corner_sets.unite(c0[0], ci[0]);
        corner_sets.unite(c0[1], ci[1]);
      }
      run = run_end;
    }
  }
  q.edge_length.mean = n_edges ? length_sum / static_cast<double>(n_edges) : 0;
  if (n_edges == 0) q.edge_length.min = 0;
  q.euler_characteristic =
      static_cast<long>(n_referenced) - static_cast<long>(n_edges) + static_cast<long>(nf);

  // A corner-set root is one fan at its vertex.
  std::vector<uint32_t> fans(nv, 0);
  for (uint32_t c = 0; c < 3 * nf; ++c) fans[start_vertex(c)] += corner_sets.is_root(c);

  std::vector<size_t> valence_count;
  for (size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    q.non_manifold_vertices += fans[v] > 1;
    if (valence[v] >= valence_count.size()) valence_count.resize(valence[v] + 1, 0);
    ++valence_count[valence[v]];
  }
  for (size_t val = 0; val < valence_count.size(); ++val) {
    if (valence_count[val]) q.valence_histogram.emplace(val, valence_count[val]);
  }

  // Boundary loops: two boundary edges continue each other where they end
  // in the same fan of a vertex; a bow-tie vertex thus separates its loops.
  if (!boundary.empty()) {
    DisjointSets loop_sets(boundary.size());
    std::vector<uint32_t> fan_edge(3 * nf, kNone);  // fan root -> a boundary edge in it
    for (uint32_t e = 0; e < boundary.size(); ++e) {
      for (uint32_t corner : boundary[e]) {
        uint32_t& seen = fan_edge[corner_sets.find(corner)];
        if (seen == kNone) {
          seen = e;
        } else {
          loop_sets.unite(seen, e);
        }
      }
    }
    for (uint32_t e = 0; e < boundary.size(); ++e) q.boundary_loops += loop_sets.is_root(e);
  }
  return q;
}

std::vector<uint32_t> faces_outside_bound(const TriangleMesh& mesh, const QualityOptions& options) {
  std::vector<uint32_t> out;
  const size_t nv = mesh.positions.size();
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    assert(t[0] < nv && t[1] < nv && t[2] < nv);
    (void)nv;
    const TriangleAngles a =
        triangle_angles(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    if (is_obtuse(a.max_deg, options.max_angle_deg) ||
        is_below_min(a.min_deg, options.min_angle_deg)) {
      out.push_back(static_cast<uint32_t>(f));
    }
  }
  return out;
}

std::ostream& operator<<(std::ostream& os, const MeshQuality& q) {
  // Formatted on the side so the caller's stream flags stay untouched.
  std::ostringstream s;
  s << std::fixed << std::setprecision(2);
  s << "MeshQuality{V=" << q.vertices << " (" << q.unreferenced_vertices
    << " unreferenced), F=" << q.faces << ", components=" << q.components
    << ", euler=" << q.euler_characteristic << ", boundary edges=" << q.boundary_edges << " ("
    << q.boundary_loops << " loops), non-manifold edges/vertices=" << q.non_manifold_edges << "/"
    << q.non_manifold_vertices << ", inconsistent edges=" << q.inconsistently_oriented_edges
    << ", degenerate=" << q.degenerate_faces << ", angles=[" << q.min_angle_deg << "°, "
    << q.max_angle_deg << "°] (mean min " << q.mean_min_angle_deg << "°), obtuse>"
    << q.max_angle_bound_deg << "°=" << q.obtuse_triangles << ", below " << q.min_angle_bound_deg
    << "°=" << q.triangles_below_min_angle << ", outside bound=" << q.triangles_outside_bound;
  s << std::setprecision(6) << ", edge length min/mean/max=" << q.edge_length.min << "/"
    << q.edge_length.mean << "/" << q.edge_length.max << ", area=" << q.area
    << ", bbox diagonal=" << q.bbox_diagonal << ", bound " << (q.bound_met() ? "met" : "NOT met")
    << "}";
  return os << s.str();
}

}  // namespace nonobtuse
