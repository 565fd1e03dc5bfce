#include "remesh/local/input_orientation.h"

namespace nonobtuse::local {
namespace {

// Least |sum of area-weighted normals| / sum of areas for an orientation to
// count (0.9: the faces within about 25° of their mean); below it the input
// is not flat at that scale (a crease, a thin part) and nothing is relaxed.
constexpr double kMinCoherence = 0.9;

}  // namespace

Vec3 InputOrientation::normal_near(const Vec3& p) {
  if (around_.first.empty()) build();
  const uint32_t t = surface_.closest_point(p).triangle;
  if (!known_[t]) {
    normal_[t] = smoothed(t);
    known_[t] = 1;
  }
  return normal_[t];
}

void InputOrientation::build() {
  around_ = vertex_faces(input_);
  normal_.assign(input_.triangles.size(), Vec3(0, 0, 0));
  known_.assign(input_.triangles.size(), 0);
  face_seen_.assign(input_.triangles.size(), 0);
  vertex_seen_.assign(input_.positions.size(), 0);
}

Vec3 InputOrientation::smoothed(uint32_t t) {
  const Triangle& tt = input_.triangles[t];
  const Vec3 centre =
      (input_.positions[tt[0]] + input_.positions[tt[1]] + input_.positions[tt[2]]) / 3.0;
  ++stamp_;
  queue_.assign(tt.begin(), tt.end());
  for (uint32_t v : tt) vertex_seen_[v] = stamp_;
  Vec3 sum(0, 0, 0);
  double total = 0;
  for (size_t i = 0; i < queue_.size(); ++i) {
    const uint32_t v = queue_[i];
    for (uint32_t k = around_.first[v]; k < around_.first[v + 1]; ++k) {
      const uint32_t f = around_.faces[k];
      if (face_seen_[f] == stamp_) continue;
      face_seen_[f] = stamp_;
      const Triangle& g = input_.triangles[f];
      const Vec3 &a = input_.positions[g[0]], &b = input_.positions[g[1]];
      const Vec3 n = (b - a) % (input_.positions[g[2]] - a);
      sum += n;
      total += n.norm();
      for (uint32_t w : g) {
        if (vertex_seen_[w] == stamp_) continue;
        vertex_seen_[w] = stamp_;
        if ((input_.positions[w] - centre).sqrnorm() <= radius2_) queue_.push_back(w);
      }
    }
  }
  // Across a crease or around a thin part the normals cancel: no one
  // orientation there.
  const double n = sum.norm();
  return n > kMinCoherence * total && n > 0 ? sum / n : Vec3(0, 0, 0);
}

}  // namespace nonobtuse::local
