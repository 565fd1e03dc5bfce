// Sampled two-sided surface distance in the manner of Metro (Cignoni, Rocchini
// & Scopigno, "Metro: measuring error on simplified surfaces", CGF 1998):
// vertices, edge midpoints and area-proportional face samples on each side,
// each measured exactly against the other surface (see geometry/aabb_tree.cpp,
// after Ericson, Real-Time Collision Detection, 5.1.5).
#include "quality/surface_distance.h"

#include "mesh/morton.h"
#include "mesh/vertex_faces.h"
#include "parallel/parallel_for.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace nonobtuse {
namespace {

// With the automatic sample count every face gets about six samples in all
// (vertices and edge midpoints alone give about two), and a small mesh still
// gets enough that its in-face maximum is found to a fraction of an edge:
// up to 1000 per face, so that a mesh of a few faces is not sampled 100k times.
constexpr size_t kSamplesPerFace = 6;
constexpr size_t kMinSamples = 100000;
constexpr size_t kMaxSamplesPerFaceOfSmallMeshes = 1000;

// Past DistanceOptions::max_automatic_samples per side the density is capped (see there): the
// distance of a 2.2M-face remesh took 12 s on two cores at six samples per face, as long as
// remeshing it; capped (1.6M a side with the refinement) 2.2 s. Its numbers against a 20M-sample
// reference: the output's one-sided Hausdorff +2.5 % (uncapped -19 %: the refinement finds
// peaks inside faces that six samples miss), RMS +0.15 % / -0.24 % (uncapped -2.7 % / +5.5 %:
// there the edge midpoints, where a chord is farthest from the surface, carry 3/7 of the area),
// mean -0.1 % (+1.0 %).
constexpr double kRefineShare = 0.25;
constexpr uint32_t kRefineSamplesPerFace = 8;
// At most this share of the faces, and this many, seed the refinement (the ones with the
// largest distances; with their neighbours about ten times as many faces are sampled again), so
// that a side whose distance is about the same everywhere (a shifted copy) costs little more.
constexpr double kMaxRefinedSeedShare = 0.01;
constexpr size_t kMaxRefinedSeeds = 1024;
// Then the refined faces with the largest distances get this many more samples each.
constexpr size_t kPeakFaces = 32;
constexpr uint32_t kPeakSamplesPerFace = 64;

// Faces per chunk of the parallel loops: enough work (~25k samples) to outweigh handing a chunk
// out, few enough chunks' warm starts (one cold query each) to cost nothing.
constexpr size_t kFacesPerChunk = 4096;

// The bound handed to a query is the distance to the previous answer's
// triangle, widened so that rounding cannot push that triangle itself out...
constexpr double kBoundRelativeSlack = 1e-12;
// ...and by an absolute amount relative to the coordinates, for a sample lying on
// that triangle (distance 0, which no relative widening turns into a usable bound).
constexpr double kBoundAbsoluteSlack = 1e-13;

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double uniform01(uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
}

struct SideStats {
  double max = 0;
  double sum_w = 0, sum_wd = 0, sum_wd2 = 0;  // area-weighted
  double sum_d = 0, sum_d2 = 0;               // unweighted, for a side of zero area
  size_t samples = 0;
  double bbox_diagonal = 0;  // of the sampled side
  double area = 0;           // of the sampled side

  double spacing() const {
    return samples && area > 0 ? std::sqrt(area / static_cast<double>(samples)) : 0.0;
  }

  // Adds a later chunk's samples (chunks combine in curve order, whatever thread measured them).
  void merge(const SideStats& o) {
    max = std::max(max, o.max);
    sum_w += o.sum_w, sum_wd += o.sum_wd, sum_wd2 += o.sum_wd2;
    sum_d += o.sum_d, sum_d2 += o.sum_d2;
    samples += o.samples;
  }

  // Clamped to the maximum: the sums can round a constant distance to one ulp
  // above it, and a report whose RMS exceeds its Hausdorff distance reads as a bug.
  double rms() const {
    double r = 0;
    if (sum_w > 0) {
      r = std::sqrt(sum_wd2 / sum_w);
    } else if (samples) {
      r = std::sqrt(sum_d2 / static_cast<double>(samples));
    }
    return std::min(r, max);
  }
};

// Measures a stream of samples against `tree`. Consecutive samples are close, so
// the distance to the previous sample's closest triangle is a tight upper bound
// on the next answer (never looser than the triangle-inequality bound
// previous distance + step); it prunes most of the tree and the answer stays exact.
class SampleMeasurer {
 public:
  SampleMeasurer(const TriangleMesh& mesh, const AabbTree& tree, double sqr_slack)
      : mesh_(mesh), tree_(tree), sqr_slack_(sqr_slack) {}

  // Returns the distance.
  double add(const Vec3& q, double weight) {
    ClosestPoint cp;
    if (has_prev_) {
      const Triangle& t = mesh_.triangles[prev_triangle_];
      const Vec3 p = closest_point_on_triangle(q, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                               mesh_.positions[t[2]]);
      cp = tree_.closest_point(q, (q - p).sqrnorm() * (1 + kBoundRelativeSlack) + sqr_slack_);
    }
    if (!(cp.sqr_distance < std::numeric_limits<double>::infinity())) cp = tree_.closest_point(q);
    const double d = std::sqrt(cp.sqr_distance);
    stats_.max = std::max(stats_.max, d);
    stats_.sum_w += weight;
    stats_.sum_wd += weight * d;
    stats_.sum_wd2 += weight * d * d;
    stats_.sum_d += d;
    stats_.sum_d2 += d * d;
    ++stats_.samples;
    prev_triangle_ = cp.triangle;
    has_prev_ = true;
    return d;
  }

  SideStats& stats() { return stats_; }

 private:
  const TriangleMesh& mesh_;  // the mesh `tree_` was built from
  const AabbTree& tree_;
  double sqr_slack_;
  SideStats stats_;
  uint32_t prev_triangle_ = 0;
  bool has_prev_ = false;
};

// The sums of one face's area samples.
struct FaceSums {
  double largest = 0, d = 0, d2 = 0;
};

// k samples of face f, each of `weight`: stratified in the distance from its first corner and
// uniform along it (with the sqrt warp each stratum holds the same area).
FaceSums sample_face(SampleMeasurer& measurer, const TriangleMesh& mesh, uint32_t f, uint32_t k,
                     double weight, uint64_t& rng) {
  FaceSums sums;
  if (k == 0) return sums;
  const Triangle& t = mesh.triangles[f];
  const Vec3& a = mesh.positions[t[0]];
  const Vec3 ab = mesh.positions[t[1]] - a, ac = mesh.positions[t[2]] - a;
  const double offset = uniform01(rng);
  for (uint32_t s = 0; s < k; ++s) {
    const double r1 = (s + uniform01(rng)) / k;
    double r2 = offset + 0.6180339887498949 * s;
    r2 -= std::floor(r2);
    const double sr1 = std::sqrt(r1);
    const double d = measurer.add(a + sr1 * ((1 - r2) * ab + r2 * ac), weight);
    sums.largest = std::max(sums.largest, d);
    sums.d += d;
    sums.d2 += d * d;
  }
  return sums;
}

// What the capped density saw on a side.
struct CappedSide {
  const std::vector<std::pair<uint64_t, uint32_t>>& keyed;  // (curve key, face), in curve order
  const VertexFaces& around;                                // faces around each vertex
  const std::vector<FaceSums>& face_sums;                   // per face
  const std::vector<float>& vertex_largest;                 // per vertex: its distance
};

// The capped density's maxima refined where they are (see kRefineShare): `stats` gains the
// refined samples' maximum and count.
void refine_maxima(const TriangleMesh& from, const CappedSide& side, const TriangleMesh& to,
                   const AabbTree& to_tree, double sqr_slack, uint64_t seed,
                   Parallelism parallelism, SideStats& stats) {
  const auto& pos = from.positions;
  const auto& tris = from.triangles;
  const size_t nf = tris.size();
  const auto& keyed = side.keyed;
  const auto& face_sums = side.face_sums;
  const auto& vertex_largest = side.vertex_largest;
  const std::vector<uint32_t>& first = side.around.first;
  const std::vector<uint32_t>& incident = side.around.faces;
  // A face's score is the largest distance at its corners and area samples. The faces at or
  // above the threshold (kMaxRefinedSeedShare of the faces at most, the largest first) and those
  // sharing a corner with them are sampled again: a face without area samples of its own is
  // found through its corners or its neighbours.
  std::vector<std::pair<double, uint32_t>> seeds;  // (score, curve position)
  const double threshold = kRefineShare * stats.max;
  for (size_t i = 0; i < nf; ++i) {
    const Triangle& t = tris[keyed[i].second];
    const double score = std::max({face_sums[keyed[i].second].largest, double{vertex_largest[t[0]]},
                                   double{vertex_largest[t[1]]}, double{vertex_largest[t[2]]}});
    if (score >= threshold && score > 0) seeds.emplace_back(score, static_cast<uint32_t>(i));
  }
  const size_t most = std::clamp<size_t>(
      static_cast<size_t>(kMaxRefinedSeedShare * static_cast<double>(nf)), 1, kMaxRefinedSeeds);
  if (seeds.size() > most) {
    std::nth_element(seeds.begin(), seeds.begin() + static_cast<ptrdiff_t>(most), seeds.end(),
                     [](const auto& x, const auto& y) {
                       return x.first > y.first || (x.first == y.first && x.second < y.second);
                     });
    seeds.resize(most);
  }
  std::vector<uint8_t> refine(nf, 0);
  for (const auto& seed_face : seeds) {
    for (uint32_t v : tris[keyed[seed_face.second].second]) {
      for (uint32_t k = first[v]; k < first[v + 1]; ++k) refine[incident[k]] = 1;
    }
  }
  std::vector<uint32_t> refined;  // in curve order
  for (size_t i = 0; i < nf; ++i)
    if (refine[keyed[i].second]) refined.push_back(keyed[i].second);
  std::vector<SideStats> refined_stats(chunk_count(refined.size(), kFacesPerChunk));
  std::vector<double> refined_largest(refined.size());
  parallel_chunks(
      refined.size(), kFacesPerChunk, parallelism, [&](size_t chunk, size_t begin, size_t end) {
        SampleMeasurer measurer(to, to_tree, sqr_slack);
        uint64_t rng = ~seed + chunk * 0x9e3779b97f4a7c15ull;
        for (size_t i = begin; i < end; ++i) {
          const Triangle& t = tris[refined[i]];
          for (int j = 0; j < 3; ++j) measurer.add(0.5 * (pos[t[j]] + pos[t[(j + 1) % 3]]), 0.0);
          refined_largest[i] =
              sample_face(measurer, from, refined[i], kRefineSamplesPerFace, 0.0, rng).largest;
        }
        refined_stats[chunk] = measurer.stats();
      });
  for (const SideStats& c : refined_stats) {
    stats.max = std::max(stats.max, c.max);
    stats.samples += c.samples;
  }
  // And the few faces holding the largest of those, densely: a peak inside a face (a chord
  // under a crest) is then found to a small part of the face.
  std::vector<std::pair<double, uint32_t>> peaks;  // (largest, index into refined)
  for (size_t i = 0; i < refined.size(); ++i) peaks.emplace_back(refined_largest[i], i);
  const size_t top = std::min(kPeakFaces, peaks.size());
  std::partial_sort(peaks.begin(), peaks.begin() + static_cast<ptrdiff_t>(top), peaks.end(),
                    [](const auto& x, const auto& y) {
                      return x.first > y.first || (x.first == y.first && x.second < y.second);
                    });
  {
    SampleMeasurer measurer(to, to_tree, sqr_slack);
    uint64_t rng = seed ^ 0x2545f4914f6cdd1dull;
    for (size_t i = 0; i < top; ++i)
      sample_face(measurer, from, refined[peaks[i].second], kPeakSamplesPerFace, 0.0, rng);
    stats.max = std::max(stats.max, measurer.stats().max);
    stats.samples += measurer.stats().samples;
  }
  // The RMS and mean stay the capped samples' alone: refined faces are chosen by those
  // samples' values, and weighing them apart (stratified) biases the rest low (-6.8 % on the
  // RMS of a 2.2M-face remesh against a 20M-sample reference).
}

// Samples `from` and measures every sample against `to` (a tree of the other surface).
SideStats measure_side(const TriangleMesh& from, const TriangleMesh& to, const AabbTree& to_tree,
                       const DistanceOptions& options, uint64_t seed) {
  const size_t samples_per_side = options.samples_per_side;
  const size_t max_automatic = options.max_automatic_samples;
  const Parallelism parallelism = options.parallelism;
  const auto& pos = from.positions;
  const auto& tris = from.triangles;
  const size_t nf = tris.size();
  const size_t nv = pos.size();

  std::vector<uint8_t> referenced(nv, 0);
  for (const Triangle& t : tris) {
    for (uint32_t v : t) {
      assert(v < nv);
      referenced[v] = 1;
    }
  }
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  size_t referenced_count = 0;
  for (size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    ++referenced_count;
    lo.minimize(pos[v]);
    hi.maximize(pos[v]);
  }

  // Visit faces along a Morton curve of their centroids, so that consecutive
  // samples are close whatever order the faces come in.
  std::vector<double> area(nf);
  std::vector<std::pair<uint64_t, uint32_t>> keyed(nf);
  const Vec3 extent = hi - lo;
  const double max_extent = std::max({extent[0], extent[1], extent[2]});
  const double cell = max_extent > 0 ? static_cast<double>((1u << 21) - 1) / max_extent : 0.0;
  for (size_t f = 0; f < nf; ++f) {
    const Vec3& a = pos[tris[f][0]];
    const Vec3& b = pos[tris[f][1]];
    const Vec3& c = pos[tris[f][2]];
    area[f] = 0.5 * ((b - a) % (c - a)).norm();
    const Vec3 g = ((a + b + c) / 3.0 - lo) * cell;
    uint64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      // Written so that a NaN lands in cell 0 instead of in an undefined conversion.
      const double x = g[k] > 0 ? std::min(g[k], static_cast<double>((1u << 21) - 1)) : 0.0;
      key |= spread_bits_21(static_cast<uint64_t>(x)) << k;
    }
    keyed[f] = {key, static_cast<uint32_t>(f)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> rank(nf);
  for (size_t i = 0; i < nf; ++i) rank[keyed[i].second] = static_cast<uint32_t>(i);

  // Faces around each vertex (CSR), to find each edge's faces without hashing.
  const VertexFaces around = vertex_faces(from);
  const std::vector<uint32_t>& first = around.first;
  const std::vector<uint32_t>& incident = around.faces;
  auto contains = [&](uint32_t f, uint32_t v) {
    return tris[f][0] == v || tris[f][1] == v || tris[f][2] == v;
  };
  // The faces of edge (u, v) are found among those of its endpoint with fewer,
  // so that a fan around one vertex of high valence costs O(F), not O(F^2).
  auto fewer_faces = [&](uint32_t& u, uint32_t& v) {
    if (first[v + 1] - first[v] < first[u + 1] - first[u]) std::swap(u, v);
  };
  const size_t automatic =
      std::max(kSamplesPerFace * nf, std::min(kMinSamples, kMaxSamplesPerFaceOfSmallMeshes * nf));
  // Capped, an eighth of a sample per face on top of the vertices at the least.
  const size_t cap = std::max(max_automatic, referenced_count + nf / 8);
  const bool capped = samples_per_side == 0 && automatic > cap;
  const size_t target = samples_per_side ? samples_per_side : capped ? cap : automatic;
  // An edge's midpoint is taken once, by the first face along the curve that has it.
  std::vector<uint8_t> owned_edges(nf, 0);
  std::vector<size_t> chunk_edges(chunk_count(nf, kFacesPerChunk), 0);
  // Capped, no edge midpoint is taken outside the refinement.
  if (!capped)
    parallel_chunks(nf, kFacesPerChunk, parallelism, [&](size_t chunk, size_t begin, size_t end) {
      for (size_t f = begin; f < end; ++f) {
        for (int j = 0; j < 3; ++j) {
          uint32_t u = tris[f][j], v = tris[f][(j + 1) % 3];
          if (u == v) continue;  // a repeated index is a zero-length edge, not an edge
          fewer_faces(u, v);
          bool is_owner = true;
          for (uint32_t i = first[u]; i < first[u + 1] && is_owner; ++i) {
            const uint32_t g = incident[i];
            if (g != f && rank[g] < rank[f] && contains(g, v)) is_owner = false;
          }
          // A face with a repeated index (u v u) lists one edge twice; take it once.
          for (int i = 0; i < j && is_owner; ++i) {
            const uint32_t x = tris[f][i], y = tris[f][(i + 1) % 3];
            if ((x == u && y == v) || (x == v && y == u)) is_owner = false;
          }
          if (is_owner) {
            owned_edges[f] |= static_cast<uint8_t>(1u << j);
            ++chunk_edges[chunk];
          }
        }
      }
    });
  size_t edge_count = 0;
  for (size_t c : chunk_edges) edge_count += c;
  // A vertex is measured once, by the first face along the curve that has it.
  std::vector<uint32_t> vertex_owner(nv, UINT32_MAX);
  for (size_t i = nf; i-- > 0;) {
    for (uint32_t v : tris[keyed[i].second]) vertex_owner[v] = static_cast<uint32_t>(i);
  }

  const size_t fixed = referenced_count + (capped ? 0 : edge_count);
  const size_t in_face = target > fixed ? target - fixed : 0;

  // In-face sample counts by error diffusion along the curve: proportional to
  // area, summing to `in_face`, and spread evenly instead of clumped by rounding.
  double total_area = 0;
  for (double a : area) total_area += a;
  std::vector<uint32_t> face_samples(nf, 0);
  {
    double cumulative = 0;
    uint64_t assigned = 0;
    for (size_t i = 0; i < nf; ++i) {
      const uint32_t f = keyed[i].second;
      cumulative += total_area > 0 ? static_cast<double>(in_face) * area[f] / total_area
                                   : static_cast<double>(in_face) / static_cast<double>(nf);
      const uint64_t upto = static_cast<uint64_t>(std::llround(cumulative));
      if (upto > assigned) {
        face_samples[f] = static_cast<uint32_t>(upto - assigned);
        assigned = upto;
      }
    }
  }
  // Each face's area is shared equally by its in-face samples and its three edge
  // midpoints: the midpoint rule alone is exact for quadratics (d^2 between
  // parallel planes), the in-face samples catch what varies inside the face.
  // Capped, each area sample stands for the same area (they are spread in proportion to it).
  auto share = [&](uint32_t f) {
    return capped ? total_area / static_cast<double>(std::max<size_t>(in_face, 1))
                  : area[f] / (3.0 + face_samples[f]);
  };

  const double coordinate_scale = std::max({lo.max_abs(), hi.max_abs(), max_extent});
  const double sqr_slack = std::pow(kBoundAbsoluteSlack * coordinate_scale, 2);
  // Capped: each face's area samples (largest, sum, sum of squares) and each vertex's distance.
  std::vector<FaceSums> face_sums(capped ? nf : 0);
  std::vector<float> vertex_largest(capped ? nv : 0);
  // Curve chunks measured on their own (own warm start, own random stream) and combined in
  // curve order: the same numbers for any thread count.
  std::vector<SideStats> chunk_stats(chunk_count(nf, kFacesPerChunk));
  parallel_chunks(nf, kFacesPerChunk, parallelism, [&](size_t chunk, size_t begin, size_t end) {
    SampleMeasurer measurer(to, to_tree, sqr_slack);
    uint64_t rng = seed + chunk * 0x9e3779b97f4a7c15ull;
    for (size_t i = begin; i < end; ++i) {
      const uint32_t f = keyed[i].second;
      const Triangle& t = tris[f];
      // Vertices feed the maxima only: the edge and face samples already carry the area.
      for (int j = 0; j < 3; ++j) {
        const uint32_t v = t[j];
        const bool repeated = (j > 0 && t[0] == v) || (j > 1 && t[1] == v);
        if (vertex_owner[v] != i || repeated) continue;
        const double d = measurer.add(pos[v], 0.0);
        if (capped) vertex_largest[v] = static_cast<float>(d);
      }
      for (int j = 0; j < 3 && !capped; ++j) {
        if (!(owned_edges[f] & (1u << j))) continue;
        uint32_t u = t[j], v = t[(j + 1) % 3];
        const Vec3 midpoint = 0.5 * (pos[u] + pos[v]);
        fewer_faces(u, v);
        double weight = 0;
        for (uint32_t k = first[u]; k < first[u + 1]; ++k) {
          const uint32_t g = incident[k];
          // A face with a repeated index is listed twice under it; count it once.
          if (k > first[u] && incident[k - 1] == g) continue;
          if (contains(g, v)) weight += share(g);
        }
        measurer.add(midpoint, weight);
      }
      const FaceSums sums = sample_face(measurer, from, f, face_samples[f], share(f), rng);
      if (capped) face_sums[f] = sums;
    }
    chunk_stats[chunk] = measurer.stats();
  });
  SideStats stats;
  for (const SideStats& c : chunk_stats) stats.merge(c);
  if (capped) {
    refine_maxima(from, {keyed, around, face_sums, vertex_largest}, to, to_tree, sqr_slack, seed,
                  parallelism, stats);
  }
  stats.bbox_diagonal = referenced_count ? (hi - lo).norm() : 0.0;
  stats.area = total_area;
  return stats;
}

// The distance once both trees are built.
SurfaceDistance distance_with_trees(const TriangleMesh& a, const TriangleMesh& b,
                                    const AabbTree& tree_a, const AabbTree& tree_b,
                                    const DistanceOptions& options) {
  // Different streams per side, so a and b = a do not sample the same points.
  uint64_t seed_a = options.seed, seed_b = options.seed ^ 0x5851f42d4c957f2dull;
  seed_a = splitmix64(seed_a);
  seed_b = splitmix64(seed_b);
  const SideStats ab = measure_side(a, b, tree_b, options, seed_a);
  const SideStats ba = measure_side(b, a, tree_a, options, seed_b);

  SurfaceDistance d;
  d.hausdorff_a_to_b = ab.max;
  d.hausdorff_b_to_a = ba.max;
  d.hausdorff = std::max(ab.max, ba.max);
  d.rms_a_to_b = ab.rms();
  d.rms_b_to_a = ba.rms();
  d.rms = std::max(d.rms_a_to_b, d.rms_b_to_a);
  if (ab.sum_w + ba.sum_w > 0) {
    d.mean = (ab.sum_wd + ba.sum_wd) / (ab.sum_w + ba.sum_w);
  } else {
    d.mean = (ab.sum_d + ba.sum_d) / static_cast<double>(ab.samples + ba.samples);
  }
  d.mean = std::min(d.mean, d.hausdorff);
  d.bbox_diagonal = ba.bbox_diagonal;
  if (d.bbox_diagonal > 0) {
    d.hausdorff_percent_bbox = 100 * d.hausdorff / d.bbox_diagonal;
    d.rms_percent_bbox = 100 * d.rms / d.bbox_diagonal;
  }
  d.samples_a = ab.samples;
  d.samples_b = ba.samples;
  d.sample_spacing_a = ab.spacing();
  d.sample_spacing_b = ba.spacing();
  return d;
}

}  // namespace

SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const DistanceOptions& options) {
  if (a.empty() && b.empty()) return {};
  if (a.empty() || b.empty())
    throw std::invalid_argument("surface_distance: exactly one of the two meshes is empty");
  // Both trees at once where there are two threads: on a 2.2M-face pair each takes 0.5 s.
  AabbTree tree_a, tree_b;
  parallel_chunks(2, 1, options.parallelism, [&](size_t chunk, size_t, size_t) {
    (chunk == 0 ? tree_a : tree_b) = AabbTree(chunk == 0 ? a : b);
  });
  return distance_with_trees(a, b, tree_a, tree_b, options);
}

SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const AabbTree& tree_b, const DistanceOptions& options) {
  if (a.empty() && b.empty()) return {};
  if (a.empty() || b.empty())
    throw std::invalid_argument("surface_distance: exactly one of the two meshes is empty");
  assert(tree_b.size() == b.triangles.size());
  return distance_with_trees(a, b, AabbTree(a, options.parallelism), tree_b, options);
}

std::ostream& operator<<(std::ostream& os, const SurfaceDistance& d) {
  // Formatted on the side so the caller's stream flags stay untouched.
  std::ostringstream s;
  s << std::setprecision(6);
  s << "SurfaceDistance{hausdorff=" << d.hausdorff << " (a->b " << d.hausdorff_a_to_b << ", b->a "
    << d.hausdorff_b_to_a << ", " << d.hausdorff_percent_bbox << "% of bbox), rms=" << d.rms
    << " (a->b " << d.rms_a_to_b << ", b->a " << d.rms_b_to_a << ", " << d.rms_percent_bbox
    << "% of bbox), mean=" << d.mean << ", bbox diagonal=" << d.bbox_diagonal
    << ", samples=" << d.samples_a << "/" << d.samples_b << "}";
  return os << s.str();
}

}  // namespace nonobtuse
