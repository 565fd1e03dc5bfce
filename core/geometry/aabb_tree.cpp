// Closest point on a triangle after Ericson, Real-Time Collision Detection
// (Morgan Kaufmann 2005), section 5.1.5: classify p against the Voronoi regions
// of the corners and edges with a handful of dot products, and only project onto
// the plane when p lies over the face. The tree is a plain median-split BVH
// (same book, chapter 6) in a flat array; a query needs no allocation.
#include "geometry/aabb_tree.h"

#include "parallel/parallel_for.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace nonobtuse {
namespace {

// Trees of fewer triangles are built on one thread: below this, starting a second costs more
// than half the build.
constexpr size_t kParallelBuildFrom = 65536;

// Leaves of up to four triangles: fewer makes the tree deeper for no gain in
// pruning, more makes each leaf visit pay for triangles the box test would have
// rejected.
constexpr uint32_t kLeafSize = 4;

// Median splits halve every range, so the depth is at most log2(2^32) + 1; the
// traversal stack holds at most one pending sibling per level.
constexpr int kStackSize = 64;

// A triangle counts as degenerate when 2*area <= sqrt(eps) * longest_edge^2,
// i.e. its height is below ~1.5e-8 of its longest edge. Below that the corner
// and edge classification (whose rounding grows like eps / height) is less
// accurate than measuring the three edges, whose error is at most the height.
constexpr double kDegenerateSqrRatio = 2.220446049250313e-16;  // (sqrt(eps))^2

// Three-component arithmetic spelled out: OpenMesh's vector operators loop over
// the dimension, and at -O2 GCC keeps those loops, which doubles the cost of
// the traversal. Only the hot path uses these.
inline Vec3 sub3(const Vec3& a, const Vec3& b) {
  return Vec3(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}
inline double dot3(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
// a + s * b
inline Vec3 axpy3(const Vec3& a, double s, const Vec3& b) {
  return Vec3(a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]);
}
inline double sqr_distance3(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return x * x + y * y + z * z;
}

// The query-independent part of a triangle; AabbTree::Tri has the same fields.
struct Frame {
  Vec3 a, b, c, n;
  double ab2, ac2, ab_ac, inv_n2;
  bool is_degenerate;
};

inline Frame make_frame(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub3(b, a), ac = sub3(c, a);
  const Vec3 n(ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
               ab[0] * ac[1] - ab[1] * ac[0]);
  const double n2 = dot3(n, n);
  const double ab2 = dot3(ab, ab), ac2 = dot3(ac, ac);
  const double longest = std::max({ab2, ac2, sqr_distance3(c, b)});
  // Written as !(x > y) so that a NaN coordinate also takes the edge path.
  const bool is_degenerate = !(n2 > kDegenerateSqrRatio * longest * longest);
  return {a, b, c, n, ab2, ac2, dot3(ab, ac), is_degenerate ? 0.0 : 1.0 / n2, is_degenerate};
}

struct SegmentPoint {
  Vec3 point;
  double t;  // weight of the segment's end
  double sqr_distance;
};

SegmentPoint closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  double t = len2 > 0 ? ((p - a) | ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 q = a + t * ab;
  return {q, t, (p - q).sqrnorm()};
}

// Zero-area triangle: the closest of its three edges, which together cover it.
// Out of line: it is rare, and keeping it out keeps the leaf loop small.
[[gnu::noinline]] Vec3 closest_on_degenerate(const Vec3& p, const Vec3& a, const Vec3& b,
                                             const Vec3& c, Vec3& bary) {
  const SegmentPoint s_ab = closest_on_segment(p, a, b);
  const SegmentPoint s_bc = closest_on_segment(p, b, c);
  const SegmentPoint s_ca = closest_on_segment(p, c, a);
  if (s_ab.sqr_distance <= s_bc.sqr_distance && s_ab.sqr_distance <= s_ca.sqr_distance) {
    bary = Vec3(1 - s_ab.t, s_ab.t, 0);
    return s_ab.point;
  }
  if (s_bc.sqr_distance <= s_ca.sqr_distance) {
    bary = Vec3(0, 1 - s_bc.t, s_bc.t);
    return s_bc.point;
  }
  bary = Vec3(s_ca.t, 0, 1 - s_ca.t);
  return s_ca.point;
}

// Ericson's region walk. With |ab|^2, |ac|^2 and ab.ac precomputed, his six
// dot products reduce to two: d3 = d1 - |ab|^2, d4 = d2 - ab.ac, and so on.
// Forced inline: it is the body of the leaf loop.
template <class T>
[[gnu::always_inline]] inline Vec3 closest_on_triangle(const Vec3& p, const T& t, Vec3& bary) {
  if (t.is_degenerate) return closest_on_degenerate(p, t.a, t.b, t.c, bary);
  const Vec3 ab = sub3(t.b, t.a), ac = sub3(t.c, t.a), ap = sub3(p, t.a);
  const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = Vec3(1, 0, 0);
    return t.a;
  }
  const double d3 = d1 - t.ab2, d4 = d2 - t.ab_ac;
  if (d3 >= 0 && d4 <= d3) {
    bary = Vec3(0, 1, 0);
    return t.b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    // d1 - d3 = |ab|^2 >= d1 > 0, so the division is safe whenever it happens.
    const double v = d1 > 0 ? d1 / (d1 - d3) : 0.0;
    bary = Vec3(1 - v, v, 0);
    return axpy3(t.a, v, ab);
  }
  const double d5 = d1 - t.ab_ac, d6 = d2 - t.ac2;
  if (d6 >= 0 && d5 <= d6) {
    bary = Vec3(0, 0, 1);
    return t.c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 > 0 ? d2 / (d2 - d6) : 0.0;
    bary = Vec3(1 - w, 0, w);
    return axpy3(t.a, w, ac);
  }
  const double va = d3 * d6 - d5 * d4;
  const double e4 = d4 - d3, e5 = d5 - d6;
  if (va <= 0 && e4 >= 0 && e5 >= 0) {
    const double w = e4 > 0 ? e4 / (e4 + e5) : 0.0;
    bary = Vec3(0, 1 - w, w);
    return axpy3(t.b, w, sub3(t.c, t.b));
  }
  // Over the face. The point is the foot of the perpendicular rather than
  // Ericson's a + v*ab + w*ac: its error grows like eps / sin(angle) instead of
  // eps / sin^2, which keeps thin triangles exact.
  const double sum = va + vb + vc;
  const double v = vb / sum, w = vc / sum;
  bary = Vec3(1 - v - w, v, w);
  return axpy3(p, -dot3(ap, t.n) * t.inv_n2, t.n);
}

// Always one float step outwards instead of comparing the rounded value with x:
// g++ 12.2's SLP vectorizer can fold a double->float->double round trip away,
// which would make the comparison lie and the box too small.
float round_down(double x) {
  return std::nextafter(static_cast<float>(x), -HUGE_VALF);
}
float round_up(double x) {
  return std::nextafter(static_cast<float>(x), HUGE_VALF);
}

// Both children's squared box distances at once, branch-free. This is most of
// the traversal's work; scalar std::max compiles to compare-and-branch chains.
struct ChildDistances {
  double d[2];
};
#if defined(__SSE2__)
inline __m128d sqr_gap(const float (&lo)[2], const float (&hi)[2], double q) {
  const __m128d lo2 = _mm_cvtps_pd(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(lo))));
  const __m128d hi2 = _mm_cvtps_pd(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(hi))));
  const __m128d q2 = _mm_set1_pd(q);
  const __m128d e =
      _mm_max_pd(_mm_max_pd(_mm_sub_pd(lo2, q2), _mm_sub_pd(q2, hi2)), _mm_setzero_pd());
  return _mm_mul_pd(e, e);
}
inline ChildDistances children_sqr_distance(const float (&lo)[3][2], const float (&hi)[3][2],
                                            const Vec3& q) {
  const __m128d s = _mm_add_pd(_mm_add_pd(sqr_gap(lo[0], hi[0], q[0]), sqr_gap(lo[1], hi[1], q[1])),
                               sqr_gap(lo[2], hi[2], q[2]));
  ChildDistances r;
  _mm_storeu_pd(r.d, s);
  return r;
}
#else
inline ChildDistances children_sqr_distance(const float (&lo)[3][2], const float (&hi)[3][2],
                                            const Vec3& q) {
  ChildDistances r{{0, 0}};
  for (int c = 0; c < 2; ++c) {
    for (int k = 0; k < 3; ++k) {
      const double e = std::max(std::max(lo[k][c] - q[k], q[k] - hi[k][c]), 0.0);
      r.d[c] += e * e;
    }
  }
  return r;
}
#endif

inline double box_sqr_distance(const Vec3& q, const Vec3& lo, const Vec3& hi) {
  const double x = std::max(std::max(lo[0] - q[0], q[0] - hi[0]), 0.0);
  const double y = std::max(std::max(lo[1] - q[1], q[1] - hi[1]), 0.0);
  const double z = std::max(std::max(lo[2] - q[2], q[2] - hi[2]), 0.0);
  return x * x + y * y + z * z;
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               Vec3* barycentric) {
  Vec3 bary;
  const Vec3 q = closest_on_triangle(p, make_frame(a, b, c), bary);
  if (barycentric) *barycentric = bary;
  return q;
}

// Builds the nodes top-down and appends the triangles in leaf order, so that a
// leaf reads one contiguous run.
struct AabbTree::Builder {
  struct Item {
    float centroid[3];  // float is plenty to choose a split; boxes use the exact corners
    uint32_t tri;
  };
  AabbTree& tree;
  const TriangleMesh& mesh;  // a leaf's triangles are made (make_frame) as it is emitted
  std::vector<Item>& items;
  const std::vector<uint32_t>* labels = nullptr;  // per input triangle, or none
  // The index of the next inner node this builder makes: nodes are numbered in preorder, so
  // two builders of sibling subtrees can fill tree.nodes_ at once (see inner_nodes).
  uint32_t next_node = 0;

  // Inner nodes of a subtree of m triangles: its size in tree.nodes_.
  static uint32_t inner_nodes(uint32_t m) {
    return m <= kLeafSize ? 0 : 1 + inner_nodes(m / 2) + inner_nodes(m - m / 2);
  }

  static uint16_t node_label(uint32_t label) {
    return label < kMixedLabel ? static_cast<uint16_t>(label) : kMixedLabel;
  }

  // Box (relative to the tree's origin) returned through lo, hi; the one label of the range's
  // triangles (or kMixedLabel) through label.
  Range build(uint32_t begin, uint32_t end, Vec3& lo, Vec3& hi, uint16_t& label) {
    if (end - begin <= kLeafSize) {
      lo = mesh.positions[mesh.triangles[items[begin].tri][0]] - tree.origin_;
      hi = lo;
      label = labels ? node_label((*labels)[items[begin].tri]) : kMixedLabel;
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t id = items[i].tri;
        const Triangle& corners = mesh.triangles[id];
        const Frame f = make_frame(mesh.positions[corners[0]], mesh.positions[corners[1]],
                                   mesh.positions[corners[2]]);
        for (const Vec3* v : {&f.a, &f.b, &f.c}) {
          lo.minimize(*v - tree.origin_);
          hi.maximize(*v - tree.origin_);
        }
        tree.triangles_[i] = {f.a,   f.b,     f.c,      f.n, f.ab2,
                              f.ac2, f.ab_ac, f.inv_n2, id,  f.is_degenerate};
        if (labels) {
          const uint32_t l = (*labels)[items[i].tri];
          tree.labels_[i] = l;
          if (node_label(l) != label) label = kMixedLabel;
        }
      }
      return {begin, end - begin};
    }
    const uint32_t mid = split(begin, end);
    const uint32_t index = next_node++;
    Vec3 box_lo[2], box_hi[2];
    uint16_t labels_of[2];
    const Range children[2] = {build(begin, mid, box_lo[0], box_hi[0], labels_of[0]),
                               build(mid, end, box_lo[1], box_hi[1], labels_of[1])};
    return join(index, children, box_lo, box_hi, labels_of, lo, hi, label);
  }

  // Splits [begin, end) at the median along the longest extent of the centroids: always
  // balanced (so the depth bound holds even for coincident centroids) and cheap. A binned SAH
  // build visits ~12% fewer nodes per query here but costs as much more to build, which is a
  // wash for a tree used once per call. Returns the middle.
  uint32_t split(uint32_t begin, uint32_t end) {
    float clo[3], chi[3];
    for (int k = 0; k < 3; ++k) clo[k] = chi[k] = items[begin].centroid[k];
    for (uint32_t i = begin + 1; i < end; ++i) {
      for (int k = 0; k < 3; ++k) {
        clo[k] = std::min(clo[k], items[i].centroid[k]);
        chi[k] = std::max(chi[k], items[i].centroid[k]);
      }
    }
    const float ex = chi[0] - clo[0], ey = chi[1] - clo[1], ez = chi[2] - clo[2];
    const int axis = ex >= ey ? (ex >= ez ? 0 : 2) : (ey >= ez ? 1 : 2);
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(
        items.begin() + begin, items.begin() + mid, items.begin() + end,
        [axis](const Item& x, const Item& y) { return x.centroid[axis] < y.centroid[axis]; });
    return mid;
  }

  // Fills inner node `index` from its two children; its box and label through lo, hi, label.
  Range join(uint32_t index, const Range (&children)[2], const Vec3 (&box_lo)[2],
             const Vec3 (&box_hi)[2], const uint16_t (&labels_of)[2], Vec3& lo, Vec3& hi,
             uint16_t& label) {
    Node& node = tree.nodes_[index];
    for (int c = 0; c < 2; ++c) {
      node.child[c] = children[c].index;
      node.count[c] = static_cast<uint8_t>(children[c].count);
      node.label[c] = labels_of[c];
      for (int k = 0; k < 3; ++k) {
        node.lo[k][c] = round_down(box_lo[c][k]);
        node.hi[k][c] = round_up(box_hi[c][k]);
      }
    }
    lo = box_lo[0].min(box_lo[1]);
    hi = box_hi[0].max(box_hi[1]);
    label = labels_of[0] == labels_of[1] ? labels_of[0] : kMixedLabel;
    return {index, 0};
  }
};

AabbTree::AabbTree(const TriangleMesh& mesh, Parallelism parallelism)
    : AabbTree(mesh, {}, parallelism) {}

AabbTree::AabbTree(const TriangleMesh& mesh, const std::vector<uint32_t>& labels,
                   Parallelism parallelism) {
  const size_t n = mesh.triangles.size();
  assert(n < (size_t{1} << 32));
  assert(labels.empty() || labels.size() == n);
  static_assert(sizeof(Node) == 64, "a node is one cache line");
  if (n == 0) return;
  std::vector<Builder::Item> items(n);
  Builder builder{*this, mesh, items, labels.empty() ? nullptr : &labels};
  Vec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (size_t i = 0; i < n; ++i) {
    const Triangle& t = mesh.triangles[i];
    assert(t[0] < mesh.positions.size() && t[1] < mesh.positions.size() &&
           t[2] < mesh.positions.size());
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const Vec3 centroid = (a + b + c) / 3.0;
    items[i] = {{static_cast<float>(centroid[0]), static_cast<float>(centroid[1]),
                 static_cast<float>(centroid[2])},
                static_cast<uint32_t>(i)};
    for (const Vec3* v : {&a, &b, &c}) {
      lo.minimize(*v);
      hi.maximize(*v);
    }
  }
  // Boxes are stored as floats relative to the centre of the whole mesh, so
  // their rounding scales with its size rather than with its distance from 0.
  origin_ = 0.5 * (lo + hi);
  triangles_.resize(n);
  nodes_.resize(Builder::inner_nodes(static_cast<uint32_t>(n)));
  if (!labels.empty()) labels_.resize(n);
  uint16_t root_label;
  const uint32_t count = static_cast<uint32_t>(n);
  if (parallelism.resolved() < 2 || n < kParallelBuildFrom) {
    root_ = builder.build(0, count, root_lo_, root_hi_, root_label);
    return;
  }
  // The root's two subtrees at once, each filling its own preorder range of nodes_ and its own
  // leaves' range of triangles_: the tree of the serial build, bit for bit.
  const uint32_t mid = builder.split(0, count);
  Builder right{*this, mesh, items, builder.labels, 1 + Builder::inner_nodes(mid)};
  builder.next_node = 1;
  Range children[2];
  Vec3 box_lo[2], box_hi[2];
  uint16_t labels_of[2];
  parallel_chunks(2, 1, {.threads = 2}, [&](size_t c, size_t, size_t) {
    children[c] = c == 0 ? builder.build(0, mid, box_lo[0], box_hi[0], labels_of[0])
                         : right.build(mid, count, box_lo[1], box_hi[1], labels_of[1]);
  });
  root_ = builder.join(0, children, box_lo, box_hi, labels_of, root_lo_, root_hi_, root_label);
}

ClosestPoint AabbTree::closest_point(const Vec3& query) const {
  return closest_point(query, std::numeric_limits<double>::infinity());
}

template <bool kAnyWithin, AabbTree::Filter kFilter>
ClosestPoint AabbTree::search(const Vec3& query, double max_sqr_distance, uint32_t label) const {
  ClosestPoint result;
  if (triangles_.empty()) return result;
  double best = max_sqr_distance;
  const Tri* best_tri = nullptr;
  Vec3 best_point, best_bary;
  const Vec3 q = sub3(query, origin_);  // boxes are relative to origin_
  // The "any within" search keeps the bound itself: a box at exactly the
  // bound may still hold a triangle at it.
  if (kAnyWithin) best = std::nextafter(max_sqr_distance, std::numeric_limits<double>::infinity());
  if (!(box_sqr_distance(q, root_lo_, root_hi_) < best)) return result;
  // A child whose triangles all have one label the filter rejects holds none to consider.
  [[maybe_unused]] const uint16_t own = Builder::node_label(label);

  Range stack[kStackSize];
  double stack_d2[kStackSize];
  int top = 0;
  Range at = root_;
  for (;;) {
    if (at.count != 0) {
      const Tri* t = triangles_.data() + at.index;
      for (const Tri* e = t + at.count; t != e; ++t) {
        if constexpr (kFilter != Filter::kAll) {
          const bool same = labels_[static_cast<size_t>(t - triangles_.data())] == label;
          if (same != (kFilter == Filter::kLabel)) continue;
        }
        Vec3 bary;
        const Vec3 p = closest_on_triangle(query, *t, bary);
        const double d2 = sqr_distance3(query, p);
        if (kAnyWithin && d2 <= max_sqr_distance) {
          result.point = p;
          result.triangle = t->id;
          result.sqr_distance = d2;
          result.barycentric = bary;
          return result;
        }
        if (d2 < best) {
          best = d2;
          best_tri = t;
          best_point = p;
          best_bary = bary;
        }
      }
    } else {
      const Node& node = nodes_[at.index];
      ChildDistances dist = children_sqr_distance(node.lo, node.hi, q);
      if constexpr (kFilter != Filter::kAll) {
        for (int c = 0; c < 2; ++c) {
          if (node.label[c] != kMixedLabel && (node.label[c] == own) != (kFilter == Filter::kLabel))
            dist.d[c] = std::numeric_limits<double>::infinity();
        }
      }
      const double* d = dist.d;
      const int near = d[1] < d[0] ? 1 : 0;
      const int far = 1 - near;
      if (d[near] < best) {
        if (d[far] < best) {
          assert(top < kStackSize);
          stack[top] = {node.child[far], node.count[far]};
          stack_d2[top] = d[far];
          ++top;
        }
        at = {node.child[near], node.count[near]};
        continue;
      }
    }
    // Pop the next pending subtree that can still beat the best found so far.
    while (top > 0 && !(stack_d2[top - 1] < best)) --top;
    if (top == 0) break;
    at = stack[--top];
  }
  if (best_tri) {
    result.point = best_point;
    result.triangle = best_tri->id;
    result.sqr_distance = best;
    result.barycentric = best_bary;
  }
  return result;
}

ClosestPoint AabbTree::closest_point(const Vec3& query, double max_sqr_distance) const {
  return search<false>(query, max_sqr_distance);
}

bool AabbTree::any_within(const Vec3& query, double max_sqr_distance) const {
  return search<true>(query, max_sqr_distance).sqr_distance <= max_sqr_distance;
}

ClosestPoint AabbTree::closest_point_labelled(const Vec3& query, uint32_t label,
                                              double max_sqr_distance) const {
  assert(labels_.size() == triangles_.size());
  return search<false, Filter::kLabel>(query, max_sqr_distance, label);
}

bool AabbTree::any_other_label_within(const Vec3& query, uint32_t label,
                                      double max_sqr_distance) const {
  assert(labels_.size() == triangles_.size());
  return search<true, Filter::kOtherLabels>(query, max_sqr_distance, label).sqr_distance <=
         max_sqr_distance;
}

TrianglePart triangle_part(const Vec3& barycentric) {
  constexpr double kZero = 1e-7;
  int zeros = 0, zero = -1, nonzero = -1;
  for (int i = 0; i < 3; ++i) {
    if (barycentric[i] <= kZero) {
      ++zeros;
      zero = i;
    } else {
      nonzero = i;
    }
  }
  if (zeros == 1) return {TrianglePart::kEdge, (zero + 1) % 3, (zero + 2) % 3};
  if (zeros == 2) return {TrianglePart::kCorner, nonzero, nonzero};
  return {};
}

}  // namespace nonobtuse
