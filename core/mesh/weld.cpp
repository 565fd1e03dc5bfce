#include "mesh/weld.h"

#include <cstring>
#include <unordered_map>

namespace nonobtuse {

namespace {

struct BitKey {
  uint64_t x, y, z;
  bool operator==(const BitKey&) const = default;
};

struct BitKeyHash {
  size_t operator()(const BitKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= k.y + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
    h ^= k.z + 0x85EBCA77C2B2AE63ull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};

BitKey key_of(const Vec3& p) {
  // +0.0 and -0.0 are the same point; add 0.0 to fold them before taking bits.
  BitKey k;
  const double x = p[0] + 0.0, y = p[1] + 0.0, z = p[2] + 0.0;
  std::memcpy(&k.x, &x, 8);
  std::memcpy(&k.y, &y, 8);
  std::memcpy(&k.z, &z, 8);
  return k;
}

}  // namespace

// The rule, once: point -> index of its first occurrence, keyed by key_of.
using PointIndex = std::unordered_map<BitKey, uint32_t, BitKeyHash>;

// The same table for PositionWelder, but its own instantiation (a hasher type of its own): with
// two users of one instantiation g++ stops inlining the insertion into weld_by_position, which then
// costs 3% more instructions per weld.
struct WelderHash : BitKeyHash {};

class PositionWelder::Index {
 public:
  std::unordered_map<BitKey, uint32_t, WelderHash> map;
};

PositionWelder::PositionWelder(std::vector<Vec3>& positions)
    : index_(std::make_unique<Index>()), positions_(positions) {}

PositionWelder::~PositionWelder() = default;

void PositionWelder::reserve(size_t n) {
  index_->map.reserve(n);
}

uint32_t PositionWelder::add(const Vec3& p) {
  const auto [it, inserted] =
      index_->map.try_emplace(key_of(p), static_cast<uint32_t>(positions_.size()));
  if (inserted) positions_.push_back(p);
  return it->second;
}

// PositionWelder's loop, spelled out: a whole mesh welds without a call per vertex.
TriangleMesh weld_by_position(const TriangleMesh& mesh) {
  TriangleMesh out;
  PointIndex index;
  index.reserve(mesh.positions.size());
  std::vector<uint32_t> remap(mesh.positions.size());
  out.positions.reserve(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    auto [it, inserted] =
        index.try_emplace(key_of(mesh.positions[i]), static_cast<uint32_t>(out.positions.size()));
    if (inserted) out.positions.push_back(mesh.positions[i]);
    remap[i] = it->second;
  }
  out.triangles.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  }
  return out;
}

}  // namespace nonobtuse
