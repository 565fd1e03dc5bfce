#include "mesh/weld.h"

#include <bit>
#include <cstring>

namespace nonobtuse {

namespace {

struct BitKey {
  uint64_t x, y, z;
  bool operator==(const BitKey&) const = default;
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

uint64_t hash_of(const BitKey& k) {
  uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
  h ^= std::rotl(k.y * 0xC2B2AE3D27D4EB4Full, 21);
  h ^= std::rotl(k.z * 0x165667B19E3779F9ull, 42);
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 32);
}

}  // namespace

// The rule, once: point -> index of its first occurrence among the welded positions. Open
// addressing over those indices, with a hash fragment per slot so that a probe rarely reads a
// position: a node-based map cost one allocation per point, and on a 1.1M-vertex upload the
// allocations and the page faults of their memory were most of the read (its welds 24 % of it).
class PositionWelder::Index {
 public:
  explicit Index(const std::vector<Vec3>& positions) : positions_(positions) { rehash(16); }

  void reserve(size_t n) {
    size_t want = 16;
    while (want < n + n / 2) want *= 2;  // load at most 2/3
    if (want > slots_.size()) rehash(want);
  }

  // The index of the point equal to p, or `fresh` (then recorded) when there is none.
  uint32_t find_or_add(const Vec3& p, uint32_t fresh) {
    if (3 * (size_ + 1) > 2 * slots_.size()) rehash(2 * slots_.size());
    const BitKey key = key_of(p);
    const uint64_t h = hash_of(key);
    const uint32_t tag = static_cast<uint32_t>(h >> 32);
    for (size_t i = h & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.index == kEmpty) {
        s = {fresh, tag};
        ++size_;
        return fresh;
      }
      if (s.tag == tag && key_of(positions_[s.index]) == key) return s.index;
    }
  }

 private:
  static constexpr uint32_t kEmpty = UINT32_MAX;
  struct Slot {
    uint32_t index, tag;
  };

  void rehash(size_t n) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(n, Slot{kEmpty, 0});
    mask_ = n - 1;
    for (const Slot& s : old) {
      if (s.index == kEmpty) continue;
      size_t i = hash_of(key_of(positions_[s.index])) & mask_;
      while (slots_[i].index != kEmpty) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }

  const std::vector<Vec3>& positions_;  // the welded positions the slots index
  std::vector<Slot> slots_;
  size_t mask_ = 0, size_ = 0;
};

PositionWelder::PositionWelder(std::vector<Vec3>& positions)
    : index_(std::make_unique<Index>(positions)), positions_(positions) {}

PositionWelder::~PositionWelder() = default;

void PositionWelder::reserve(size_t n) {
  index_->reserve(n);
}

uint32_t PositionWelder::add(const Vec3& p) {
  const uint32_t fresh = static_cast<uint32_t>(positions_.size());
  const uint32_t i = index_->find_or_add(p, fresh);
  if (i == fresh) positions_.push_back(p);
  return i;
}

TriangleMesh weld_by_position(const TriangleMesh& mesh) {
  TriangleMesh out;
  std::vector<uint32_t> remap(mesh.positions.size());
  {
    PositionWelder welder(out.positions);
    // A quarter: meshes split at seams have few duplicates, an STL-like soup about six per
    // point, and a table sized for the soup's every corner is mostly empty slots that miss the
    // cache (slower than the two doublings this costs the other kind).
    welder.reserve(mesh.positions.size() / 4);
    out.positions.reserve(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) remap[i] = welder.add(mesh.positions[i]);
  }
  out.triangles.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  }
  return out;
}

}  // namespace nonobtuse
