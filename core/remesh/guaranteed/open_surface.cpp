#include "remesh/guaranteed/open_surface.h"

#include "mesh/vertex_faces.h"
#include "remesh/guaranteed/inside_outside.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace nonobtuse {
namespace {

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

// Union-find over indices, path-halving.
struct Components {
  std::vector<uint32_t> parent;
  explicit Components(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

Vec3 centroid(const TriangleMesh& m, const Triangle& t) {
  return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
}

enum class Side : uint8_t {
  kOn,      // on the input: kept
  kOff,     // over the input's interior but farther than max_distance: removed, restorable
  kBeyond,  // closest input point on its boundary: the cap or spanning surface
  kFar,     // farther than restore_within: the grid's own box, far caps
};

// Whether the closest point lies on a boundary edge or vertex of the input.
bool on_input_boundary(const ClosestPoint& cp, const TriangleMesh& input,
                       const BoundaryCurves& curves) {
  const Triangle& t = input.triangles[cp.triangle];
  const TrianglePart part = triangle_part(cp.barycentric);
  if (part.kind == TrianglePart::kEdge) return curves.is_boundary_edge(t[part.a], t[part.b]);
  return part.kind == TrianglePart::kCorner && curves.is_boundary_vertex(t[part.a]);
}

std::vector<Side> classify_faces(const TriangleMesh& closed, const AabbTree& tree,
                                 const TriangleMesh& input, const BoundaryCurves& curves,
                                 const OpenCutOptions& o) {
  std::vector<Side> side(closed.triangles.size());
  const double near2 = std::pow(o.max_distance * o.h, 2);
  const double restore2 = std::pow(o.restore_within * o.h, 2);
  for (size_t f = 0; f < closed.triangles.size(); ++f) {
    const ClosestPoint cp = tree.closest_point(centroid(closed, closed.triangles[f]), restore2);
    if (!(cp.sqr_distance <= restore2)) {
      side[f] = Side::kFar;
    } else if (on_input_boundary(cp, input, curves)) {
      side[f] = Side::kBeyond;
    } else {
      side[f] = cp.sqr_distance <= near2 ? Side::kOn : Side::kOff;
    }
  }
  return side;
}

// Runs of removed faces (joined through shared edges) that touch neither
// the input's boundary nor the far field are dropouts on the input: kept.
size_t restore_dropouts(const TriangleMesh& closed, const std::vector<Side>& side,
                        std::vector<uint8_t>& keep) {
  const size_t F = closed.triangles.size();
  std::unordered_map<uint64_t, uint32_t> edge_face;
  edge_face.reserve(3 * F);
  Components runs(F);
  for (uint32_t f = 0; f < F; ++f) {
    if (keep[f]) continue;
    const Triangle& t = closed.triangles[f];
    for (int i = 0; i < 3; ++i) {
      const auto [it, added] = edge_face.try_emplace(edge_key(t[i], t[(i + 1) % 3]), f);
      if (!added) runs.join(f, it->second);
    }
  }
  std::vector<uint8_t> blocked(F, 0);
  for (uint32_t f = 0; f < F; ++f)
    if (!keep[f] && (side[f] == Side::kBeyond || side[f] == Side::kFar)) blocked[runs.find(f)] = 1;
  size_t restored = 0;
  for (uint32_t f = 0; f < F; ++f) {
    if (!keep[f] && !blocked[runs.find(f)]) {
      keep[f] = 1;
      ++restored;
    }
  }
  return restored;
}

// Labels the kept faces around v by fan (faces sharing an edge at v are one
// fan); returns the number of fans. `around` lists v's faces.
int kept_fans(const TriangleMesh& m, uint32_t v, const uint32_t* around, size_t n,
              const std::vector<uint8_t>& keep, std::vector<int>& label) {
  label.assign(n, -1);
  int fans = 0;
  for (size_t seed = 0; seed < n; ++seed) {
    if (!keep[around[seed]] || label[seed] >= 0) continue;
    label[seed] = fans;
    for (bool grew = true; grew;) {
      grew = false;
      for (size_t i = 0; i < n; ++i) {
        if (!keep[around[i]] || label[i] >= 0) continue;
        for (size_t j = 0; j < n && label[i] < 0; ++j) {
          if (label[j] != fans) continue;
          // Two faces around v share an edge at v when they share another vertex.
          for (uint32_t a : m.triangles[around[i]])
            for (uint32_t b : m.triangles[around[j]])
              if (a == b && a != v) label[i] = fans;
        }
        grew = grew || label[i] >= 0;
      }
    }
    ++fans;
  }
  return fans;
}

// Vertices where the kept faces meet in more than one fan get all their
// faces back (each is a midpoint-surface face, in bound), a few rounds as
// the new faces can pinch their own corners; what is still pinched then
// keeps only its largest fan.
size_t unpinch(const TriangleMesh& closed, std::vector<uint8_t>& keep) {
  const VertexFaces vf = vertex_faces(closed);
  std::vector<int> label;
  size_t restored = 0;
  constexpr int kGiveBackRounds = 8, kRounds = 12;
  for (int round = 0; round < kRounds; ++round) {
    const bool give = round < kGiveBackRounds;
    size_t changed = 0;
    for (uint32_t v = 0; v + 1 < vf.first.size(); ++v) {
      const uint32_t* around = vf.faces.data() + vf.first[v];
      const size_t n = vf.first[v + 1] - vf.first[v];
      if (kept_fans(closed, v, around, n, keep, label) <= 1) continue;
      std::vector<size_t> size(n, 0);
      for (size_t i = 0; i < n; ++i)
        if (label[i] >= 0) ++size[size_t(label[i])];
      const int largest = int(std::max_element(size.begin(), size.end()) - size.begin());
      for (size_t i = 0; i < n; ++i) {
        if (give && !keep[around[i]]) {
          keep[around[i]] = 1;
          ++restored;
          ++changed;
        } else if (!give && label[i] >= 0 && label[i] != largest) {
          keep[around[i]] = 0;
          ++changed;
        }
      }
    }
    if (changed == 0) break;
  }
  return restored;
}

TriangleMesh kept_faces(const TriangleMesh& closed, const std::vector<uint8_t>& keep) {
  TriangleMesh out;
  std::vector<uint32_t> index(closed.positions.size(), UINT32_MAX);
  for (size_t f = 0; f < closed.triangles.size(); ++f) {
    if (!keep[f]) continue;
    Triangle t = closed.triangles[f];
    for (uint32_t& v : t) {
      if (index[v] == UINT32_MAX) {
        index[v] = uint32_t(out.positions.size());
        out.positions.push_back(closed.positions[v]);
      }
      v = index[v];
    }
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace

double winding_jump_centre(const TriangleMesh& input, double* spread) {
  if (spread) *spread = 0;
  if (input.empty()) return 0.5;
  TriangleMesh oriented = input;
  repair_orientation(oriented);
  const WindingNumber winding(oriented);
  // A thousand faces spread over the input measure c to ~1e-2 in ~10 ms.
  const size_t stride = std::max<size_t>(1, oriented.triangles.size() / 1024);
  std::vector<double> centres;
  for (size_t f = 0; f < oriented.triangles.size(); f += stride) {
    const Triangle& t = oriented.triangles[f];
    const Vec3 &a = oriented.positions[t[0]], &b = oriented.positions[t[1]],
               &c = oriented.positions[t[2]];
    Vec3 n = (b - a) % (c - a);
    const double twice_area = n.norm();
    if (!(twice_area > 0) || !std::isfinite(twice_area)) continue;
    n /= twice_area;
    // Far closer than the face's size: only this face's own jump between the two.
    const double eps = 1e-3 * std::sqrt(twice_area);
    const Vec3 g = (a + b + c) / 3.0;
    const Vec3 q[2] = {g + eps * n, g - eps * n};
    double w[2];
    winding.evaluate(q, 2, w);
    centres.push_back(0.5 * (w[0] + w[1]));
  }
  if (centres.empty()) return 0.5;
  std::sort(centres.begin(), centres.end());
  const double lo = centres[centres.size() / 10], hi = centres[(centres.size() * 9) / 10];
  if (spread) *spread = hi - lo;
  return std::clamp(0.5 * (lo + hi), -0.95, 0.95);
}

BoundaryCurves::BoundaryCurves(const TriangleMesh& input) : vertex_(input.positions.size(), 0) {
  std::vector<uint64_t> all;
  all.reserve(3 * input.triangles.size());
  for (const Triangle& t : input.triangles)
    for (int i = 0; i < 3; ++i)
      if (t[i] != t[(i + 1) % 3]) all.push_back(edge_key(t[i], t[(i + 1) % 3]));
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    while (j < all.size() && all[j] == all[i]) ++j;
    if (j - i == 1) edges_.push_back(all[i]);
    i = j;
  }
  TriangleMesh segments;
  segments.positions = input.positions;
  Components loops(input.positions.size());
  for (uint64_t e : edges_) {
    const uint32_t a = uint32_t(e >> 32), b = uint32_t(e & 0xffffffffu);
    vertex_[a] = vertex_[b] = 1;
    loops.join(a, b);
    segments.triangles.push_back({a, b, b});
  }
  for (uint32_t v = 0; v < vertex_.size(); ++v) loops_ += vertex_[v] && loops.find(v) == v;
  if (!segments.triangles.empty()) segments_ = AabbTree(segments);
}

bool BoundaryCurves::is_boundary_edge(uint32_t a, uint32_t b) const {
  return std::binary_search(edges_.begin(), edges_.end(), edge_key(a, b));
}

Vec3 BoundaryCurves::closest_point(const Vec3& q, double* sqr_distance) const {
  if (segments_.empty()) {
    if (sqr_distance) *sqr_distance = 0;
    return q;
  }
  const ClosestPoint cp = segments_.closest_point(q);
  if (sqr_distance) *sqr_distance = cp.sqr_distance;
  return cp.point;
}

double BoundaryCurves::distance(const Vec3& q) const {
  double d2 = 0;
  closest_point(q, &d2);
  return std::sqrt(d2);
}

TriangleMesh cut_to_input(const TriangleMesh& closed, const AabbTree& input_tree,
                          const TriangleMesh& input, const BoundaryCurves& curves,
                          const OpenCutOptions& o, OpenSurfaceReport* report) {
  const std::vector<Side> side = classify_faces(closed, input_tree, input, curves, o);
  std::vector<uint8_t> keep(side.size());
  for (size_t f = 0; f < side.size(); ++f) keep[f] = side[f] == Side::kOn;
  size_t restored = restore_dropouts(closed, side, keep);
  restored += unpinch(closed, keep);
  TriangleMesh out = kept_faces(closed, keep);
  if (report) {
    report->removed_faces = closed.triangles.size() - out.triangles.size();
    report->restored_faces = restored;
  }
  return out;
}

bool orient_like_input(TriangleMesh& out, const TriangleMesh& input, const AabbTree& input_tree) {
  double agreement = 0;
  for (const Triangle& t : out.triangles) {
    const Vec3 &a = out.positions[t[0]], &b = out.positions[t[1]], &c = out.positions[t[2]];
    const ClosestPoint cp = input_tree.closest_point((a + b + c) / 3.0);
    if (!std::isfinite(cp.sqr_distance)) continue;
    const Triangle& s = input.triangles[cp.triangle];
    const Vec3 &p = input.positions[s[0]], &q = input.positions[s[1]], &r = input.positions[s[2]];
    const Vec3 n_in = (q - p) % (r - p);
    const double len = n_in.norm();
    if (len > 0) agreement += (((b - a) % (c - a)) | n_in) / len;
  }
  if (!(agreement < 0)) return false;
  for (Triangle& t : out.triangles) std::swap(t[1], t[2]);
  return true;
}

}  // namespace nonobtuse
