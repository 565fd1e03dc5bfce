// Inside/outside by the generalized winding number.
//
// Jacobson, Kavan & Sorkine-Hornung, "Robust inside-outside segmentation
// using generalized winding numbers", SIGGRAPH 2013 (the winding number of a
// triangle soup and why thresholding it at 1/2 survives holes, duplicates
// and self-intersections); Barill, Dickson, Schmidt, Levin & Jacobson, "Fast
// winding numbers for soups and clouds", SIGGRAPH 2018 (the dipole far field
// over a BVH); Van Oosterom & Strackee, "The solid angle of a plane
// triangle", IEEE TBME 1983 (the exact per-face term).
#include "remesh/guaranteed/inside_outside.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <ostream>

namespace nonobtuse {
namespace {

constexpr double kFourPi = 4 * M_PI;
// Leaves this small keep the exact near field cheap; larger leaves would make
// the dipole test coarser without saving much traversal.
constexpr uint32_t kLeafSize = 8;
// A surface-free block is filled from its corners only when they are this far
// from the threshold: the dipole far field is accurate to ~1e-2 here, and for
// open input the winding number in a surface-free block varies smoothly.
constexpr double kFillMargin = 0.25;
// Propagated winding numbers are trusted while their error bound stays below
// this, and only if they clear the threshold by the bound plus this margin
// (covering the far-field error of the evaluation they started from).
constexpr double kMaxPropagatedError = 0.2, kPropagationMargin = 0.1;
constexpr size_t kMaxOpenEdgesToPropagate = 4096;

double solid_angle(const Vec3& a0, const Vec3& b0, const Vec3& c0, const Vec3& q) {
  const Vec3 a = a0 - q, b = b0 - q, c = c0 - q;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = OpenMesh::dot(a, OpenMesh::cross(b, c));
  const double den =
      la * lb * lc + OpenMesh::dot(a, b) * lc + OpenMesh::dot(a, c) * lb + OpenMesh::dot(b, c) * la;
  return 2 * std::atan2(num, den);
}

// Taylor expansion of the solid angle n . (x - q) / |x - q|^3 of a cluster
// about its centre: the dipole N . d / |d|^3, plus the first-order term J : P
// with J = I / |d|^3 - 3 d d^T / |d|^5 (Barill et al. 2018, order 1).
double far_field(const Vec3& centre, const Vec3& area_normal, const double* P, const Vec3& q) {
  const Vec3 d = centre - q;
  const double d2 = d.sqrnorm();
  const double inv_d = 1 / std::sqrt(d2), inv_d3 = inv_d * inv_d * inv_d;
  const double trace = P[0] + P[4] + P[8];
  double dpd = 0;
  for (int i = 0; i < 3; ++i)
    dpd += d[i] * (P[3 * i] * d[0] + P[3 * i + 1] * d[1] + P[3 * i + 2] * d[2]);
  return (OpenMesh::dot(area_normal, d) + trace) * inv_d3 - 3 * dpd * inv_d3 * inv_d * inv_d;
}

Vec3 vmin(const Vec3& a, const Vec3& b) {
  return Vec3(std::min(a[0], b[0]), std::min(a[1], b[1]), std::min(a[2], b[2]));
}
Vec3 vmax(const Vec3& a, const Vec3& b) {
  return Vec3(std::max(a[0], b[0]), std::max(a[1], b[1]), std::max(a[2], b[2]));
}

// Directed edges keyed by their undirected vertex pair, for the orientation
// repair and the open/non-manifold edge counts.
struct EdgeUse {
  uint64_t key;  // (min << 32) | max
  uint32_t face;
  bool forward;  // the face goes min -> max
};

std::vector<EdgeUse> edge_uses(const TriangleMesh& mesh) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * mesh.triangles.size());
  for (uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      uses.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), f, a < b});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  return uses;
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (const Triangle& t : mesh.triangles)
    v += OpenMesh::dot(mesh.positions[t[0]],
                       OpenMesh::cross(mesh.positions[t[1]], mesh.positions[t[2]]));
  return v / 6;
}

// The lattice quantum q: a power of two with every coordinate the grid can
// produce below 2^23 q, so that multiples of q are floats with a spare bit.
// h becomes a multiple of 2q (midpoints at multiples of q) and the origin a
// multiple of q.
void snap_to_float_lattice(Vec3& origin, double& h, const std::array<int, 3>& dims) {
  double extent = 0;
  for (int a = 0; a < 3; ++a)
    extent = std::max({extent, std::abs(origin[a]), std::abs(origin[a] + h * dims[a])});
  const double q = std::ldexp(1.0, std::ilogb(std::max(extent, 1e-300)) - 22);
  h = std::max(2 * q, 2 * q * std::round(h / (2 * q)));
  for (int a = 0; a < 3; ++a) origin[a] = q * std::round(origin[a] / q);
}

}  // namespace

size_t repair_orientation(TriangleMesh& mesh) {
  const size_t nf = mesh.triangles.size();
  if (nf == 0) return 0;
  const std::vector<EdgeUse> uses = edge_uses(mesh);
  // Adjacency through two-face edges, with "same direction" meaning the two
  // faces disagree and one of them must flip.
  std::vector<std::vector<std::pair<uint32_t, bool>>> adj(nf);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i == 2 && uses[i].face != uses[i + 1].face) {
      const bool disagree = uses[i].forward == uses[i + 1].forward;
      adj[uses[i].face].push_back({uses[i + 1].face, disagree});
      adj[uses[i + 1].face].push_back({uses[i].face, disagree});
    }
    i = j;
  }
  std::vector<int8_t> flip(nf, -1);
  std::vector<uint32_t> patch, stack;
  size_t flipped = 0;
  for (uint32_t seed = 0; seed < nf; ++seed) {
    if (flip[seed] >= 0) continue;
    patch.clear();
    flip[seed] = 0;
    stack.push_back(seed);
    double area_kept = 0, area_flipped = 0;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      patch.push_back(f);
      const Triangle& t = mesh.triangles[f];
      const double area = OpenMesh::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                          mesh.positions[t[2]] - mesh.positions[t[0]])
                              .norm();
      (flip[f] ? area_flipped : area_kept) += area;
      for (const auto& [g, disagree] : adj[f]) {
        if (flip[g] >= 0) continue;
        flip[g] = int8_t(flip[f] ^ int8_t(disagree));
        stack.push_back(g);
      }
    }
    // The majority (by area) of a patch is taken to be right: a few flipped
    // faces in a large patch are the typical defect.
    const int8_t wrong = area_flipped > area_kept ? 0 : 1;
    for (uint32_t f : patch) {
      if (flip[f] != wrong) continue;
      std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
      ++flipped;
    }
  }
  // A whole input inside out would classify as empty; inner shells of a
  // hollow solid are negative on purpose, so only the total decides.
  if (signed_volume(mesh) < 0) {
    for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
    flipped = nf - flipped;
  }
  return flipped;
}

WindingNumber::WindingNumber(const TriangleMesh& mesh, double far_field_ratio)
    : far_field_ratio_(far_field_ratio) {
  assert(far_field_ratio >= 1);
  const size_t nf = mesh.triangles.size();
  if (nf == 0) return;
  std::vector<Face> faces(nf);
  std::vector<Vec3> centroid(nf);
  for (size_t f = 0; f < nf; ++f) {
    const Triangle& t = mesh.triangles[f];
    faces[f].a = mesh.positions[t[0]];
    faces[f].b = mesh.positions[t[1]];
    faces[f].c = mesh.positions[t[2]];
    centroid[f] = (faces[f].a + faces[f].b + faces[f].c) / 3.0;
  }
  collect_open_edges(mesh);
  cluster_open_edges();
  const std::vector<uint32_t> order = build_hierarchy(centroid);
  faces_.resize(nf);
  for (size_t i = 0; i < nf; ++i) {
    Face& f = faces_[i] = faces[order[i]];
    f.centroid = (f.a + f.b + f.c) / 3.0;
    f.area_normal = 0.5 * OpenMesh::cross(f.b - f.a, f.c - f.a);
    f.radius2 = std::max(
        {(f.a - f.centroid).sqrnorm(), (f.b - f.centroid).sqrnorm(), (f.c - f.centroid).sqrnorm()});
  }
  summarise_nodes();
}

void WindingNumber::collect_open_edges(const TriangleMesh& mesh) {
  const std::vector<EdgeUse> uses = edge_uses(mesh);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    int balance = 0;
    while (j < uses.size() && uses[j].key == uses[i].key) balance += uses[j++].forward ? 1 : -1;
    if (balance != 0) {
      const Vec3 a = mesh.positions[uses[i].key >> 32],
                 b = mesh.positions[uses[i].key & 0xffffffffu];
      open_.push_back({a, b, std::abs(balance) * (b - a).norm()});
    }
    i = j;
  }
}

// Spatial clusters of <= 16 (median splits), so that the bound of
// smooth_change_bound() costs a few terms far from the holes.
void WindingNumber::cluster_open_edges() {
  std::vector<std::pair<uint32_t, uint32_t>> ranges{{0u, uint32_t(open_.size())}};
  while (!ranges.empty()) {
    const auto [first, count] = ranges.back();
    ranges.pop_back();
    if (count == 0) continue;
    Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (uint32_t i = first; i < first + count; ++i) {
      lo = vmin(lo, vmin(open_[i].a, open_[i].b));
      hi = vmax(hi, vmax(open_[i].a, open_[i].b));
    }
    if (count > 16) {
      const Vec3 ext = hi - lo;
      const int axis = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : (ext[1] >= ext[2] ? 1 : 2);
      const uint32_t half = count / 2;
      std::nth_element(open_.begin() + first, open_.begin() + first + half,
                       open_.begin() + first + count, [&](const OpenEdge& x, const OpenEdge& y) {
                         return x.a[axis] + x.b[axis] < y.a[axis] + y.b[axis];
                       });
      ranges.push_back({first, half});
      ranges.push_back({first + half, count - half});
      continue;
    }
    OpenCluster c;
    c.centre = 0.5 * (lo + hi);
    c.radius = 0.5 * (hi - lo).norm();
    c.first = first;
    c.count = count;
    for (uint32_t i = first; i < first + count; ++i) c.weight += open_[i].weight;
    open_clusters_.push_back(c);
  }
}

// Median splits of the faces' centroids along the box's longest axis, down
// to leaves of kLeafSize.
std::vector<uint32_t> WindingNumber::build_hierarchy(const std::vector<Vec3>& centroid) {
  const size_t nf = centroid.size();
  std::vector<uint32_t> order(nf);
  std::iota(order.begin(), order.end(), 0u);
  nodes_.reserve(2 * nf / kLeafSize + 2);

  struct Task {
    uint32_t node, first, count;
  };
  std::vector<Task> tasks;
  nodes_.emplace_back();
  tasks.push_back({0, 0, uint32_t(nf)});
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Vec3 clo(std::numeric_limits<double>::infinity()),
        chi(-std::numeric_limits<double>::infinity());
    for (uint32_t i = task.first; i < task.first + task.count; ++i) {
      clo = vmin(clo, centroid[order[i]]);
      chi = vmax(chi, centroid[order[i]]);
    }
    if (task.count <= kLeafSize) {
      nodes_[task.node].first = task.first;
      nodes_[task.node].count = task.count;
      continue;
    }
    const Vec3 ext = chi - clo;
    const int axis = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : (ext[1] >= ext[2] ? 1 : 2);
    const uint32_t mid = task.first + task.count / 2;
    std::nth_element(order.begin() + task.first, order.begin() + mid,
                     order.begin() + task.first + task.count,
                     [&](uint32_t x, uint32_t y) { return centroid[x][axis] < centroid[y][axis]; });
    const uint32_t left = uint32_t(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[task.node].child[0] = left;
    nodes_[task.node].child[1] = left + 1;
    tasks.push_back({left, task.first, mid - task.first});
    tasks.push_back({left + 1, mid, task.first + task.count - mid});
  }
  return order;
}

// Boxes, centres, dipoles, first moments and radii, bottom-up: children
// always come after their parent.
void WindingNumber::summarise_nodes() {
  for (size_t n = nodes_.size(); n-- > 0;) {
    Node& node = nodes_[n];
    node.lo = Vec3(std::numeric_limits<double>::infinity());
    node.hi = Vec3(-std::numeric_limits<double>::infinity());
    if (node.count > 0) {
      Vec3 weighted(0, 0, 0), normal(0, 0, 0), plain(0, 0, 0);
      double area = 0;
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Face& f = faces_[i];
        node.lo = vmin(node.lo, vmin(f.a, vmin(f.b, f.c)));
        node.hi = vmax(node.hi, vmax(f.a, vmax(f.b, f.c)));
        const Vec3 n2 = OpenMesh::cross(f.b - f.a, f.c - f.a);
        const Vec3 c = (f.a + f.b + f.c) / 3.0;
        normal += 0.5 * n2;
        weighted += 0.5 * n2.norm() * c;
        area += 0.5 * n2.norm();
        plain += c;
      }
      node.area_normal = normal;
      node.centre = area > 0 ? Vec3(weighted / area) : Vec3(plain / double(node.count));
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Face& f = faces_[i];
        const Vec3 n = 0.5 * OpenMesh::cross(f.b - f.a, f.c - f.a);
        const Vec3 d = (f.a + f.b + f.c) / 3.0 - node.centre;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) node.moment[3 * r + c] += n[r] * d[c];
        node.radius = std::max({node.radius, (f.a - node.centre).norm(), (f.b - node.centre).norm(),
                                (f.c - node.centre).norm()});
      }
    } else {
      const Node& l = nodes_[node.child[0]];
      const Node& r = nodes_[node.child[1]];
      node.lo = vmin(l.lo, r.lo);
      node.hi = vmax(l.hi, r.hi);
      node.area_normal = l.area_normal + r.area_normal;
      const double al = l.area_normal.norm() + 1e-300, ar = r.area_normal.norm() + 1e-300;
      // Weight children by |area normal| as a cheap stand-in for area; any
      // centre works as long as the radius below bounds the cluster from it.
      node.centre = (al * l.centre + ar * r.centre) / (al + ar);
      double box_radius = 0;  // farthest box corner bounds every face corner too
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner(c & 1 ? node.hi[0] : node.lo[0], c & 2 ? node.hi[1] : node.lo[1],
                          c & 4 ? node.hi[2] : node.lo[2]);
        box_radius = std::max(box_radius, (corner - node.centre).norm());
      }
      // Shift the children's first moments to this centre.
      for (const Node* ch : {&l, &r}) {
        const Vec3 d = ch->centre - node.centre;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            node.moment[3 * i + j] += ch->moment[3 * i + j] + ch->area_normal[i] * d[j];
      }
      node.radius = std::min(box_radius, std::max((l.centre - node.centre).norm() + l.radius,
                                                  (r.centre - node.centre).norm() + r.radius));
    }
  }
}

double WindingNumber::operator()(const Vec3& q) const {
  double w = 0;
  evaluate(&q, 1, &w);
  return w;
}

void WindingNumber::evaluate(const Vec3* q, size_t n, double* w) const {
  std::fill(w, w + n, 0.0);
  if (nodes_.empty() || n == 0) return;
  // One traversal for the whole batch: a cluster is far for every point when
  // it is far from the batch's bounding sphere, so accuracy is as for one point.
  Vec3 lo = q[0], hi = q[0];
  for (size_t i = 1; i < n; ++i) {
    lo = vmin(lo, q[i]);
    hi = vmax(hi, q[i]);
  }
  const Vec3 mid = 0.5 * (lo + hi);
  const double spread = 0.5 * (hi - lo).norm();
  const double beta = far_field_ratio_, beta2 = beta * beta;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const double dist = (node.centre - mid).norm() - spread;
    if (dist > beta * node.radius) {
      for (size_t i = 0; i < n; ++i)
        w[i] += far_field(node.centre, node.area_normal, node.moment, q[i]);
    } else if (node.count > 0) {
      for (uint32_t f = node.first; f < node.first + node.count; ++f) {
        const Face& face = faces_[f];
        for (size_t i = 0; i < n; ++i) {
          // A single face far away (relative to its size) is its own dipole:
          // no atan2 and, for a flat face, no first moment.
          if ((face.centroid - q[i]).sqrnorm() > beta2 * face.radius2) {
            const Vec3 d = face.centroid - q[i];
            const double d2 = d.sqrnorm();
            w[i] += OpenMesh::dot(face.area_normal, d) / (d2 * std::sqrt(d2));
          } else {
            w[i] += solid_angle(face.a, face.b, face.c, q[i]);
          }
        }
      }
    } else {
      assert(top + 2 <= 128);
      stack[top++] = node.child[0];
      stack[top++] = node.child[1];
    }
  }
  for (size_t i = 0; i < n; ++i) w[i] /= kFourPi;
}

bool WindingNumber::box_is_empty(const Vec3& lo, const Vec3& hi) const {
  if (nodes_.empty()) return true;
  auto overlaps = [&](const Vec3& a, const Vec3& b) {
    return a[0] <= hi[0] && b[0] >= lo[0] && a[1] <= hi[1] && b[1] >= lo[1] && a[2] <= hi[2] &&
           b[2] >= lo[2];
  };
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!overlaps(node.lo, node.hi)) continue;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Face& f = faces_[i];
        if (overlaps(vmin(f.a, vmin(f.b, f.c)), vmax(f.a, vmax(f.b, f.c)))) return false;
      }
    } else {
      stack[top++] = node.child[0];
      stack[top++] = node.child[1];
    }
  }
  return true;
}

bool WindingNumber::jump(const Vec3& p, int axis, double length, double tolerance,
                         int* jump) const {
  *jump = 0;
  if (nodes_.empty()) return true;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const double lo_a = p[axis], hi_a = p[axis] + length;
  // Orientation values are twice projected areas: compare with tolerance
  // times the edge length, i.e. a distance from the edge line of ~tolerance.
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (p[u] < node.lo[u] - tolerance || p[u] > node.hi[u] + tolerance ||
        p[v] < node.lo[v] - tolerance || p[v] > node.hi[v] + tolerance ||
        hi_a < node.lo[axis] - tolerance || lo_a > node.hi[axis] + tolerance)
      continue;
    if (node.count == 0) {
      stack[top++] = node.child[0];
      stack[top++] = node.child[1];
      continue;
    }
    for (uint32_t f = node.first; f < node.first + node.count; ++f) {
      const Face& face = faces_[f];
      const Vec3* corner[3] = {&face.a, &face.b, &face.c};
      int positive = 0, negative = 0;
      for (int k = 0; k < 3; ++k) {
        const Vec3& x = *corner[k];
        const Vec3& y = *corner[(k + 1) % 3];
        const double eu = y[u] - x[u], ev = y[v] - x[v];
        const double orient = eu * (p[v] - x[v]) - ev * (p[u] - x[u]);
        const double scale = tolerance * std::sqrt(eu * eu + ev * ev);
        if (orient > scale) {
          ++positive;
        } else if (orient < -scale) {
          ++negative;
        }
      }
      if (positive > 0 && negative > 0) continue;  // the line misses the face
      const double na = face.area_normal[axis];
      if (positive + negative < 3 || na == 0) {
        // On (or too near) an edge's projection: decidable only if the face
        // is clearly beyond the segment's ends along the axis.
        const double fa = std::min({face.a[axis], face.b[axis], face.c[axis]});
        const double fb = std::max({face.a[axis], face.b[axis], face.c[axis]});
        if (fb < lo_a - tolerance || fa > hi_a + tolerance) continue;
        return false;
      }
      const double height = face.a[axis] - (face.area_normal[u] * (p[u] - face.a[u]) +
                                            face.area_normal[v] * (p[v] - face.a[v])) /
                                               na;
      if (std::abs(height - lo_a) <= tolerance || std::abs(height - hi_a) <= tolerance)
        return false;
      if (height > lo_a && height < hi_a) *jump += na > 0 ? -1 : 1;  // along the normal = leaving
    }
  }
  return true;
}

template <class Rejects>
double WindingNumber::smooth_change_bound_unless(const Vec3& p, int axis, double length,
                                                 const Rejects& rejects) const {
  if (open_.empty()) return 0;
  Vec3 mid = p;
  mid[axis] += 0.5 * length;
  double sum = 0;
  for (const OpenCluster& c : open_clusters_) {
    // A whole cluster at twice its radius is bounded by its total weight.
    const double dc = (mid - c.centre).norm() - c.radius - 0.5 * length;
    if (dc > c.radius) {
      sum += c.weight / (dc * dc);
    } else {
      for (uint32_t i = c.first; i < c.first + c.count; ++i) {
        const OpenEdge& e = open_[i];
        const Vec3 ab = e.b - e.a;
        const double t =
            std::clamp(OpenMesh::dot(mid - e.a, ab) / std::max(ab.sqrnorm(), 1e-300), 0.0, 1.0);
        const double d = (mid - (e.a + t * ab)).norm() - 0.5 * length;
        if (d <= 0) return std::numeric_limits<double>::infinity();
        sum += e.weight / (d * d);
      }
    }
    // The terms are positive, so the rounded partial sums only grow.
    if (rejects(sum * length / kFourPi)) return std::numeric_limits<double>::infinity();
  }
  return sum * length / kFourPi;
}

double WindingNumber::smooth_change_bound(const Vec3& p, int axis, double length) const {
  return smooth_change_bound_unless(p, axis, length, [](double) { return false; });
}

double winding_number_brute_force(const TriangleMesh& mesh, const Vec3& q) {
  double omega = 0;
  for (const Triangle& t : mesh.triangles)
    omega += solid_angle(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], q);
  return omega / kFourPi;
}

namespace {

// The box of the vertices faces use: scans often carry unused vertices.
void face_box(const TriangleMesh& input, Vec3& lo, Vec3& hi) {
  lo = Vec3(std::numeric_limits<double>::infinity());
  hi = Vec3(-std::numeric_limits<double>::infinity());
  for (const Triangle& t : input.triangles)
    for (uint32_t v : t) {
      lo = vmin(lo, input.positions[v]);
      hi = vmax(hi, input.positions[v]);
    }
}

// The cell size, from `h` up, at which the box [lo, hi] plus the padding fits
// the sample limit (raised with a warning); `dims` receives its samples per axis.
double limit_samples(const Vec3& lo, const Vec3& hi, const InsideOutsideOptions& options, double h,
                     std::array<int, 3>& dims, InsideOutsideReport& rep) {
  // In double: an extent of 1e30 cells must not overflow an int on its way
  // to being refused (dims are set only once the product fits the limit).
  auto size_for = [&](double cell) {
    double total = 1;
    std::array<double, 3> d;
    for (int a = 0; a < 3; ++a) {
      d[a] = std::ceil((hi[a] - lo[a]) / cell) + 1 + 2 * options.padding;
      total *= d[a];
    }
    if (total <= double(options.max_samples))
      for (int a = 0; a < 3; ++a) dims[a] = int(d[a]);
    return total;
  };
  if (!(size_for(h) <= double(options.max_samples))) {
    // Straight to about the right size, then the last few percent.
    const double total = size_for(h);
    if (std::isfinite(total) && total > 0)
      h *= 0.99 * std::cbrt(total / double(options.max_samples));
    while (!(size_for(h) <= double(options.max_samples))) h *= 1.05;
    rep.warnings.push_back("grid limited to " + std::to_string(options.max_samples) +
                           " samples: cell size raised to " + std::to_string(h));
  }
  return h;
}

// The grid of `dims` samples at cell size h centred on the box [lo, hi].
VoxelGrid centred_grid(const Vec3& lo, const Vec3& hi, double h, const std::array<int, 3>& dims,
                       bool float_exact) {
  const Vec3 centre = 0.5 * (lo + hi);
  // The small odd shift keeps samples off planes through the box's centre or
  // at whole cells from it (flat CAD faces, a flat sheet), where the winding
  // number is exactly 1/2 and its side would be decided by the sign of a zero.
  const Vec3 shift = h * Vec3(0.0123581, 0.0213455, 0.0171237);
  Vec3 origin = centre - 0.5 * h * Vec3(dims[0] - 1, dims[1] - 1, dims[2] - 1) + shift;
  if (float_exact) snap_to_float_lattice(origin, h, dims);
  return VoxelGrid(origin, h, dims);
}

// The input's open edges (one face, or faces that do not cancel) and
// non-manifold edges (more than two faces), for the report.
void count_edges(const TriangleMesh& mesh, InsideOutsideReport& rep) {
  const std::vector<EdgeUse> uses = edge_uses(mesh);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    int balance = 0;
    while (j < uses.size() && uses[j].key == uses[i].key) balance += uses[j++].forward ? 1 : -1;
    rep.open_edges += balance != 0;
    rep.non_manifold_edges += j - i > 2;
    i = j;
  }
}

struct Block {  // sample index box [lo, hi], inclusive
  std::array<int, 3> lo, hi;
};

// Splits every axis of `b` longer than one cell in half; the halves share
// their middle layer so each block still has its samples on its corners.
void split_block(const Block& b, const std::array<int, 3>& ext, std::vector<Block>& blocks) {
  std::array<std::array<int, 2>, 3> lo_options, hi_options;
  std::array<int, 3> parts;
  for (int a = 0; a < 3; ++a) {
    if (ext[a] <= 1) {
      parts[a] = 1;
      lo_options[a] = {b.lo[a], b.lo[a]};
      hi_options[a] = {b.hi[a], b.hi[a]};
    } else {
      const int m = b.lo[a] + ext[a] / 2;
      parts[a] = 2;
      lo_options[a] = {b.lo[a], m};
      hi_options[a] = {m, b.hi[a]};
    }
  }
  for (int z = 0; z < parts[2]; ++z)
    for (int y = 0; y < parts[1]; ++y)
      for (int x = 0; x < parts[0]; ++x)
        blocks.push_back({{lo_options[0][x], lo_options[1][y], lo_options[2][z]},
                          {hi_options[0][x], hi_options[1][y], hi_options[2][z]}});
}

// Classifies every sample of `grid` by an octree over sample index boxes:
// a block no face's box touches is filled from its 8 corners and centre when
// they agree clearly (w is harmonic there and, for closed input, constant);
// the samples of the cubes next to the surface are derived from known
// neighbours where that is decidable, and evaluated where it is not. The
// state stays in locals captured by the two lambdas: the hot loops keep it
// in registers.
void classify_samples(VoxelGrid& grid, const WindingNumber& winding, double threshold,
                      double tolerance, InsideOutsideReport& rep) {
  const double h = grid.h, t = threshold;
  const float outside_value = winding.open_edges() == 0 ? 0.0f : -1.0f;
  const std::array<int, 3>& dims = grid.dims;
  std::vector<float> w(grid.inside.size(), std::numeric_limits<float>::quiet_NaN());
  // Bound on |w - true w| of each known sample, beyond the far-field error
  // that every evaluation shares; infinite = not a propagation source.
  constexpr float kUnknownError = std::numeric_limits<float>::infinity();
  std::vector<float> error(grid.inside.size(), kUnknownError);
  // Propagation costs O(open edges) per step for the bound: beyond this many
  // open edges evaluating directly is cheaper.
  const bool propagate = winding.open_edges() <= kMaxOpenEdgesToPropagate;
  // w at (i, j, k) from a known neighbour: its w plus the exact jump across
  // the faces between them, with the smooth part's change bounded (zero for
  // closed input). False where that is undecidable or the bound could cross
  // the threshold.
  auto derive = [&](int i, int j, int k) {
    const size_t index = grid.index(i, j, k);
    for (int axis = 0; axis < 3; ++axis) {
      for (int dir : {-1, 1}) {
        std::array<int, 3> nb{i, j, k};
        nb[axis] += dir;
        if (!grid.in_range(nb[0], nb[1], nb[2])) continue;
        const size_t from = grid.index(nb[0], nb[1], nb[2]);
        if (std::isnan(w[from]) || !(error[from] < kMaxPropagatedError)) continue;
        const Vec3 lower =
            grid.point(dir < 0 ? nb[0] : i, dir < 0 ? nb[1] : j, dir < 0 ? nb[2] : k);
        int jump = 0;
        if (!winding.jump(lower, axis, h, tolerance, &jump)) continue;
        const double value = w[from] + (dir < 0 ? jump : -jump);
        const double base = error[from], room = std::abs(value - t);
        auto rejects = [&](double change) {
          const double bound = base + change;
          return !(bound < kMaxPropagatedError) || room <= bound + kPropagationMargin;
        };
        const double bound = base + winding.smooth_change_bound_unless(lower, axis, h, rejects);
        if (!(bound < kMaxPropagatedError) || room <= bound + kPropagationMargin) continue;
        w[index] = float(value);
        error[index] = float(bound);
        ++rep.propagated_samples;
        return true;
      }
    }
    return false;
  };
  // w at (i, j, k): known, derived, or evaluated.
  auto value = [&](int i, int j, int k) {
    float& v = w[grid.index(i, j, k)];
    if (std::isnan(v) && !(propagate && derive(i, j, k))) {
      v = float(winding(grid.point(i, j, k)));
      error[grid.index(i, j, k)] = 0;
      ++rep.evaluated_samples;
    }
    return double(v);
  };
  std::vector<Block> blocks{{{0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}}};
  Vec3 batch_point[8];
  size_t batch_index[8];
  double batch_value[8];
  while (!blocks.empty()) {
    const Block b = blocks.back();
    blocks.pop_back();
    const std::array<int, 3> ext{b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]};
    const bool small = ext[0] <= 1 && ext[1] <= 1 && ext[2] <= 1;
    if (!small) {
      const Vec3 plo = grid.point(b.lo[0], b.lo[1], b.lo[2]);
      const Vec3 phi = grid.point(b.hi[0], b.hi[1], b.hi[2]);
      if (winding.box_is_empty(plo - Vec3(1e-9 * h), phi + Vec3(1e-9 * h))) {
        bool fill = true, side = false;
        for (int c = 0; c < 9 && fill; ++c) {
          const double v = c < 8 ? value(c & 1 ? b.hi[0] : b.lo[0], c & 2 ? b.hi[1] : b.lo[1],
                                         c & 4 ? b.hi[2] : b.lo[2])
                                 : value((b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2,
                                         (b.lo[2] + b.hi[2]) / 2);
          const bool s = v >= t;
          if (std::abs(v - t) < kFillMargin || (c > 0 && s != side)) fill = false;
          side = s;
        }
        if (fill) {
          for (int k = b.lo[2]; k <= b.hi[2]; ++k)
            for (int j = b.lo[1]; j <= b.hi[1]; ++j)
              for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
                grid.inside[grid.index(i, j, k)] = side ? 1 : 0;
                // Closed input: w is exactly 0 or 1 in a face-free block.
                // Open input's is not known, only its side: a value on that
                // side of any threshold in (-1, 1) (0 is not, below 0).
                w[grid.index(i, j, k)] = side ? 1.0f : outside_value;
                error[grid.index(i, j, k)] = winding.open_edges() == 0 ? 0 : kUnknownError;
              }
          rep.filled_samples += size_t(ext[0] + 1) * (ext[1] + 1) * (ext[2] + 1);
          continue;
        }
      }
      split_block(b, ext, blocks);
      continue;
    }
    // A cube next to the surface: each new sample derived where it can be,
    // the rest evaluated in one traversal.
    size_t n = 0;
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          const size_t index = grid.index(i, j, k);
          if (!std::isnan(w[index])) continue;
          if (propagate && derive(i, j, k)) continue;
          batch_index[n] = index;
          batch_point[n++] = grid.point(i, j, k);
        }
    winding.evaluate(batch_point, n, batch_value);
    rep.evaluated_samples += n;
    for (size_t s = 0; s < n; ++s) {
      w[batch_index[s]] = float(batch_value[s]);
      error[batch_index[s]] = 0;
    }
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i)
          grid.inside[grid.index(i, j, k)] = w[grid.index(i, j, k)] >= t ? 1 : 0;
  }
}

}  // namespace

VoxelGrid classify_inside_outside(const TriangleMesh& input, const InsideOutsideOptions& options,
                                  InsideOutsideReport* report) {
  assert(options.cell_size > 0 && options.padding >= 1);
  assert(options.threshold > -1 && options.threshold < 1);
  const auto start = std::chrono::steady_clock::now();
  InsideOutsideReport local;
  InsideOutsideReport& rep = report ? *report : local;
  rep = {};
  if (input.empty()) return {};

  Vec3 lo, hi;
  face_box(input, lo, hi);
  const double diagonal = (hi - lo).norm();
  if (!std::isfinite(diagonal)) {  // finite corners whose difference overflows
    rep.warnings.push_back("the input's extent overflows a double: no grid");
    return {};
  }
  double h = options.absolute_cell_size ? options.cell_size : options.cell_size * diagonal;
  if (!(h > 0)) h = diagonal > 0 ? diagonal : 1;
  std::array<int, 3> dims;
  h = limit_samples(lo, hi, options, h, dims, rep);
  VoxelGrid grid = centred_grid(lo, hi, h, dims, options.float_exact);
  rep.dims = dims;
  rep.h = grid.h;
  rep.samples = grid.inside.size();

  TriangleMesh mesh = input;
  count_edges(mesh, rep);
  if (options.repair_orientation) rep.reoriented_faces = repair_orientation(mesh);
  const WindingNumber winding(mesh, options.far_field_ratio);
  classify_samples(grid, winding, options.threshold, 1e-9 * diagonal, rep);

  rep.filled_samples = std::min(rep.filled_samples, rep.samples);
  rep.inside_samples = grid.count_inside();
  if (rep.inside_samples == 0)
    rep.warnings.push_back("no sample is inside: the input encloses no volume at this cell size");
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return grid;
}

std::ostream& operator<<(std::ostream& os, const InsideOutsideReport& r) {
  os << "inside/outside: " << r.dims[0] << "x" << r.dims[1] << "x" << r.dims[2] << " samples (h "
     << r.h << "), " << r.inside_samples << " inside, " << r.evaluated_samples << " evaluated, "
     << r.propagated_samples << " propagated, " << r.filled_samples << " filled by blocks, "
     << r.reoriented_faces << " faces re-oriented, " << r.open_edges << " open and "
     << r.non_manifold_edges << " non-manifold input edges, " << r.seconds << " s";
  for (const auto& w : r.warnings) os << "; warning: " << w;
  return os;
}

}  // namespace nonobtuse
