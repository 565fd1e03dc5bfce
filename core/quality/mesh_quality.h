// Per-mesh quality measurement: the numbers the quality report is built from
// (angles against the [θmin, θmax] bound, topology, edge lengths, extent).
// Serialisation lives outside core/; this header only fills a plain struct.
#pragma once

#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "quality/angle_bounds.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <vector>

namespace nonobtuse {

// Quality is measured against the angle bound the output must meet.
using QualityOptions = AngleBounds;

struct TriangleAngles {
  double min_deg = 0, max_deg = 0;  // smallest and largest corner angle, degrees
};

// Tolerance of is_obtuse() / is_below_min(), degrees. It absorbs the rounding
// of the angle computation itself (an exact right angle must not read as
// 90.00000000000001° > 90°); it does NOT absorb float32 rounding of the
// coordinates, which can move a rotated right angle by ~1e-5°.
inline constexpr double kAngleToleranceDeg = 1e-6;

// Smallest and largest corner angle of triangle (a, b, c), each corner computed
// as atan2(|e1 x e2|, e1 . e2) in double (accurate near 0°, 90° and 180°, unlike acos).
// A zero-area triangle counts as min 0°, max 180°: a repeated vertex, a
// zero-length edge, collinear corners (|e1 x e2| <= 1e-14 * longest_edge^2) or
// a non-finite coordinate.
TriangleAngles triangle_angles(const Vec3& a, const Vec3& b, const Vec3& c);

// True if the largest angle exceeds θmax by more than kAngleToleranceDeg.
bool is_obtuse(double max_deg, double max_angle_deg = 90);
// True if the smallest angle is below θmin by more than kAngleToleranceDeg.
bool is_below_min(double min_deg, double min_angle_deg = 30);

struct EdgeLengthStats {
  double min = 0, mean = 0, max = 0;  // mesh units
};

struct MeshQuality {
  size_t vertices = 0;               // positions in the mesh (as given)
  size_t unreferenced_vertices = 0;  // positions used by no triangle
  size_t faces = 0;
  size_t boundary_edges = 0;      // undirected edges with exactly one incident face
  size_t non_manifold_edges = 0;  // undirected edges with more than two incident faces
  // Referenced vertices whose incident faces form more than one fan (bow-tie).
  // Faces around a vertex are joined through every edge at it they share, so a
  // non-manifold edge is reported in non_manifold_edges only, not here as well.
  size_t non_manifold_vertices = 0;
  size_t inconsistently_oriented_edges = 0;  // two-face edges both faces traverse the same way
  size_t components = 0;      // connected components of the faces, joined through shared vertices
  size_t boundary_loops = 0;  // boundary edges chained through shared vertices within one fan
  long euler_characteristic = 0;                // V_referenced - E + F
  size_t degenerate_faces = 0;                  // zero-area faces as triangle_angles() defines them
  double min_angle_deg = 0, max_angle_deg = 0;  // over all faces (0/0 for an empty mesh)
  double mean_min_angle_deg = 0;                // mean over faces of each face's smallest angle
  size_t obtuse_triangles = 0;                  // is_obtuse
  size_t triangles_below_min_angle = 0;         // is_below_min
  size_t triangles_outside_bound = 0;           // either of the two
  // All 3F corner angles in 10° bins [0,10), ..., [170,180]; 180° goes into the
  // last bin; an angle within kAngleToleranceDeg below a bin edge counts in the
  // upper bin. A degenerate face contributes 0°, 0° and 180°.
  std::array<size_t, 18> angle_histogram{};
  // Valence (number of distinct neighbour vertices) -> number of referenced vertices.
  std::map<size_t, size_t> valence_histogram;
  EdgeLengthStats edge_length;                // over undirected edges
  double area = 0;                            // sum of face areas, mesh units squared
  Vec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};  // over referenced vertices
  double bbox_diagonal = 0;
  double min_angle_bound_deg = 30, max_angle_bound_deg = 90;  // the options used

  // Every face inside [θmin, θmax]; an empty mesh meets any bound.
  bool bound_met() const { return faces > 0 ? triangles_outside_bound == 0 : true; }
};

// Measures `mesh` against the angle bound in `options`. O(F log F) time in the
// worst case (O(V + F) when valences are bounded), O(V + F) memory.
// Edges are the undirected vertex pairs of the faces; the self-loop of a face
// with a repeated index is not an edge. Empty mesh: all counts zero.
// \pre every triangle index < mesh.positions.size() (asserted).
// The work is spread over `parallelism`; the numbers are the same for any thread count.
MeshQuality measure_quality(const TriangleMesh& mesh, const QualityOptions& options = {},
                            Parallelism parallelism = {});

// The angle part of measure_quality alone (vertices, faces, degenerate faces, area, the angle
// extremes, mean, counts and histogram; the rest as for an empty mesh): for a comparison that
// needs no topology, e.g. before and after storing. A third of measure_quality's time.
MeshQuality measure_angles(const TriangleMesh& mesh, const QualityOptions& options = {},
                           Parallelism parallelism = {});

// MeshQuality::components alone (faces joined through shared vertices), for
// callers that need nothing else: O(F) with one word per vertex.
size_t count_components(const TriangleMesh& mesh);

// Indices of the faces outside [θmin, θmax] (is_obtuse or is_below_min), ascending.
std::vector<uint32_t> faces_outside_bound(const TriangleMesh& mesh,
                                          const QualityOptions& options = {});

// One-line summary for logs and test failures.
std::ostream& operator<<(std::ostream& os, const MeshQuality& q);

}  // namespace nonobtuse
