// Stanford PLY (ascii, binary_little_endian, binary_big_endian): whole-file bytes to one
// indexed TriangleMesh and back.
//
// Read: vertex positions are the scalar `x`, `y`, `z` properties of element `vertex` (any
// scalar type, in any order); faces are the `vertex_indices` (or `vertex_index`) list of element
// `face` and triangle strips the same list of element `tristrips` (as Stanford's scanning tools
// wrote them). List counts and indices may have any PLY scalar type (char/int8 ... double/float64)
// as long as their values are whole numbers. Every other element and property, lists included,
// is skipped by its declared types; `comment` and `obj_info` lines are ignored.
// - Vertices are kept exactly in file order, including unreferenced ones (no welding); ascii
//   values parse exactly to double and float32 values widen to double exactly.
// - Polygons are fan-triangulated (corner 0, k, k+1); degenerate faces are kept. A file without
//   faces or strips gives a mesh without faces.
// - Strips: -1 ends a strip and starts the next (so does the largest value of an unsigned index
//   type, 255/65535/2^32-1, when it is no vertex index). Triangle j of a strip is (s[j], s[j+1],
//   s[j+2]) for even j and (s[j+1], s[j], s[j+2]) for odd j, counted from the strip's start, so
//   all keep the orientation of the first; triangles with a repeated index (the joints strippers
//   insert) are skipped. With both elements, triangles come in the order of the elements.
// - Every declared count is checked against what the bytes after the header could hold before
//   anything is reserved.
//
// Refused, with an InputError whose message starts with `name`, then the line (header, ascii
// body) or byte offset (binary body):
// - kBadMagic: a first line other than `ply`;
// - kUnsupported: another format than the three above;
// - kMalformed: a bad header line or property type, no format line, a missing x/y/z property or
//   face/tristrips index list, two vertex, face or tristrips elements, a bad number, a list count
//   that is negative or fractional, a face with fewer than 3 corners, a fractional index;
// - kOutOfRange: a face or strip index outside [0, vertex count) other than a restart (names
//   the face or strip and the index);
// - kNonFinite: a NaN or Inf coordinate (names the vertex);
// - kTruncated: no end_header, or data ending before the declared elements;
// - kTooLarge: more than 2^32-1 vertices declared, or a count beyond 64 bits.
#pragma once

#include "mesh/triangle_mesh.h"

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

// Per-vertex data a PLY file may hold besides positions, one entry per file vertex (empty when
// the file has none of that kind): colours as `red green blue [alpha]` (also `r g b a`,
// `diffuse_red ...`) as fractions in [0, 1] (integers over their type's range, floats as they
// are unless one exceeds 1, then over 255; alpha 1 when absent), normals as `nx ny nz` (or
// `normal_x ...`) as written, texture coordinates as `u v` (or `s t`, `texture_u texture_v`,
// `texture_s texture_t`, `texcoord_u texcoord_v`) as written (v up, like OBJ's).
struct PlyVertexData {
  std::vector<std::array<double, 4>> colours;
  int colour_components = 0;  // 3, or 4 with alpha
  std::vector<Vec3> normals;
  std::vector<std::array<double, 3>> texcoords;  // u, v, 0
  std::vector<std::string> unread;  // kinds the file has only in part ("colours", ...), skipped
};

// Reads a PLY file; `name` starts every error message.
TriangleMesh read_ply(std::string_view bytes, const std::string& name);
// The same, also filling `data` (replaced) with its per-vertex data.
TriangleMesh read_ply(std::string_view bytes, const std::string& name, PlyVertexData& data);

// Binary little-endian PLY: double x y z, `list uchar int vertex_indices` (exact).
// \pre fewer than 2^31 vertices (indices are written as int32).
std::string write_ply(const TriangleMesh& mesh);

}  // namespace nonobtuse
