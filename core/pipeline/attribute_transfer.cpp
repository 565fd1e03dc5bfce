#include "pipeline/attribute_transfer.h"

#include "geometry/aabb_tree.h"
#include "parallel/parallel_for.h"
#include "pipeline/attribute_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace nonobtuse {

namespace {

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// A chart of the input: its triangles are those of the whole input's tree labelled with its
// index (AabbTree::closest_point_labelled), which answers as a tree of its own would.
struct Chart {
  // Whether the chart touches itself along a seam (two of its attribute vertices share a
  // position, like a UV chart wrapped round a cylinder): only then can one output vertex need
  // two values from one chart.
  bool touches_itself = false;
};

uint64_t position_in_chart(uint32_t position, uint32_t chart) {
  return uint64_t{position} << 32 | chart;
}

// Marks the charts that touch themselves (see Chart); returns the (position, chart) pairs where
// they do (position_in_chart).
std::unordered_set<uint64_t> find_self_seams(const VertexAttributes& attributes,
                                             const std::vector<uint32_t>& chart_of,
                                             std::vector<Chart>& charts) {
  std::unordered_map<uint64_t, uint32_t> seen;  // (position, chart) -> attribute vertex
  std::unordered_set<uint64_t> seams;
  for (size_t t = 0; t < attributes.corners.size(); ++t) {
    for (uint32_t a : attributes.corners[t]) {
      const uint64_t key = position_in_chart(attributes.position_of[a], chart_of[t]);
      auto [it, inserted] = seen.try_emplace(key, a);
      if (!inserted && it->second != a) {
        charts[chart_of[t]].touches_itself = true;
        seams.insert(key);
      }
    }
  }
  return seams;
}

// Where an output corner samples the input: a triangle and barycentric weights.
struct Sample {
  uint32_t triangle = 0;
  Vec3 barycentric{1, 0, 0};
  double distance = 0;  // from the sampled point; not kept up by sample_chart
};

// The closest point of the whole input to an output vertex: its chart, how far, and where (which
// is also the closest point of that chart).
struct Nearest {
  uint32_t chart = 0;
  double distance = 0, sqr_distance = 0;
  Sample sample;
};

// The closest point to `p` on `chart`, taken on the side of the output face: a chart can touch
// itself along a seam (a UV chart wrapped round a cylinder), where both sides are equally close.
// A point moved slightly towards the face's centroid picks the side; it is kept unless another
// triangle is truly closer to `p` itself.
// `reach` bounds the distance from p to the chart (infinity when unknown): it prunes the searches.
Sample sample_chart(const TriangleMesh& input, const AabbTree& tree, uint32_t chart,
                    const Chart& info, const Vec3& p, const Vec3& centroid,
                    double reach = std::numeric_limits<double>::infinity()) {
  if (!info.touches_itself) {
    const ClosestPoint cp = tree.closest_point_labelled(p, chart);
    return {cp.triangle, cp.barycentric};
  }
  const Vec3 towards = p + 1e-3 * (centroid - p);
  // The chart is no further from `towards` than from p plus the step (a bound that finds
  // nothing falls back to an unbounded search).
  const double r = reach + (towards - p).norm();
  ClosestPoint side = tree.closest_point_labelled(
      towards, chart, std::nextafter(r * r * (1 + 1e-9), std::numeric_limits<double>::infinity()));
  if (!(side.sqr_distance < std::numeric_limits<double>::infinity()))
    side = tree.closest_point_labelled(towards, chart);
  Sample s;
  s.triangle = side.triangle;
  const Triangle& t = input.triangles[s.triangle];
  const Vec3 q = closest_point_on_triangle(p, input.positions[t[0]], input.positions[t[1]],
                                           input.positions[t[2]], &s.barycentric);
  // Truly closer: by more than rounding, relative to the distance and to the face's size. A
  // point on the seam itself (distances of 1e-10 on both sides) keeps the face's side, which
  // the tree's order of traversal would otherwise pick (CesiumMan's UVs, 0.1 apart there).
  const double d2 = (q - p).sqrnorm();
  const double bound = d2 * (1 - 1e-9) - 1e-12 * (centroid - p).sqrnorm();
  if (bound > 0) {
    const ClosestPoint closer = tree.closest_point_labelled(p, chart, bound);
    if (closer.sqr_distance < bound) {
      s.triangle = closer.triangle;
      s.barycentric = closer.barycentric;
    }
  }
  return s;
}

double longest_edge(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
  return std::sqrt(std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()}));
}

struct SkinSet {
  const AttributeChannel* joints;
  const AttributeChannel* weights;
  size_t joints_out, weights_out;  // channel indices in the output
};

// The merged, renormalised skin of a sample: at most 4 influences per set.
// `influences` is scratch space, kept by the caller so that a corner allocates nothing.
void merge_skin(const std::vector<SkinSet>& sets, const Triangle& corners, const Vec3& b,
                std::vector<AttributeChannel>& out, size_t corner,
                std::vector<std::pair<double, double>>& influences) {
  influences.clear();  // (weight, joint)
  for (const SkinSet& s : sets) {
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 4; ++i) {
        const double w = s.weights->values[corners[k] * 4 + i] * b[k];
        if (w <= 0) continue;
        const double j = s.joints->values[corners[k] * 4 + i];
        auto it = std::find_if(influences.begin(), influences.end(),
                               [&](const auto& x) { return x.second == j; });
        if (it == influences.end()) {
          influences.emplace_back(w, j);
        } else {
          it->first += w;
        }
      }
    }
  }
  std::sort(influences.begin(), influences.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  influences.resize(std::min(influences.size(), 4 * sets.size()));
  double sum = 0;
  for (const auto& x : influences) sum += x.first;
  for (size_t i = 0; i < 4 * sets.size(); ++i) {
    const bool has = i < influences.size() && sum > 0;
    out[sets[i / 4].weights_out].values[corner * 4 + i % 4] = has ? influences[i].first / sum : 0;
    out[sets[i / 4].joints_out].values[corner * 4 + i % 4] = has ? influences[i].second : 0;
  }
}

// Writes the values of `s` for output corner `corner` into every channel of `out`. Skins are
// merged even at an input corner: exporters write weights that do not sum to 1 (CesiumMan's
// do not), which glTF 2.0 forbids. `rules` holds rule_of of each channel; `scratch` is
// merge_skin's.
void evaluate(const VertexAttributes& in, const std::vector<SkinSet>& skins,
              const std::vector<char>& in_skin, const std::vector<AttributeRule>& rules,
              const Sample& s, std::vector<AttributeChannel>& out, size_t corner,
              std::vector<std::pair<double, double>>& scratch) {
  const Triangle& c = in.corners[s.triangle];
  const Vec3& b = s.barycentric;
  int exact = -1;  // an input corner itself: copied, not recomputed
  for (int k = 0; k < 3; ++k)
    if (b[k] == 1.0) exact = k;
  int nearest = 0;
  for (int k = 1; k < 3; ++k)
    if (b[k] > b[nearest]) nearest = k;
  for (size_t ch = 0; ch < in.channels.size(); ++ch) {
    const AttributeChannel& src = in.channels[ch];
    const size_t n = static_cast<size_t>(src.components);
    double* dst = &out[ch].values[corner * n];
    if (in_skin[ch]) continue;
    const AttributeRule rule = rules[ch];
    // Joints or weights without their partner set cannot be merged: treated as ids.
    if (exact >= 0 || rule == AttributeRule::kNearest || rule == AttributeRule::kJoints ||
        rule == AttributeRule::kWeights) {
      const uint32_t from = c[exact >= 0 ? exact : nearest];
      for (size_t i = 0; i < n; ++i) dst[i] = src.values[from * n + i];
      continue;
    }
    double len2 = 0;
    for (size_t i = 0; i < n; ++i) {
      dst[i] = b[0] * src.values[c[0] * n + i] + b[1] * src.values[c[1] * n + i] +
               b[2] * src.values[c[2] * n + i];
      len2 += dst[i] * dst[i];
    }
    if (rule == AttributeRule::kNormal) {
      const double len = std::sqrt(len2);
      for (size_t i = 0; i < n; ++i)
        dst[i] = len > 0 ? dst[i] / len : src.values[c[nearest] * n + i];
    }
  }
  if (!skins.empty()) merge_skin(skins, c, b, out, corner, scratch);
}

// JOINTS_n with WEIGHTS_n of the same n, both VEC4; a set without its partner is interpolated
// like any other data (there is nothing to merge it with).
std::vector<SkinSet> skin_sets(const VertexAttributes& in) {
  std::vector<SkinSet> sets;
  for (size_t j = 0; j < in.channels.size(); ++j) {
    const AttributeChannel& joints = in.channels[j];
    if (rule_of(joints) != AttributeRule::kJoints || joints.components != 4) continue;
    const std::string weights_name = "WEIGHTS_" + joints.name.substr(7);
    for (size_t w = 0; w < in.channels.size(); ++w) {
      if (in.channels[w].name == weights_name && in.channels[w].components == 4) {
        sets.push_back({&joints, &in.channels[w], j, w});
      }
    }
  }
  return sets;
}

// Whether a channel is fitted (fit_attributes) rather than sampled at the vertices: what is seen
// across the whole face, a texture lookup or a colour. Morph deltas move the vertices, which must
// stay on the morphed surface as the base positions stay on the input; application data and
// normals keep the values at their points.
bool fitted(const AttributeChannel& c) {
  return rule_of(c) == AttributeRule::kInterpolate &&
         (c.name.starts_with("TEXCOORD_") || c.name.starts_with("COLOR_"));
}

// A set of at most `max_keys` edge keys (two vertex ids, the smaller in the high half), each with
// a value: open addressing with linear probing in a power-of-two table at most 3/4 full.
class EdgeTable {
 public:
  static constexpr uint32_t kNone = UINT32_MAX;
  explicit EdgeTable(size_t max_keys) {
    size_t capacity = 16;
    while (capacity < max_keys + max_keys / 3) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    values_.assign(capacity, kNone);
    mask_ = capacity - 1;
  }
  // The value of `key`, kNone when it was not there (then the caller sets it).
  uint32_t& find(uint64_t key) {
    size_t i = (key * 0x9e3779b97f4a7c15ull) >> 32 & mask_;
    while (keys_[i] != key && keys_[i] != kEmpty) i = (i + 1) & mask_;
    keys_[i] = key;
    return values_[i];
  }

 private:
  static constexpr uint64_t kEmpty = UINT64_MAX;  // no edge has two equal ends
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t mask_ = 0;
};

// The input's values of the fitted channels at the midpoints of every output face's edges,
// each on the face's chart (fit_attributes' samples). `corner_distance` holds how far each
// corner's sample on its face's chart lies from it.
//
// An edge's two faces on one chart share its sample. On a chart that does not touch itself the
// sample is the chart's closest point, the same whichever face asks; on one that does, it is
// taken on the side of the face that asks first (sample_chart), and shared by a face that asks
// later in the same block of kSharingBlock faces only.
std::vector<EdgeMidpointSamples> sample_edge_midpoints(
    const TriangleMesh& input, const VertexAttributes& in, const AabbTree& tree,
    const std::vector<Chart>& charts, const TriangleMesh& output,
    const std::vector<uint32_t>& face_chart, const std::vector<double>& corner_distance,
    const std::unordered_set<uint64_t>& self_seams, Parallelism parallelism) {
  std::vector<EdgeMidpointSamples> samples;
  for (size_t ch = 0; ch < in.channels.size(); ++ch) {
    if (!fitted(in.channels[ch])) continue;
    samples.push_back({ch, std::vector<double>(output.triangles.size() * 3 *
                                               static_cast<size_t>(in.channels[ch].components))});
  }
  if (samples.empty()) return samples;
  const size_t edges = 3 * output.triangles.size();  // face edges: 3 * f + k
  auto key_of = [&](size_t e) {
    const Triangle& t = output.triangles[e / 3];
    const uint32_t a = t[e % 3], b = t[(e % 3 + 1) % 3];
    return uint64_t{std::min(a, b)} << 32 | std::max(a, b);
  };
  // Which face edge's sample each face edge takes (itself when it is sampled).
  std::vector<uint32_t> source(edges);
  {
    const bool any_touching =
        std::any_of(charts.begin(), charts.end(), [](const Chart& c) { return c.touches_itself; });
    constexpr size_t kSharingBlock = 4096;  // faces
    EdgeTable first(edges);                 // each edge's first face edge
    std::optional<EdgeTable> in_block;      // each edge's first face edge in the block
    for (size_t e = 0; e < edges; ++e) {
      if (any_touching && e % (3 * kSharingBlock) == 0) in_block.emplace(3 * kSharingBlock);
      const uint64_t key = key_of(e);
      const uint32_t c = face_chart[e / 3];
      const bool touching = charts[c].touches_itself;
      source[e] = static_cast<uint32_t>(e);
      uint32_t& g = first.find(key);
      if (g == EdgeTable::kNone) {
        g = static_cast<uint32_t>(e);
      } else if (!touching && face_chart[g / 3] == c) {
        source[e] = source[g];
      }
      if (!any_touching) continue;
      uint32_t& h = in_block->find(key);
      if (h == EdgeTable::kNone) {
        h = static_cast<uint32_t>(e);
      } else if (touching && face_chart[h / 3] == c) {
        source[e] = h;
      }
    }
  }
  // The values of every face edge that is its own source; then the others', copied.
  auto write = [&](size_t e, const Sample& s) {
    const Triangle& corners = in.corners[s.triangle];
    for (EdgeMidpointSamples& m : samples) {
      const AttributeChannel& src = in.channels[m.channel];
      const size_t n = static_cast<size_t>(src.components);
      for (size_t i = 0; i < n; ++i) {
        m.values[e * n + i] = s.barycentric[0] * src.values[corners[0] * n + i] +
                              s.barycentric[1] * src.values[corners[1] * n + i] +
                              s.barycentric[2] * src.values[corners[2] * n + i];
      }
    }
  };
  constexpr size_t kGrain = 1024;  // face edges; any cut gives the same samples
  parallel_chunks(edges, kGrain, parallelism, [&](size_t, size_t begin, size_t end) {
    for (size_t e = begin; e < end; ++e) {
      if (source[e] != e) continue;
      const size_t f = e / 3, k = e % 3;
      const Triangle& t = output.triangles[f];
      const uint32_t c = face_chart[f];
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      const Vec3 m = 0.5 * (output.positions[a] + output.positions[b]);
      // The chart is no further from the midpoint than from either end plus half the edge: the
      // bound prunes the search (an unbounded one if it finds none).
      const double reach = 0.5 * (output.positions[b] - output.positions[a]).norm() +
                           std::min(corner_distance[e], corner_distance[3 * f + (k + 1) % 3]);
      ClosestPoint cp = tree.closest_point_labelled(
          m, c, std::nextafter(reach * reach, std::numeric_limits<double>::infinity()));
      if (!(cp.sqr_distance < std::numeric_limits<double>::infinity()))
        cp = tree.closest_point_labelled(m, c);
      // Only next to where a chart touches itself can the side of the face matter (as at the
      // corners).
      const Triangle& near = input.triangles[cp.triangle];
      if (charts[c].touches_itself && std::any_of(near.begin(), near.end(), [&](uint32_t v) {
            return self_seams.count(position_in_chart(v, c)) > 0;
          })) {
        const Vec3 centroid =
            (output.positions[t[0]] + output.positions[t[1]] + output.positions[t[2]]) / 3.0;
        write(e, sample_chart(input, tree, c, charts[c], m, centroid, reach));
        continue;
      }
      write(e, Sample{cp.triangle, cp.barycentric});
    }
  });
  parallel_chunks(edges, kGrain, parallelism, [&](size_t, size_t begin, size_t end) {
    for (size_t e = begin; e < end; ++e) {
      if (source[e] == e) continue;
      for (EdgeMidpointSamples& m : samples) {
        const size_t n = static_cast<size_t>(in.channels[m.channel].components);
        std::copy_n(&m.values[source[e] * n], n, &m.values[e * n]);
      }
    }
  });
  return samples;
}

}  // namespace

std::vector<uint32_t> attribute_charts(const VertexAttributes& attributes, size_t* chart_count) {
  const size_t faces = attributes.corners.size();
  std::vector<uint32_t> parent(faces);
  std::iota(parent.begin(), parent.end(), 0u);
  EdgeTable edge_face(3 * faces);  // an edge's first face
  for (uint32_t t = 0; t < faces; ++t) {
    const Triangle& c = attributes.corners[t];
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = std::min(c[k], c[(k + 1) % 3]), b = std::max(c[k], c[(k + 1) % 3]);
      uint32_t& first = edge_face.find(a << 32 | b);
      if (first == EdgeTable::kNone) {
        first = t;
      } else {
        parent[find_root(parent, t)] = find_root(parent, first);
      }
    }
  }
  std::vector<uint32_t> chart(faces), dense(faces, UINT32_MAX);
  size_t count = 0;
  for (uint32_t t = 0; t < faces; ++t) {
    const uint32_t r = find_root(parent, t);
    if (dense[r] == UINT32_MAX) dense[r] = static_cast<uint32_t>(count++);
    chart[t] = dense[r];
  }
  if (chart_count) *chart_count = count;
  return chart;
}

VertexAttributes transfer_attributes(const TriangleMesh& input, const VertexAttributes& attributes,
                                     const TriangleMesh& output, AttributeTransferReport* report,
                                     Parallelism parallelism) {
  const auto start = std::chrono::steady_clock::now();
  VertexAttributes out;
  if (attributes.empty() || output.triangles.empty() || input.triangles.empty()) return out;
  size_t chart_count = 0;
  const std::vector<uint32_t> chart_of = attribute_charts(attributes, &chart_count);
  std::vector<Chart> charts(chart_count);
  const std::unordered_set<uint64_t> self_seams = find_self_seams(attributes, chart_of, charts);
  // One tree for the whole input and every chart (a query on chart c: closest_point_labelled).
  const AabbTree whole(input, chart_of, parallelism);
  const std::vector<SkinSet> skins = skin_sets(attributes);
  std::vector<char> in_skin(attributes.channels.size(), 0);
  for (const SkinSet& set : skins) in_skin[set.joints_out] = in_skin[set.weights_out] = 1;

  const size_t corners = output.triangles.size() * 3;
  out.channels.resize(attributes.channels.size());
  for (size_t ch = 0; ch < attributes.channels.size(); ++ch) {
    const AttributeChannel& src = attributes.channels[ch];
    out.channels[ch] = {src.name, src.components, src.component_type, src.normalized, {}};
    out.channels[ch].values.assign(corners * static_cast<size_t>(src.components), 0.0);
  }
  out.position_of.resize(corners);
  out.corners.resize(output.triangles.size());
  // Vertices and faces in fixed chunks of kGrain, each with its own caches: a sample depends only
  // on the vertex and the chart, so the values are the same for any thread count (and any cut).
  constexpr size_t kGrain = 1024;
  // Every output vertex's closest point on the whole input: its own chart's sample.
  std::vector<Nearest> nearest(output.positions.size());
  parallel_chunks(output.positions.size(), kGrain, parallelism,
                  [&](size_t, size_t begin, size_t end) {
                    for (size_t v = begin; v < end; ++v) {
                      const ClosestPoint cp = whole.closest_point(output.positions[v]);
                      const double d = std::sqrt(cp.sqr_distance);
                      nearest[v] = {chart_of[cp.triangle], d, cp.sqr_distance,
                                    Sample{cp.triangle, cp.barycentric, d}};
                    }
                  });
  std::vector<size_t> straddling(chunk_count(output.triangles.size(), kGrain), 0);
  std::vector<char> inexact(straddling.size(), 0);  // a corner sampled off the input's corners
  std::vector<uint32_t> face_chart(output.triangles.size(), 0);
  // How far each corner lies from its face's chart.
  std::vector<double> corner_distance(corners, 0.0);
  std::vector<AttributeRule> rules;
  for (const AttributeChannel& c : attributes.channels) rules.push_back(rule_of(c));
  parallel_chunks(
      output.triangles.size(), kGrain, parallelism, [&](size_t chunk, size_t begin, size_t end) {
        // A vertex's samples on charts other than its nearest, next to seams.
        std::unordered_map<uint64_t, Sample> samples;
        std::vector<std::pair<double, double>> scratch;  // merge_skin's
        // Vertex v's sample on chart c; `from` is a point within from_distance of chart c, which
        // bounds the search (the answer is the unbounded one's, whatever the bound).
        auto sample_of = [&](uint32_t v, uint32_t c, const Vec3& from,
                             double from_distance) -> const Sample& {
          // No point of a chart is nearer than the whole input's nearest, so where that lies on
          // chart c it is chart c's closest point.
          if (nearest[v].chart == c) return nearest[v].sample;
          auto [it, inserted] = samples.try_emplace(uint64_t{v} << 32 | c);
          if (inserted) {
            const Vec3& p = output.positions[v];
            const double reach = (p - from).norm() + from_distance;
            ClosestPoint cp = whole.closest_point_labelled(
                p, c,
                std::nextafter(reach * reach * (1 + 1e-9),
                               std::numeric_limits<double>::infinity()));
            if (!(cp.sqr_distance < std::numeric_limits<double>::infinity()))
              cp = whole.closest_point_labelled(p, c);
            it->second = {cp.triangle, cp.barycentric, std::sqrt(cp.sqr_distance)};
          }
          return it->second;
        };
        // The chart of the whole input's closest point to the face's centroid. Where the corners'
        // closest points lie on one chart and no other chart comes as near the centroid as they
        // do, that closest point is on it too (ties with other charts included): no need to find
        // it.
        // Also returns how far that point is (infinity when it was not searched for: then every
        // corner's closest point is on that chart).
        auto centroid_chart = [&](const Triangle& t,
                                  const Vec3& centroid) -> std::pair<uint32_t, double> {
          const uint32_t c0 = nearest[t[0]].chart;
          if (nearest[t[1]].chart == c0 && nearest[t[2]].chart == c0) {
            // Each corner's closest point is no further from the centroid than the corner plus
            // its distance.
            double reach = std::numeric_limits<double>::infinity();
            for (uint32_t v : t)
              reach =
                  std::min(reach, nearest[v].distance + (output.positions[v] - centroid).norm());
            const double bound =
                std::nextafter(reach * reach * (1 + 1e-9), std::numeric_limits<double>::infinity());
            if (!whole.any_other_label_within(centroid, c0, bound))
              return {c0, std::numeric_limits<double>::infinity()};
          }
          const ClosestPoint cp = whole.closest_point(centroid);
          return {chart_of[cp.triangle], std::sqrt(cp.sqr_distance)};
        };
        // How far the face's worst corner lies off chart c, beyond its distance to the input
        // (`from` and from_distance as for sample_of).
        auto off_chart = [&](const Triangle& t, uint32_t c, const Vec3& from,
                             double from_distance) {
          double worst = 0;
          for (uint32_t v : t) {
            worst = std::max(worst,
                             sample_of(v, c, from, from_distance).distance - nearest[v].distance);
          }
          return worst;
        };
        for (size_t f = begin; f < end; ++f) {
          const Triangle& t = output.triangles[f];
          const Vec3 centroid =
              (output.positions[t[0]] + output.positions[t[1]] + output.positions[t[2]]) / 3.0;
          uint32_t c = 0;
          if (chart_count > 1) {
            double centroid_distance;
            std::tie(c, centroid_distance) = centroid_chart(t, centroid);
            // The chart the whole face lies on: the centroid's, unless a corner's own chart holds
            // all three corners closer (a face next to a seam, or on a part that another part
            // overlaps, whose centroid is nearer the other side).
            double worst = off_chart(t, c, centroid, centroid_distance);
            for (int k = 0; k < 3 && worst > 0; ++k) {
              const uint32_t other = nearest[t[k]].chart;
              if (other == c) continue;
              const double w = off_chart(t, other, output.positions[t[k]], nearest[t[k]].distance);
              if (w < worst) worst = w, c = other;
            }
            straddling[chunk] += worst > 1e-3 * longest_edge(output, t);
          }
          face_chart[f] = c;
          const Chart& chart = charts[c];
          for (int k = 0; k < 3; ++k) {
            const size_t corner = 3 * f + k;
            // Found above (by off_chart) unless it is the corner's own.
            Sample s = sample_of(t[k], c, centroid, std::numeric_limits<double>::infinity());
            corner_distance[corner] = s.distance;
            // Only next to where a chart touches itself can the side of the face matter.
            const Triangle& near = input.triangles[s.triangle];
            if (chart.touches_itself && std::any_of(near.begin(), near.end(), [&](uint32_t v) {
                  return self_seams.count(position_in_chart(v, c)) > 0;
                })) {
              s = sample_chart(input, whole, c, chart, output.positions[t[k]], centroid,
                               corner_distance[corner]);
            }
            inexact[chunk] |= std::none_of(s.barycentric.data(), s.barycentric.data() + 3,
                                           [](double b) { return b == 1.0; });
            evaluate(attributes, skins, in_skin, rules, s, out.channels, corner, scratch);
            out.position_of[corner] = t[k];
            out.corners[f][k] = static_cast<uint32_t>(corner);
          }
        }
      });
  // The same point sampled through two triangles of one chart (an input edge or vertex) differs
  // by rounding only; float32 storage could not tell those values apart anyway.
  merge_equal_attribute_vertices(out, output.positions.size(), 1e-6);
  // An output whose every corner is an input corner (`--method none`) keeps the input's values.
  if (std::any_of(inexact.begin(), inexact.end(), [](char x) { return x != 0; })) {
    fit_attributes(output,
                   sample_edge_midpoints(input, attributes, whole, charts, output, face_chart,
                                         corner_distance, self_seams, parallelism),
                   attributes, out);
  }
  if (report) {
    report->input_charts = chart_count;
    report->output_vertices = out.size();
    report->seam_straddling_faces =
        std::accumulate(straddling.begin(), straddling.end(), size_t{0});
    report->ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace nonobtuse
