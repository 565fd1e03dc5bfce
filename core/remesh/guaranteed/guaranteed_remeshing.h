// The `guaranteed` method (seeds 001 and 002): every triangle inside
// [θmin, 90°] by construction, at every step, as stored in float32. Each
// stage starts from an in-bound mesh and only makes changes that keep it so:
//
//  1. Grid (inside_outside.h, midpoint_cubes.h). The input's generalized
//     winding number on a float-exact grid, and the midpoint marching-cubes
//     surface between its inside and outside samples: closed, oriented, every
//     angle in [35.26°, 90°]. The cell size starts at cell_factor x the target
//     edge length and is recalibrated until the surface has about
//     target_faces x oversampling faces (halved first while nothing is inside,
//     for a target coarser than the shape).
//  2. Grid repair (thin_parts.h, grid_components.h). Parts thinner than a cell
//     that the samples missed are grown back, and pieces or voids the input
//     does not have are joined or opened, on the grid: no later vertex move
//     could undo either. When the surface still loses, merges or leaves out
//     parts, a finer grid that holds them all within 2x target_faces is
//     used instead, with a warning giving the face count the shape needed.
//  3. Fit (deform_to_fit.h, feature_snapping.h). Deform-to-fit moves the
//     vertices onto the input, each inside the feasible region of its ring;
//     vertices near the input's creases are then pulled onto them, and edges
//     flipped where the other diagonal follows the input more closely.
//  4. Decimation (nonobtuse_decimation.h), when the fitted surface has more
//     than 10% more faces than the target: edge collapses in quadric order,
//     each placement in bound.
//  5. Finishing fits: smoothing and refitting (fit_rounds), then collapses of
//     low-valence cones left off the input, pulls towards input points the
//     surface still misses, and new apex vertices where the pulls cannot
//     reach (apex_insertion.h).
//  6. Topology check against the input: a warning where the grid's
//     resolution changed it.
//
// Open input (open_surface.h, boundary_fit.h): stage 1 thresholds at the
// winding number's jump centre and cuts the closed surface back to the
// input; stage 2's grid repairs are skipped (they assume a closed volume);
// after the first fit, stage 3 moves the boundary onto the input's boundary
// curves, their corners included, merging boundary vertices and growing
// triangles where moves alone cannot reach them (boundary_fit.h).
//
// What each stage did is in GuaranteedReport (stage_reports.h).
#pragma once

#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "remesh/guaranteed/stage_reports.h"
#include "remesh/stage.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace nonobtuse {

struct GuaranteedOptions {
  double target_edge_length = 0;  // mesh units, > 0
  double min_angle_deg = 30;      // θmin, in [0, 35]; the table's own minimum is 35.26°
  double alpha = 0.5;             // fit vs smoothness weight of deform-to-fit (seed 002)
  double feature_angle_deg = 60;  // input edges sharper than this are snapped to; 180 = none
  // First grid cube size as a multiple of the target edge length (the grid
  // is then redone, up to 4 times, at the size that gives target_faces);
  // default 1.29, which lands within 10% on the shared meshes.
  double cell_factor = 1.29;
  // The grid is sized for this many times target_faces, and decimation takes
  // the excess off; default 1 (no decimation).
  double oversampling = 1.0;
  // Output face count: the nonobtuse decimation stops there; 0 = what an
  // isotropic remesher makes at target_edge_length (1.13 A / (sqrt(3)/4 L^2)).
  uint64_t target_faces = 0;
  int fit_passes = 3;  // greedy passes of each deform-to-fit call, >= 1; default 3
  int fit_rounds = 1;  // fit rounds after decimation, each after a smoothing pass; default 1
  // Input edges where its attributes jump, snapped to like creases (FeatureOptions::seams).
  std::span<const Segment> seams = {};
  // Threads for the data-parallel parts (the input's tree, the fit terms);
  // the output is the same for any count.
  Parallelism parallelism = {};
};

struct GuaranteedReport {
  InsideOutsideReport grid;        // stage 1: the grid that was used
  MidpointCubesReport cubes;       // stage 1-2: its midpoint surface, after the repairs
  ThinPartReport thin_parts;       // stage 2: parts grown back on that grid
  GridComponentReport components;  // stage 2: pieces joined and voids opened on it
  DeformReport fit;                // stages 3 and 5: every fit and smoothing call, summed
  DecimationReport decimation;     // stage 4
  DecimationReport cones;  // stage 5: low-valence vertices off the input collapsed (collapse_cones)
  size_t feature_edges = 0, feature_corners = 0;  // of the input
  size_t feature_vertices = 0;                    // output vertices matched to them
  double feature_mean_distance = 0;  // from a matched vertex to its curve or corner, after stage 3
  size_t flips = 0;                  // edge flips towards the input
  size_t valence_flips = 0;          // flips that freed pinned low-valence vertices
  size_t missed_pulls = 0;           // output vertices pulled towards input points left far off
  ApexReport apexes;                 // vertices inserted where the pulls left misses
  OpenSurfaceReport open;            // open input: threshold, cut and boundary fit
  double seconds_grid = 0;           // stages 1-2
  double seconds_fit = 0;            // stages 3 and 5
  double seconds_decimate = 0;       // stage 4
  std::vector<std::string> warnings;
};

// Remeshes `input` (triangles, possibly open, non-manifold or inconsistently
// oriented: only its winding number matters) into an oriented 2-manifold
// with every angle in [min_angle_deg, 90°] as stored in float32. Closed input
// gives a closed mesh. Open input (issue 17) gives an open one: the grid is
// thresholded at the centre of the winding number's jump across the input
// (winding_jump_centre), its surface cut back to the part on the input
// (cut_to_input: caps over holes and the surface spanning beyond the
// boundary go), and the boundary fitted onto the input's boundary curves
// (fit_boundary); holes stay holes, sheets stay sheets, and the output faces
// the input's way. Empty input gives an empty mesh. Parts thinner than about
// a cell may split or vanish (the report warns when the topology changed:
// components, boundary loops, or a closed input's Euler characteristic).
//
// Throws std::invalid_argument for options out of range or a target above
// 10M faces; InputError kOutOfRange when the input's extent overflows a
// double, kUnsupported when the grid finds no inside at all, or no part of an
// open input's surface on it, and kTooLarge when the midpoint surface would need more than about
// 4x the target's faces (a needle or spike far thinner than the rest).
// Throws Cancelled when `stop` is cancelled (checked between stages); when
// its time budget is spent, fitting and decimation stop early and the
// finishing stages are skipped (the mesh is in bound throughout), with a
// warning.
TriangleMesh remesh_guaranteed(const TriangleMesh& input, const GuaranteedOptions& options,
                               const StopToken& stop = {}, GuaranteedReport* report = nullptr);

}  // namespace nonobtuse
