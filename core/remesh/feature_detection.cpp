// Feature edges by dihedral angle, the usual test of isotropic remeshers
// (Botsch & Kobbelt 2004; CGAL's detect_sharp_edges; pmp's detect_features),
// plus every boundary edge, chained into curves so that a remesher can keep a
// vertex on its own curve.
#include "remesh/feature_detection.h"

#include "mesh/weld.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <stdexcept>

namespace nonobtuse {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// A face whose doubled area is below this fraction of its squared longest edge
// has a normal dominated by rounding; its dihedral angles mean nothing.
constexpr double kNormalRel = 1e-10;

bool face_normal(const TriMesh& mesh, OpenMesh::FaceHandle f, Vec3& n) {
  auto h = mesh.halfedge_handle(f);
  const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
  const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
  const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
  n = (b - a) % (c - a);
  const double longest = std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()});
  return n.norm() > kNormalRel * longest;
}

// Constrains the interior edges named by `seams` that the angle test left free. Points are
// matched by the welding rule (mesh/weld.h), the first vertex at a point standing for it.
void mark_seams(const TriMesh& mesh, std::span<const Segment> seams,
                std::vector<uint8_t>& constrained, std::vector<uint8_t>& kept, size_t& marked) {
  if (seams.empty()) return;
  std::vector<Vec3> points;
  PositionWelder index(points);
  index.reserve(mesh.n_vertices());
  std::vector<OpenMesh::VertexHandle> vertex_at;  // per point
  for (auto v : mesh.vertices())
    if (index.add(mesh.point(v)) == vertex_at.size()) vertex_at.push_back(v);
  // A point no vertex has is added as a new one, past vertex_at.
  auto find = [&](const Vec3& p) {
    const uint32_t i = index.add(p);
    return i < vertex_at.size() ? vertex_at[i] : OpenMesh::VertexHandle();
  };
  for (const Segment& s : seams) {
    const auto a = find(s[0]), b = find(s[1]);
    if (!a.is_valid() || !b.is_valid()) continue;
    const auto h = mesh.find_halfedge(a, b);
    if (!h.is_valid()) continue;
    const int e = mesh.edge_handle(h).idx();
    if (!kept[e]) marked += !constrained[e];
    constrained[e] = kept[e] = 1;
  }
}

}  // namespace

FeatureSet detect_features(const TriMesh& mesh, const FeatureOptions& options) {
  if (!(options.feature_angle_deg >= 0 && options.feature_angle_deg <= 180)) {
    throw std::invalid_argument("feature angle must be in [0, 180] degrees");
  }
  if (!(options.min_curve_length >= 0) || !std::isfinite(options.min_curve_length)) {
    throw std::invalid_argument("minimum feature curve length must be a finite number >= 0");
  }
  if (!(options.corner_angle_deg >= 0 && options.corner_angle_deg <= 180)) {
    throw std::invalid_argument("corner angle must be in [0, 180] degrees");
  }
  FeatureSet out;
  std::vector<uint8_t> constrained(mesh.n_edges(), 0);
  std::vector<Vec3> normal(mesh.n_faces());
  std::vector<uint8_t> has_normal(mesh.n_faces(), 0);
  for (auto f : mesh.faces()) has_normal[f.idx()] = face_normal(mesh, f, normal[f.idx()]);

  // Boundary and seam edges are never pruned.
  std::vector<uint8_t> kept(mesh.n_edges(), 0);
  size_t over_angle = 0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) {
      constrained[e.idx()] = kept[e.idx()] = 1;
      ++out.boundary_edges;
      continue;
    }
    const int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
    const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
    if (!has_normal[f0] || !has_normal[f1]) continue;
    const Vec3& n0 = normal[f0];
    const Vec3& n1 = normal[f1];
    const double angle = std::atan2((n0 % n1).norm(), n0 | n1) * kRadToDeg;
    if (angle > options.feature_angle_deg) {
      constrained[e.idx()] = 1;
      ++over_angle;
    }
  }

  mark_seams(mesh, options.seams, constrained, kept, out.seam_edges);

  std::vector<uint32_t> count(mesh.n_vertices(), 0);
  for (auto e : mesh.edges()) {
    if (!constrained[e.idx()]) continue;
    ++count[e.v0().idx()];
    ++count[e.v1().idx()];
  }
  // A vertex with two constrained edges is still a corner where they bend
  // sharply. Recomputed after pruning, since counts change.
  std::vector<uint8_t> is_corner(mesh.n_vertices(), 0);
  const double cos_corner = std::cos(options.corner_angle_deg / kRadToDeg);
  auto find_corners = [&] {
    for (auto v : mesh.vertices()) {
      const uint32_t c = count[v.idx()];
      if (c != 2) {
        is_corner[v.idx()] = c != 0;
        continue;
      }
      Vec3 dir[2];
      int k = 0;
      for (auto h : mesh.voh_range(v)) {
        if (constrained[mesh.edge_handle(h).idx()] && k < 2) {
          dir[k++] = mesh.point(mesh.to_vertex_handle(h)) - mesh.point(v);
        }
      }
      // Turning angle = 180° minus the angle between the two edges at v.
      const double n = dir[0].norm() * dir[1].norm();
      is_corner[v.idx()] = n > 0 && -(dir[0] | dir[1]) < cos_corner * n;
    }
  };
  auto is_open = [&](OpenMesh::HalfedgeHandle h) {
    const int e = mesh.edge_handle(h).idx();
    return constrained[e] && out.edge_curve[e] == kNoCurve;
  };
  struct Curve {
    double length = 0;
    bool kept = false, has_free_end = false;
  };
  std::vector<Curve> curves;
  // Walks from halfedge h through vertices with two constrained edges until a
  // corner, or until the walk comes back to its start on a closed curve.
  auto trace = [&](OpenMesh::HalfedgeHandle h) {
    const auto id = static_cast<int32_t>(curves.size());
    Curve& c = curves.emplace_back();
    c.has_free_end = count[mesh.from_vertex_handle(h).idx()] == 1;
    while (true) {
      out.edge_curve[mesh.edge_handle(h).idx()] = id;
      c.kept = c.kept || kept[mesh.edge_handle(h).idx()];
      c.length += mesh.calc_edge_length(h);
      const auto w = mesh.to_vertex_handle(h);
      if (is_corner[w.idx()]) {
        c.has_free_end = c.has_free_end || count[w.idx()] == 1;
        return;
      }
      OpenMesh::HalfedgeHandle next;
      for (auto g : mesh.voh_range(w)) {
        if (is_open(g)) {
          next = g;
          break;
        }
      }
      if (!next.is_valid()) {  // closed: back at the start
        c.has_free_end = true;
        return;
      }
      h = next;
    }
  };
  // A boundary curve and a feature curve meet at a corner (three constrained
  // edges); a seam may run into a feature curve, and a curve with any kept
  // edge is kept whole.
  while (true) {
    out.edge_curve.assign(mesh.n_edges(), kNoCurve);
    curves.clear();
    find_corners();
    for (auto v : mesh.vertices()) {
      if (!is_corner[v.idx()]) continue;
      for (auto h : mesh.voh_range(v)) {
        if (is_open(h)) trace(h);
      }
    }
    for (auto e : mesh.edges()) {
      if (constrained[e.idx()] && out.edge_curve[e.idx()] == kNoCurve) {
        trace(mesh.halfedge_handle(e, 0));
      }
    }
    bool pruned = false;
    for (auto e : mesh.edges()) {
      const int32_t id = out.edge_curve[e.idx()];
      if (id == kNoCurve) continue;
      const Curve& c = curves[id];
      if (c.kept || !c.has_free_end || !(c.length < options.min_curve_length)) continue;
      constrained[e.idx()] = 0;
      --count[e.v0().idx()];
      --count[e.v1().idx()];
      ++out.pruned_edges;
      pruned = true;
    }
    // Dropping a curve can leave a neighbour with a free end: trace again.
    if (!pruned) break;
  }
  out.curves = curves.size();
  out.feature_edges = over_angle - out.pruned_edges;
  for (auto v : mesh.vertices()) out.corners += is_corner[v.idx()];
  out.vertex_is_corner = std::move(is_corner);
  return out;
}

CurveProjector::CurveProjector(const TriMesh& mesh, const FeatureSet& features) {
  std::vector<TriangleMesh> segments(features.curves);
  for (auto e : mesh.edges()) {
    const int32_t c = features.edge_curve[e.idx()];
    if (c == kNoCurve) continue;
    TriangleMesh& s = segments[c];
    const auto i = static_cast<uint32_t>(s.positions.size());
    s.positions.push_back(mesh.point(e.v0()));
    s.positions.push_back(mesh.point(e.v1()));
    // A triangle with a repeated corner is measured as its edges, i.e. exactly
    // as the segment.
    s.triangles.push_back({i, i + 1, i + 1});
  }
  trees_.reserve(segments.size());
  for (const TriangleMesh& s : segments) trees_.emplace_back(s);
}

Vec3 CurveProjector::closest_point(int32_t curve, const Vec3& q) const {
  return trees_[curve].closest_point(q).point;
}

std::ostream& operator<<(std::ostream& os, const FeatureSet& f) {
  return os << "features: " << f.feature_edges << " feature edges, " << f.boundary_edges
            << " boundary edges, " << f.curves << " curves, " << f.corners << " corners";
}

}  // namespace nonobtuse
