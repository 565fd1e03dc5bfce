// Wavefront OBJ: whole-file bytes to one indexed TriangleMesh and back.
//
// Read: `v x y z [w ...]` (values after z, such as w or colours, ignored) and `f` with `i`,
// `i/t`, `i//n`, `i/t/n` corners, 1-based or negative (relative to the vertices defined so far);
// positive indices may refer to vertices defined later in the file. Everything else (vt, vn, o,
// g, s, usemtl, mtllib, l, p, `#` comments, unknown statements) is ignored. Line continuations
// (`\` at the end of a line) are not supported.
// - Vertices are kept exactly in file order, including vertices no face references (no
//   welding); decimal values parse exactly to the correctly rounded double.
// - Polygons are fan-triangulated (corner 0, k, k+1); degenerate faces (repeated indices) are
//   kept. A file without faces gives a mesh without faces (the caller decides if that is bad).
//
// Refused, with an InputError whose message starts `name:line`:
// - kMalformed: a vertex with fewer than 3 coordinates or a bad number, a face with fewer than 3
//   corners or a bad index;
// - kOutOfRange: index 0, a negative index before that many vertices, a positive index beyond
//   the file's vertices (the message names the face and the index);
// - kNonFinite: a NaN or Inf coordinate (also 1e400, which overflows; names the vertex);
// - kTooLarge: more than 2^32-1 vertices.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>
#include <string_view>

namespace nonobtuse {

// Reads OBJ text; `name` starts every error message.
TriangleMesh read_obj(std::string_view bytes, const std::string& name);

// OBJ text: `v x y z` with 17 significant digits (reads back bit-exactly), `f a b c` 1-based.
std::string write_obj(const TriangleMesh& mesh);

}  // namespace nonobtuse
