#include "mesh/vertex_attributes.h"

#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace nonobtuse {

AttributeRule rule_of(const AttributeChannel& channel) {
  const std::string& n = channel.name;
  if (n == "NORMAL") return AttributeRule::kNormal;
  if (n.starts_with("JOINTS_")) return AttributeRule::kJoints;
  if (n.starts_with("WEIGHTS_")) return AttributeRule::kWeights;
  // Feature ids and other integer application data name things: a mix of two ids is a third,
  // unrelated one.
  if (n.starts_with("_FEATURE_ID_") ||
      (n.starts_with("_") && channel.component_type != 5126 && !channel.normalized)) {
    return AttributeRule::kNearest;
  }
  return AttributeRule::kInterpolate;
}

const AttributeChannel* VertexAttributes::find(const std::string& name) const {
  for (const AttributeChannel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

constexpr uint32_t kUnset = std::numeric_limits<uint32_t>::max();

bool same_values(const std::vector<AttributeChannel>& channels, uint32_t a, uint32_t b,
                 double tolerance) {
  for (const AttributeChannel& c : channels) {
    const size_t n = static_cast<size_t>(c.components);
    if (tolerance == 0) {
      // Bitwise: a seam is where the file stores different numbers, however close.
      if (std::memcmp(&c.values[a * n], &c.values[b * n], n * sizeof(double)) != 0) return false;
      continue;
    }
    for (size_t i = 0; i < n; ++i) {
      if (!(std::abs(c.values[a * n + i] - c.values[b * n + i]) <= tolerance)) return false;
    }
  }
  return true;
}

}  // namespace

void merge_equal_attribute_vertices(VertexAttributes& attributes, size_t welded_vertices,
                                    double tolerance) {
  const size_t count = attributes.size();
  std::vector<uint32_t> merged(count, kUnset);
  // The kept vertices at each position (new numbering) in the order they were kept: a list
  // through `next`, from first[p] to last[p].
  std::vector<uint32_t> first(welded_vertices, kUnset), last(welded_vertices, kUnset), next;
  std::vector<uint32_t> kept_old;  // new -> old
  for (Triangle& t : attributes.corners) {
    for (uint32_t& a : t) {
      if (merged[a] == kUnset) {
        const uint32_t p = attributes.position_of[a];
        for (uint32_t k = first[p]; k != kUnset; k = next[k]) {
          if (same_values(attributes.channels, kept_old[k], a, tolerance)) {
            merged[a] = k;
            break;
          }
        }
        if (merged[a] == kUnset) {
          const uint32_t k = static_cast<uint32_t>(kept_old.size());
          merged[a] = k;
          kept_old.push_back(a);
          next.push_back(kUnset);
          (first[p] == kUnset ? first[p] : next[last[p]]) = k;
          last[p] = k;
        }
      }
      a = merged[a];
    }
  }
  std::vector<uint32_t> position_of(kept_old.size());
  for (size_t k = 0; k < kept_old.size(); ++k) position_of[k] = attributes.position_of[kept_old[k]];
  attributes.position_of = std::move(position_of);
  for (AttributeChannel& c : attributes.channels) {
    const size_t n = static_cast<size_t>(c.components);
    std::vector<double> values(kept_old.size() * n);
    for (size_t k = 0; k < kept_old.size(); ++k) {
      for (size_t i = 0; i < n; ++i) values[k * n + i] = c.values[kept_old[k] * n + i];
    }
    c.values = std::move(values);
  }
}

VertexAttributes make_vertex_attributes(const TriangleMesh& raw, const TriangleMesh& welded,
                                        std::vector<AttributeChannel> channels) {
  assert(raw.triangles.size() == welded.triangles.size());
  VertexAttributes out;
  out.channels = std::move(channels);
  out.corners = raw.triangles;
  out.position_of.assign(raw.positions.size(), 0);
  for (size_t t = 0; t < raw.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) out.position_of[raw.triangles[t][k]] = welded.triangles[t][k];
  }
  merge_equal_attribute_vertices(out, welded.positions.size());
  return out;
}

namespace {

// Whether two attribute vertices of one position would show a visible jump.
bool values_jump(const std::vector<AttributeChannel>& channels, uint32_t a, uint32_t b) {
  if (a == b) return false;
  const double cos_1deg = std::cos(M_PI / 180);
  for (const AttributeChannel& c : channels) {
    const size_t n = static_cast<size_t>(c.components);
    const double* x = &c.values[a * n];
    const double* y = &c.values[b * n];
    if (rule_of(c) == AttributeRule::kNormal && n == 3) {
      const double dot = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
      const double len = std::sqrt((x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) *
                                   (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]));
      if (!(dot >= cos_1deg * len)) return true;
      continue;
    }
    for (size_t i = 0; i < n; ++i)
      if (!(std::abs(x[i] - y[i]) <= 1e-6)) return true;
  }
  return false;
}

}  // namespace

std::vector<Segment> seam_segments(const VertexAttributes& attributes, const TriangleMesh& welded) {
  std::vector<Segment> seams;
  if (attributes.empty()) return seams;
  // Per undirected welded edge: the attribute vertices of its first face at its lower and higher
  // end, and whether it is already known to be a seam.
  struct Seen {
    uint32_t low = 0, high = 0;
    bool seam = false;
  };
  std::unordered_map<uint64_t, Seen> edges;
  edges.reserve(welded.triangles.size() * 2);
  for (size_t t = 0; t < welded.triangles.size(); ++t) {
    const Triangle& w = welded.triangles[t];
    const Triangle& c = attributes.corners[t];
    for (int k = 0; k < 3; ++k) {
      const int l = (k + 1) % 3;
      const bool flip = w[l] < w[k];
      const uint32_t lo = flip ? w[l] : w[k], hi = flip ? w[k] : w[l];
      const Seen here{flip ? c[l] : c[k], flip ? c[k] : c[l]};
      auto [it, inserted] = edges.try_emplace(uint64_t{lo} << 32 | hi, here);
      if (inserted || it->second.seam) continue;
      if (values_jump(attributes.channels, it->second.low, here.low) ||
          values_jump(attributes.channels, it->second.high, here.high)) {
        it->second.seam = true;
        seams.push_back({welded.positions[lo], welded.positions[hi]});
      }
    }
  }
  return seams;
}

}  // namespace nonobtuse
