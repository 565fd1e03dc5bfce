// Object File Format (OFF, Geomview): whole-file bytes to one indexed TriangleMesh and back.
//
// Read: the header `[ST][C][N]OFF` (OFF, COFF, NOFF, CNOFF, STOFF, ...), then the vertex, face
// and edge counts (on the header line or the next), one vertex per line (`x y z`, further
// columns such as colours or normals ignored) and one face per line (`n i1 ... in`, columns
// after the indices, e.g. a face colour, ignored). `#` starts a comment; blank lines are skipped.
// - Vertices are kept exactly in file order, including unreferenced ones (no welding); decimal
//   values parse exactly to the correctly rounded double.
// - Polygons are fan-triangulated (corner 0, k, k+1); degenerate faces are kept. A file without
//   faces gives a mesh without faces.
// - A declared count is checked against what the remaining bytes could hold before anything is
//   reserved.
//
// Refused, with an InputError whose message starts `name:line`:
// - kBadMagic: an empty file or no OFF header;
// - kUnsupported: 4OFF, nOFF (4D or nD vertices) and binary OFF;
// - kMalformed: missing or bad counts, a vertex with fewer than 3 coordinates or a bad number, a
//   face with fewer than 3 corners, fewer indices than it declares or a bad index;
// - kOutOfRange: a face index outside [0, vertex count) (names the face and the index);
// - kNonFinite: a NaN or Inf coordinate (names the vertex);
// - kTruncated: the file ends before the declared vertices and faces (or cannot hold them);
// - kTooLarge: more than 2^32-1 vertices declared, or a count beyond 64 bits.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>
#include <string_view>

namespace nonobtuse {

// Reads OFF text; `name` starts every error message.
TriangleMesh read_off(std::string_view bytes, const std::string& name);

// OFF text with 17 significant digits (reads back bit-exactly).
std::string write_off(const TriangleMesh& mesh);

}  // namespace nonobtuse
