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

#include <string>
#include <string_view>

namespace nonobtuse {

// Reads a PLY file; `name` starts every error message.
TriangleMesh read_ply(std::string_view bytes, const std::string& name);

// Binary little-endian PLY: double x y z, `list uchar int vertex_indices` (exact).
// \pre fewer than 2^31 vertices (indices are written as int32).
std::string write_ply(const TriangleMesh& mesh);

}  // namespace nonobtuse
