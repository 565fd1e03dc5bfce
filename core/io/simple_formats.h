// Readers and writers for the simple interchange formats: Wavefront OBJ, OFF, Stanford PLY and
// STL. They turn whole-file bytes into one indexed TriangleMesh and back.
//
// All readers:
// - keep vertices exactly in file order, including vertices no face references (no welding),
//   except STL, which stores no shared vertices: its corners are welded by bitwise-equal position
//   in first-seen order;
// - parse decimal numbers exactly to double; PLY float32 values widen to double exactly;
// - fan-triangulate polygons (corner 0, k, k+1) and keep degenerate faces (repeated indices);
// - return a mesh without faces without complaint (the caller decides whether that is an error);
// - throw InputError for bad data, never crash and never allocate from a declared count that the
//   remaining bytes could not hold. Messages start with `name`, then the line (text) or byte
//   offset (binary), then what is wrong. Codes: kMalformed (syntax, bad numbers, missing
//   coordinates, a face with fewer than 3 corners), kOutOfRange (face index; the message names the
//   face and the index), kNonFinite (NaN/Inf coordinate; names the vertex), kTruncated (data ends
//   before a declared size), kTooLarge (more than 2^32-1 vertices), kBadMagic, kUnsupported.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>
#include <string_view>

namespace nonobtuse {

// OBJ: `v x y z [w ...]` (extra values such as colours ignored) and `f` with `i`, `i/t`, `i//n`,
// `i/t/n` corners, 1-based or negative (relative) indices; positive indices may refer to vertices
// defined later in the file. Everything else (vt, vn, o, g, s, usemtl, mtllib, l, p, comments,
// unknown statements) is ignored. Line continuations (`\` at the end of a line) are not supported.
TriangleMesh read_obj(std::string_view bytes, const std::string& name);

// OFF and its variants COFF, NOFF, CNOFF, STOFF, ... (header `[ST][C][N]OFF`): one vertex or face
// per line, columns after x y z (or after a face's indices) ignored. 4OFF, nOFF and binary OFF
// throw kUnsupported. `#` starts a comment.
TriangleMesh read_off(std::string_view bytes, const std::string& name);

// PLY: ascii, binary_little_endian and binary_big_endian. Vertex positions are the `x`, `y`, `z`
// properties of element `vertex` (any scalar type, other properties skipped); faces are the
// `vertex_indices` (or `vertex_index`) list of element `face` with integer count and index types.
// Other elements and properties are skipped.
TriangleMesh read_ply(std::string_view bytes, const std::string& name);

// STL: binary when the size is exactly 84 + 50 n for the declared n (even if the header starts
// with "solid"), otherwise ascii (`solid ... facet normal ... outer loop vertex x y z ... endloop
// endfacet ... endsolid`, several solids allowed). Normals and attributes are ignored.
TriangleMesh read_stl(std::string_view bytes, const std::string& name);

// OBJ text: `v x y z` with 17 significant digits (reads back bit-exactly), `f a b c` 1-based.
std::string write_obj(const TriangleMesh& mesh);

// OFF text with 17 significant digits (reads back bit-exactly).
std::string write_off(const TriangleMesh& mesh);

// Binary little-endian PLY: double x y z, `list uchar int vertex_indices` (exact).
// \pre fewer than 2^31 vertices (indices are written as int32).
std::string write_ply(const TriangleMesh& mesh);

// Binary STL. Lossy: positions are rounded to float32 and vertex sharing is lost (read_stl welds
// bitwise-equal corners back, so unreferenced vertices disappear and vertices that round to the
// same float32 position merge). Normals are computed per facet; the header does not start with
// "solid".
std::string write_stl(const TriangleMesh& mesh);

}  // namespace nonobtuse
