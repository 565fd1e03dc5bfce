// Wavefront OBJ: whole-file bytes to one indexed TriangleMesh and back.
//
// Read: `v x y z [w ...]` (values after z, such as w or colours, ignored) and `f` with `i`,
// `i/t`, `i//n`, `i/t/n` corners, 1-based or negative (relative to the vertices defined so far);
// positive indices may refer to vertices defined later in the file. Everything else (o, g, s,
// usemtl, mtllib, l, p, `#` comments, unknown statements) is ignored, and so are `vt` and `vn`
// unless the caller asks for them. Line continuations (`\` at the end of a line) are not
// supported.
// - Vertices are kept exactly in file order, including vertices no face references (no
//   welding); decimal values parse exactly to the correctly rounded double.
// - Polygons are fan-triangulated (corner 0, k, k+1); degenerate faces (repeated indices) are
//   kept. A file without faces gives a mesh without faces (the caller decides if that is bad).
// - With `attributes`: `vt u [v [w]]` and `vn x y z` in file order, and each triangle corner's
//   t and n references (resolved like vertex indices, negative ones relative to the vt / vn lines
//   so far, split by the same fan), as corner_attributes.h describes. A bad reference or value
//   (no number, 0, out of range, a `vn` without 3 finite numbers) does not refuse the file, whose
//   geometry is fine: that kind (texcoords or normals) is dropped whole and `warnings` gets one
//   line naming the line, face and index.
//
// Refused, with an InputError whose message starts `name:line`:
// - kMalformed: a vertex with fewer than 3 coordinates or a bad number, a face with fewer than 3
//   corners or a bad vertex index;
// - kOutOfRange: vertex index 0, a negative index before that many vertices, a positive index
//   beyond the file's vertices (the message names the face and the index);
// - kNonFinite: a NaN or Inf coordinate (also 1e400, which overflows; names the vertex);
// - kTooLarge: more than 2^32-1 vertices.
#pragma once

#include "io/corner_attributes.h"
#include "mesh/triangle_mesh.h"
#include "mesh/vertex_attributes.h"

#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

// Reads OBJ text; `name` starts every error message.
TriangleMesh read_obj(std::string_view bytes, const std::string& name);
// The same, also filling `attributes` (replaced) and appending to `warnings`.
TriangleMesh read_obj_with_attributes(std::string_view bytes, const std::string& name,
                                      CornerAttributes& attributes,
                                      std::vector<std::string>& warnings);

// OBJ text: `v x y z` with 17 significant digits (reads back bit-exactly), `f a b c` 1-based.
std::string write_obj(const TriangleMesh& mesh);
// The same with each corner's texture coordinates and normal from `attributes`, which belongs to
// `mesh` (its corners per triangle, its attribute vertices' positions in `mesh`): TEXCOORD_0 as
// `vt u v'` with v' = 1 - v (the reader's flip undone) and NORMAL as `vn x y z`, one line per
// attribute vertex in order, faces `f v/t/n` (or `v/t`, `v//n` with one of the two); other
// channels have no place in OBJ and are not written.
std::string write_obj(const TriangleMesh& mesh, const VertexAttributes& attributes);

}  // namespace nonobtuse
