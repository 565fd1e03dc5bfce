// Texture coordinates and normals that a mesh file stores per face corner (OBJ's `vt` and `vn`
// lines and the `v/vt/vn` references of its faces), kept beside the positions so that attributes
// can be carried over by a later stage; the writers ignore them for now.
#pragma once

#include "mesh/triangle_mesh.h"

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace nonobtuse {

struct CornerAttributes {
  // A corner that references no texcoord (or no normal).
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

  std::vector<std::array<double, 3>> texcoords;  // u, v, w as written (missing v, w are 0)
  std::vector<Vec3> normals;                     // as written, not normalised
  // Corner k of triangle t of the mesh as read (after fan triangulation, before any repair or
  // welding) is entry 3t+k, an index into texcoords / normals or kNone. A list is empty when no
  // corner references that kind; otherwise it has 3 entries per triangle.
  std::vector<uint32_t> corner_texcoords;
  std::vector<uint32_t> corner_normals;

  bool empty() const { return texcoords.empty() && normals.empty(); }
};

}  // namespace nonobtuse
