// Texture coordinates and normals that a mesh file stores per face corner (OBJ's `vt` and `vn`
// lines and the `v/vt/vn` references of its faces), as the reader finds them, and their
// translation into the per-vertex attributes (mesh/vertex_attributes.h) that remeshing carries
// over and the glTF writer stores, so that an OBJ's UVs and normals reach the output like a glTF
// primitive's.
#pragma once

#include "mesh/triangle_mesh.h"
#include "mesh/vertex_attributes.h"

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
  std::vector<std::array<double, 4>> colours;    // r, g, b, a in [0, 1] (PLY's per vertex)
  int colour_components = 3;                     // 4 when alpha was given
  // Corner k of triangle t of the mesh as read (after fan triangulation, before any repair or
  // welding) is entry 3t+k, an index into texcoords / normals or kNone. A list is empty when no
  // corner references that kind; otherwise it has 3 entries per triangle.
  std::vector<uint32_t> corner_texcoords;
  std::vector<uint32_t> corner_normals;
  std::vector<uint32_t> corner_colours;

  bool empty() const { return texcoords.empty() && normals.empty() && colours.empty(); }
};

// The attributes of `mesh` (the triangles `corners` was read with, vertices as the file lists
// them) as glTF has them:
// - texcoords become TEXCOORD_0 (u, 1 - v: OBJ's v axis points up the image, glTF's down from its
//   top-left corner); a w other than 0 is dropped with a warning (glTF's are 2D);
// - normals become NORMAL, normalised;
// - colours become COLOR_0 (VEC3, or VEC4 with alpha).
// A kind that some corners lack (no reference, or a normal of zero length) is dropped whole, with
// a warning naming it: glTF has no "no value" for a vertex, and made-up UVs would be wrong. Corners
// at one position with equal values share an attribute vertex, also when the file repeats the
// vertex (the attribute vertex then belongs to the first of them), so what stays apart at one
// position is a seam. `name` starts each warning.
VertexAttributes to_vertex_attributes(const TriangleMesh& mesh, const CornerAttributes& corners,
                                      const std::string& name, std::vector<std::string>& warnings);

}  // namespace nonobtuse
