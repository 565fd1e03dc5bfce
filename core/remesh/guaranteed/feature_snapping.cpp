#include "remesh/guaranteed/feature_snapping.h"

#include "mesh/input_error.h"

#include <cmath>

namespace nonobtuse {

FeatureSnapping::FeatureSnapping(const TriangleMesh& input, double feature_angle_deg,
                                 std::span<const Segment> seams) {
  if (feature_angle_deg >= 180 && seams.empty()) return;
  TriMesh mesh;
  try {
    mesh = to_openmesh(input);
  } catch (const InputError&) {
    return;  // non-manifold input: no halfedge structure to find creases on
  }
  const FeatureSet features =
      detect_features(mesh, {.feature_angle_deg = feature_angle_deg, .seams = seams});
  curves_ = std::make_unique<CurveProjector>(mesh, features);
  // Corners as detect_features found them (ends, junctions, sharp bends),
  // where at least one crease (not just the boundary) meets.
  std::vector<uint8_t> on_crease(mesh.n_vertices(), 0);
  for (auto e : mesh.edges()) {
    const int32_t c = features.edge_curve[e.idx()];
    if (c == kNoCurve || mesh.is_boundary(e)) continue;
    ++feature_edges_;
    const auto h = e.halfedge(0);
    segments_.push_back({mesh.point(h.from()), mesh.point(h.to()), c});
    on_crease[h.from().idx()] = on_crease[h.to().idx()] = 1;
  }
  for (auto v : mesh.vertices())
    if (features.vertex_is_corner[v.idx()] && on_crease[v.idx()])
      corner_points_.push_back(mesh.point(v));
}

FeatureSnapping::~FeatureSnapping() = default;

size_t FeatureSnapping::match(const TriMesh& mesh, double spacing, double radius) {
  match_.assign(mesh.n_vertices(), kNoCurve);
  if (segments_.empty()) return 0;
  // Indices as the mesh's (deleted vertices unreferenced): the matches
  // index its vertices.
  const TriangleMesh flat = from_openmesh_keeping_indices(mesh);
  const AabbTree tree(flat);
  const double r2 = radius * radius;
  size_t matched = 0;
  auto nearest_vertex = [&](const Vec3& p) -> int {
    const ClosestPoint cp = tree.closest_point(p, r2);
    if (!(cp.sqr_distance <= r2)) return -1;
    int best = -1;
    double best_d = r2;
    for (uint32_t v : flat.triangles[cp.triangle]) {
      const double d = (flat.positions[v] - p).sqrnorm();
      if (d <= best_d) {
        best_d = d;
        best = int(v);
      }
    }
    return best;
  };
  for (size_t i = 0; i < corner_points_.size(); ++i) {
    const int v = nearest_vertex(corner_points_[i]);
    if (v >= 0 && match_[v] == kNoCurve) {
      match_[v] = -2 - int32_t(i);
      ++matched;
    }
  }
  for (const CurveSegment& s : segments_) {
    const double len = (s.b - s.a).norm();
    const int steps = std::max(1, int(std::ceil(len / spacing)));
    for (int k = 0; k <= steps; ++k) {
      const Vec3 p = s.a + (s.b - s.a) * (double(k) / steps);
      const int v = nearest_vertex(p);
      if (v >= 0 && match_[v] == kNoCurve) {
        match_[v] = s.curve;
        ++matched;
      }
    }
  }
  return matched;
}

std::vector<uint32_t> FeatureSnapping::matched() const {
  std::vector<uint32_t> out;
  for (size_t v = 0; v < match_.size(); ++v)
    if (match_[v] != kNoCurve) out.push_back(uint32_t(v));
  return out;
}

bool FeatureSnapping::target(int vertex, const Vec3& x, Vec3* point) const {
  if (vertex < 0 || size_t(vertex) >= match_.size() || match_[vertex] == kNoCurve) return false;
  const int32_t m = match_[vertex];
  *point = m <= -2 ? corner_points_[size_t(-2 - m)] : curves_->closest_point(m, x);
  return true;
}

}  // namespace nonobtuse
