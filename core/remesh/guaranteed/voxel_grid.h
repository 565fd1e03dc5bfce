// The regular grid of inside/outside samples that joins the two first stages
// of the guaranteed method: classify_inside_outside() fills it, and
// extract_midpoint_surface() turns it into the initial [30°, 90°] mesh.
#pragma once

#include "mesh/triangle_mesh.h"

#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

// Samples at origin + h * (i, j, k) for 0 <= i < dims[0], 0 <= j < dims[1],
// 0 <= k < dims[2]; sample (i, j, k) is inside[i + dims[0] * (j + dims[1] * k)].
// Samples beyond the grid count as outside.
struct VoxelGrid {
  Vec3 origin{0, 0, 0};
  double h = 1;                      // cube edge length, mesh units, > 0
  std::array<int, 3> dims{0, 0, 0};  // samples per axis, >= 0
  std::vector<uint8_t> inside;       // 1 = inside, 0 = outside; size dims[0] * dims[1] * dims[2]

  VoxelGrid() = default;
  VoxelGrid(const Vec3& origin_, double h_, std::array<int, 3> dims_)
      : origin(origin_), h(h_), dims(dims_), inside(size_t(dims_[0]) * dims_[1] * dims_[2], 0) {}

  size_t index(int i, int j, int k) const {
    return size_t(i) + size_t(dims[0]) * (size_t(j) + size_t(dims[1]) * size_t(k));
  }
  bool in_range(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
  }
  // False beyond the grid, so that the extracted surface is always closed.
  bool is_inside(int i, int j, int k) const {
    return in_range(i, j, k) && inside[index(i, j, k)] != 0;
  }
  void set(int i, int j, int k, bool value) {
    assert(in_range(i, j, k));
    inside[index(i, j, k)] = value ? 1 : 0;
  }
  Vec3 point(int i, int j, int k) const { return origin + h * Vec3(i, j, k); }
  size_t count_inside() const {
    size_t n = 0;
    for (uint8_t v : inside) n += v;
    return n;
  }
};

}  // namespace nonobtuse
