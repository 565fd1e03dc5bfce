// Midpoint marching cubes with a case table whose triangles all have their
// angles in [30°, 90°] (seeds 001 and 002): the initial mesh of the
// `guaranteed` method.
#pragma once

#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/stage_reports.h"  // MidpointCubesReport
#include "remesh/guaranteed/voxel_grid.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

// How a cube face whose inside corners are diagonally opposite (the
// marching-cubes ambiguity) is cut. The rule looks at that face's 4 corners
// only, so the two cubes sharing the face always cut it the same way.
enum class AmbiguousFaceRule {
  kSeparateInside,  // each inside corner is cut off on its own: inside regions stay apart
  kJoinInside,      // each outside corner is cut off: inside regions join through the face
};

// Which in-bound triangulation of a polygon the table takes.
enum class TriangulationPolicy {
  kBestMinAngle,    // the largest minimum angle; ties go to diagonals (fewer triangles)
  kFewestVertices,  // diagonals whenever some diagonal triangulation is in bound, else the fan
};

// Cube-local vertex codes of the table: 0..11 are the midpoints of the cube's
// edges, 12 is the cube centre. Corner c of the unit cube is at
// (c & 1, (c >> 1) & 1, (c >> 2) & 1); edge e = 4 * axis + (u + 2 v) joins
// the two corners that differ along `axis`, where (u, v) are the corners'
// other two coordinates in increasing axis order.
inline constexpr int kCubeCentre = 12;
std::array<int, 2> cube_edge_corners(int edge);  // lower corner first
Vec3 midpoint_cube_vertex(int code);             // on the unit cube [0, 1]^3

// One of the 256 corner configurations (bit c set = corner c inside).
struct MidpointCase {
  // Counter-clockwise seen from the outside corners, over the codes above.
  std::vector<std::array<uint8_t, 3>> triangles;
  int polygons = 0;     // closed loops of the midpoint surface in the cube
  int centre_fans = 0;  // loops triangulated by a fan from the centre (<= 1 per cube)
  double min_angle_deg = 90, max_angle_deg = 0;  // over `triangles`; 90 / 0 when empty
  bool in_bound = true;           // every triangle within [30°, 90°] (1e-9° tolerance)
  bool needs_centre = false;      // some polygon has no in-bound diagonal triangulation
  double min_dihedral_deg = 180;  // between triangles sharing an edge inside the cube; 180 = flat
};

struct MidpointCaseTable {
  AmbiguousFaceRule rule = AmbiguousFaceRule::kSeparateInside;
  TriangulationPolicy policy = TriangulationPolicy::kBestMinAngle;
  std::array<MidpointCase, 256> cases;
  double min_angle_deg = 90, max_angle_deg = 0;  // over the whole table
  int configurations_with_centre = 0;            // cases using the centre vertex
  int configurations_needing_centre = 0;         // cases with needs_centre
  double min_dihedral_deg = 180;                 // over the whole table
};

// Derives the table: for each configuration, the face segments of every cube
// face (a segment per sign-changing pair of face edges, ambiguous faces cut
// by `rule`), chained into closed polygons, each polygon triangulated by an
// in-bound option chosen by `policy` among all its diagonal triangulations
// and the fan from the cube centre. A diagonal joining two midpoints of one
// cube face is never used: it would lie in that face, where the neighbouring
// cube may put the same edge. Options that fold two triangles onto each other
// (dihedral < 1°) are out. At most one polygon per cube gets the centre (the
// one that loses most without it), so the centre vertex stays manifold.
// Deterministic; a few milliseconds.
MidpointCaseTable build_midpoint_case_table(
    AmbiguousFaceRule rule, TriangulationPolicy policy = TriangulationPolicy::kBestMinAngle);

// The table for (rule, policy), built once per process (immutable, thread-safe).
const MidpointCaseTable& midpoint_case_table(
    AmbiguousFaceRule rule, TriangulationPolicy policy = TriangulationPolicy::kBestMinAngle);

struct MidpointCubesOptions {
  AmbiguousFaceRule ambiguous_faces = AmbiguousFaceRule::kSeparateInside;  // default: separate
  // Default: best minimum angle (more centre vertices, angles in [35.26°, 90°]
  // with fewer triangles near 35°); kFewestVertices keeps the mesh smaller.
  TriangulationPolicy policy = TriangulationPolicy::kBestMinAngle;
  // Stop (and return an empty mesh, report.truncated) once the surface has
  // more faces than this: a caller's guard against shapes that would need
  // far more faces than it wants; 0 = no limit (default).
  size_t max_faces = 0;
};

// Extracts the midpoint surface between the inside and the outside samples of
// `grid`: vertices at the midpoints of sign-changing grid edges (shared by
// the up to four cubes around the edge, so the mesh is welded) and at the
// centres of cubes whose case needs a centre fan. Samples beyond the grid are
// outside, so the result is a closed, consistently oriented 2-manifold
// (counter-clockwise seen from outside) with no boundary, possibly with
// several components; every triangle has its angles in [35.26°, 90°] up to
// rounding of the positions (origin + h * index). Empty when no sample is
// inside. O(number of samples) time, O(output) memory.
TriangleMesh extract_midpoint_surface(const VoxelGrid& grid,
                                      const MidpointCubesOptions& options = {},
                                      MidpointCubesReport* report = nullptr);

}  // namespace nonobtuse
