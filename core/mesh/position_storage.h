// How the positions a remesher makes end up in the file: float32 coordinates (glTF, STL; the
// text formats print the same values exactly), in the space the file holds the unit in.
//
// Why a remesher needs to know: the bound is measured on the file as read back. Rounding moves
// a coordinate by up to |p|·2⁻²⁴, which on a face 1e-4 of the mesh's size turns its angles by
// hundredths of a degree, more than any fixed margin allows for. Such a face, scored on its
// positions as they will be stored (round), is scored as a viewer will see it; a face of
// ordinary size (max_turn below the margin) needs no rounding: the margin covers what storing
// does.
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace nonobtuse {

class PositionStorage {
 public:
  // Positions kept as computed, in double precision.
  static PositionStorage exact() { return PositionStorage(false, std::nullopt); }
  // float32 in the remeshing space itself, or (with `to_world`, the map from the stored space
  // to the remeshing space: pipeline/view_space.h) float32 in the stored space, mapped back.
  static PositionStorage float32(const std::optional<Eigen::Affine3d>& to_world = std::nullopt) {
    return PositionStorage(true, to_world);
  }

  bool is_exact() const { return !float32_; }

  // An upper bound on |round(p) - p|.
  double max_shift(const Vec3& p) const;

  // Radians: an upper bound on how far storing a, b, c can turn an angle of their triangle. To
  // first order an angle turns by at most 2 s / |edge| for each of its two edges, s the largest
  // shift of a vertex, so 4 s / its shortest edge (infinite for a zero-length edge).
  double max_turn(const Vec3& a, const Vec3& b, const Vec3& c) const {
    if (!float32_) return 0;
    const double shortest2 = std::min({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()});
    const double s = std::max({max_shift(a), max_shift(b), max_shift(c)});
    return shortest2 > 0 ? 4 * s / std::sqrt(shortest2) : std::numeric_limits<double>::infinity();
  }

  // p as a reader of the file gets it back, in the remeshing space: bit for bit what the writer
  // stores and decodes (core/io/mesh_writer.cpp), so that what is scored is what is written.
  Vec3 round(const Vec3& p) const;

 private:
  PositionStorage(bool float32, const std::optional<Eigen::Affine3d>& to_world);

  bool float32_;
  std::optional<Eigen::Affine3d> to_world_, to_stored_;
  double stretch_ = 1;  // an upper bound on to_world's linear norm (Frobenius)
};

}  // namespace nonobtuse
