// Repair at the edge: turns the triangles of one unit, as a file gives them
// (duplicates, degenerate faces, bow-ties, fins, mixed orientation), into an
// oriented 2-manifold with boundary that every method accepts, and counts
// what it changed (as CGAL's orient_polygon_soup and
// duplicate_non_manifold_vertices do).
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace nonobtuse {

struct RepairReport {
  // Vertices at exactly the position of an earlier one (±0 alike), merged
  // into it: OBJ, PLY, OFF and STL keep a file's vertices as written, and
  // unwelded seams would read as holes.
  size_t welded_vertices = 0;
  size_t degenerate_faces = 0;  // faces repeating a vertex index (no area, no valid edges): dropped
  size_t duplicate_faces = 0;   // the same three vertices as an earlier face, either way round
  // Faces of zero area with three distinct vertices (collinear corners, see
  // triangle_angles): removed, their middle vertex inserted into the face
  // across their longest edge so the surface stays closed where it was.
  size_t zero_area_faces = 0;
  size_t non_manifold_edges = 0;     // edges with more than two faces, cut down to two
  size_t non_manifold_vertices = 0;  // vertices whose faces form several fans: one vertex per fan
  size_t vertices_added = 0;         // by those splits and cuts
  size_t flipped_faces = 0;          // turned to agree with the rest of their component
  // Two-face edges cut because the faces could not agree across them: no
  // orientation fits (a Möbius band), or a cut-off part still met there.
  size_t cut_edges = 0;
  size_t unreferenced_vertices = 0;  // positions no face uses: dropped

  // Whether any of the above happened (the mesh came out changed).
  bool changed() const;
  RepairReport& operator+=(const RepairReport& other);
};

// Repairs `mesh` so that to_openmesh accepts it, keeping the surface as the
// file shows it:
// - vertices at the same position become one (weld_by_position);
// - faces repeating an index are dropped; of faces with the same three
//   vertices the first is kept;
// - a zero-area face is removed by splitting the face across its longest
//   edge at the face's middle vertex (a T-junction closed), or dropped where
//   that edge has no other face or more than one;
// - an edge with more than two faces keeps the two that continue each other
//   best (opposite directions, the flattest pair) and the others are cut
//   off there, so a fin becomes a sheet of its own;
// - each vertex becomes one vertex per fan of faces joined through its
//   edges (bow-ties split); every copy after the first moves 1e-4 of the
//   way towards the centroid of its fan (more where float32 would undo it),
//   so that a reader welding by position does not join them again;
// - each component is oriented as most of its area already is; where no
//   orientation agrees (a Möbius band), the edge that disagrees is cut, as
//   is any edge where the fans would still put a third face;
// - unreferenced positions are dropped.
// A mesh that needs none of this is returned as it is (same positions, same
// order). Same input, same output. \pre every index < mesh.positions.size().
TriangleMesh repair_mesh(const TriangleMesh& mesh, RepairReport* report = nullptr);

// One warning naming every kind of repair made ("repaired: 2 duplicate faces
// dropped, ..."), or nothing when none was made.
void append_warnings(const RepairReport& report, std::vector<std::string>& warnings);

std::ostream& operator<<(std::ostream& os, const RepairReport& r);

}  // namespace nonobtuse
