// STL (stereolithography), binary and ascii: whole-file bytes to one indexed TriangleMesh and
// back.
//
// Read: binary when the size is exactly 84 + 50 n for the declared n (even if the header starts
// with "solid"), otherwise ascii (`solid ... facet normal ... outer loop vertex x y z ... endloop
// endfacet ... endsolid`, keywords in any case, several solids allowed). Normals and attributes
// are ignored; a facet with more than 3 vertices is fan-triangulated.
// - STL stores no shared vertices: corners are welded by core/mesh/weld's rule (equal
//   coordinates, +0.0 and -0.0 one point), so the mesh is the one an OBJ of the same surface
//   describes. Binary float32 values widen to double exactly; ascii values parse to the
//   correctly rounded double.
//
// Refused, with an InputError whose message starts with `name`, then the line (ascii) or byte
// offset (binary):
// - kMalformed: an unexpected keyword, a bad number, a facet with fewer than 3 vertices, or a
//   file that is neither ascii nor of the binary size its header declares (larger);
// - kNonFinite: a NaN or Inf coordinate (names the triangle or facet);
// - kTruncated: an ascii file ending inside a solid, or a binary file shorter than its header
//   or declared triangles;
// - kTooLarge: more than 2^32-1 distinct vertices.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>
#include <string_view>

namespace nonobtuse {

// Reads an STL file; `name` starts every error message.
TriangleMesh read_stl(std::string_view bytes, const std::string& name);

// Binary STL. Lossy: positions are rounded to float32 and vertex sharing is lost (read_stl welds
// equal corners back, so unreferenced vertices disappear and vertices that round to the same
// float32 position merge). Normals are computed per facet; the header does not start with
// "solid".
std::string write_stl(const TriangleMesh& mesh);

}  // namespace nonobtuse
