// How the positions a remesher makes end up in the file: float32 coordinates (glTF, STL; the
// text formats print the same values exactly), in the space the file holds the unit in.
//
// Why a remesher needs to know: the bound is measured on the file as read back. Rounding moves
// a coordinate by up to |p|·2⁻²⁴, which on a face 1e-4 of the mesh's size turns its angles by
// hundredths of a degree, more than any fixed margin allows for. A candidate position rounded
// as it will be stored, before it is scored, is scored as a viewer will see it.
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Geometry>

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

  // p as a reader of the file gets it back, in the remeshing space: bit for bit what the writer
  // stores and decodes (core/io/mesh_writer.cpp), so that what is scored is what is written.
  Vec3 round(const Vec3& p) const;

 private:
  PositionStorage(bool float32, const std::optional<Eigen::Affine3d>& to_world);

  bool float32_;
  std::optional<Eigen::Affine3d> to_world_, to_stored_;
};

}  // namespace nonobtuse
