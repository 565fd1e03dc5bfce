// The `guaranteed` method (seeds 001 and 002): every triangle inside
// [θmin, 90°] by construction at every step. Midpoint marching cubes over a
// winding-number grid gives a closed [35°, 90°] mesh; deform-to-fit then moves
// it onto the input with every vertex move inside its feasible region, and
// nonobtuse decimation brings it to the target size.
#pragma once

#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/apex_insertion.h"
#include "remesh/guaranteed/deform_to_fit.h"
#include "remesh/guaranteed/grid_components.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/guaranteed/nonobtuse_decimation.h"
#include "remesh/guaranteed/thin_parts.h"
#include "remesh/stage.h"

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace nonobtuse {

struct GuaranteedOptions {
  double target_edge_length = 0;  // mesh units, > 0
  double min_angle_deg = 30;      // θmin, in [0, 35]; the table's own minimum is 35.26°
  double alpha = 0.5;             // fit vs smoothness weight of deform-to-fit (seed 002)
  double feature_angle_deg = 60;  // input edges sharper than this are snapped to; 180 = none
  // First grid cube size as a multiple of the target edge length (the grid
  // is redone once at the size that gives target_faces); default 1.29, which
  // lands within 10% on the shared meshes.
  double cell_factor = 1.29;
  // The grid is sized for this many times target_faces, and decimation takes
  // the excess off; default 1 (no decimation).
  double oversampling = 1.0;
  // Output face count: the nonobtuse decimation stops there; 0 = what an
  // isotropic remesher makes at target_edge_length (1.13 A / (sqrt(3)/4 L^2)).
  uint64_t target_faces = 0;
  int fit_passes = 3;  // greedy passes of each deform-to-fit call, >= 1; default 3
  int fit_rounds = 1;  // fit rounds after decimation, each after a smoothing pass; default 1
};

struct GuaranteedReport {
  InsideOutsideReport grid;
  MidpointCubesReport cubes;
  ThinPartReport thin_parts;       // of the grid that was used
  GridComponentReport components;  // pieces joined and voids opened on it
  DeformReport fit;
  DecimationReport decimation;
  DecimationReport cones;  // low-valence vertices off the input collapsed (collapse_cones)
  size_t feature_edges = 0, feature_corners = 0;  // of the input
  size_t feature_vertices = 0;                    // output vertices matched to them
  double feature_mean_distance = 0;  // from a matched vertex to its curve or corner, at the end
  size_t flips = 0;                  // edge flips towards the input
  size_t valence_flips = 0;          // flips that freed pinned low-valence vertices
  size_t missed_pulls = 0;           // output vertices pulled towards input points left far off
  ApexReport apexes;                 // vertices inserted where the pulls left misses
  double seconds_grid = 0, seconds_fit = 0, seconds_decimate = 0;
  std::vector<std::string> warnings;
};

// Remeshes `input` (triangles, possibly open, non-manifold or inconsistently
// oriented: only its winding number matters) into a closed, oriented
// 2-manifold with every angle in [min_angle_deg, 90°] as stored in float32.
// Open input is closed where the winding number says so (holes capped);
// InputError (kUnsupported) when the grid finds no inside at all (a single
// sheet), and (kTooLarge) when the grid would exceed its sample limit by far.
// Throws Cancelled when `stop` is cancelled (checked between stages); when
// its time budget is spent, fitting and decimation stop early (the mesh is in
// bound throughout) with a warning.
TriangleMesh remesh_guaranteed(const TriangleMesh& input, const GuaranteedOptions& options,
                               const StopToken& stop = {}, GuaranteedReport* report = nullptr);

}  // namespace nonobtuse
