// What each stage of the `guaranteed` method reports, in the order the stages
// run (guaranteed_remeshing.h). Apart from their stage headers, so that
// GuaranteedReport can hold them by value without the public header pulling
// in every stage's interface; each stage header includes this.
#pragma once

#include <array>
#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace nonobtuse {

// classify_inside_outside (inside_outside.h).
struct InsideOutsideReport {
  std::array<int, 3> dims{0, 0, 0};  // samples per axis
  double h = 0;                      // cube edge, mesh units
  size_t samples = 0, inside_samples = 0;
  size_t evaluated_samples = 0;   // winding numbers evaluated through the BVH
  size_t propagated_samples = 0;  // derived from a neighbour across the faces between them
  // Classified a whole surface-free block at a time; layers shared by two
  // blocks count twice (capped at `samples`).
  size_t filled_samples = 0;
  size_t reoriented_faces = 0;    // by repair_orientation
  size_t open_edges = 0;          // input edges with one face, or whose faces do not cancel
  size_t non_manifold_edges = 0;  // input edges with more than two faces
  double seconds = 0;
  std::vector<std::string> warnings;
};

// extract_midpoint_surface (midpoint_cubes.h).
struct MidpointCubesReport {
  size_t cubes = 0;            // cubes visited (the grid's, plus the outside layer)
  size_t surface_cubes = 0;    // cubes the surface passes through
  size_t centre_vertices = 0;  // vertices placed at cube centres
  size_t vertices = 0, faces = 0;
  bool truncated = false;  // options.max_faces was reached: the mesh is empty
  double min_angle_deg = 0,
         max_angle_deg = 0;  // table angles of the cases used (exact up to rounding)
  std::vector<std::string> warnings;
};

// recover_thin_parts (thin_parts.h).
struct ThinPartReport {
  size_t input_points = 0;     // points of the input measured (vertices, plus points
                               // across triangles larger than a cell)
  size_t missed_points = 0;    // farther than the distance (all unsettled when none
                               // of their cell's corners touches a part to grow)
  size_t flipped_samples = 0;  // samples whose side changed
};

// repair_grid_components (grid_components.h).
struct GridComponentReport {
  size_t pieces = 0;      // inside components (6-connected)
  size_t voids = 0;       // outside components cut off from the exterior (18-connected)
  size_t joined = 0;      // pieces joined to another
  size_t opened = 0;      // voids opened to the exterior
  size_t unresolved = 0;  // extra components with no chain short enough
  size_t flipped_samples = 0;
};

// winding_jump_centre, cut_to_input (open_surface.h) and fit_boundary
// (boundary_fit.h): open input.
struct OpenSurfaceReport {
  bool open = false;                         // the input has boundary edges
  double threshold = 0.5;                    // the grid's winding-number threshold
  double threshold_spread = 0;               // range of the jump centres it was chosen from
  size_t input_loops = 0, output_loops = 0;  // boundary loops
  size_t removed_faces = 0;                  // midpoint-surface faces the cut took off
  size_t restored_faces = 0;         // given back: dropouts on the input, fans at pinched vertices
  size_t boundary_vertices = 0;      // of the output
  size_t boundary_moves = 0;         // boundary vertex moves towards the input's curves
  size_t trimmed_faces = 0;          // fans of boundary vertices left sticking out, removed
  size_t boundary_collapses = 0;     // boundary vertices merged with a neighbour to near the curves
  size_t boundary_faces_added = 0;   // notches closed and ears grown towards the curves
  size_t boundary_corners = 0;       // of the input's curves, each fitted by its nearest vertex
  double boundary_max_distance = 0;  // output boundary vertex to the curves, mesh units
  double boundary_mean_distance = 0;
};

// deform_to_fit, constrained_smoothing (deform_to_fit.h).
struct DeformReport {
  size_t moves = 0;        // accepted vertex moves
  size_t rejected = 0;     // QP optima the exact check refused at every step length
  size_t evaluations = 0;  // QPs solved
  int passes = 0;
  bool stopped = false;  // the stop token's time budget ran out
  DeformReport& operator+=(const DeformReport& o);
};

// decimate_nonobtuse, collapse_cones (nonobtuse_decimation.h).
struct DecimationReport {
  size_t collapses = 0;
  size_t evaluations = 0;  // candidate collapses placed by the QP
  size_t infeasible = 0;   // evaluations with no in-bound placement (cost infinite)
  size_t faces_before = 0, faces_after = 0;
  bool reached_target = false;
  bool stopped = false;  // the stop token's time budget ran out
};

// insert_apexes (apex_insertion.h).
struct ApexReport {
  size_t misses = 0;       // faces with a miss farther than the distance
  size_t face_splits = 0;  // 1-to-3 insertions made
  size_t edge_splits = 0;  // 2-to-4 insertions made
  size_t infeasible = 0;   // misses where no insertion kept the bound
  ApexReport& operator+=(const ApexReport& o) {
    misses += o.misses;
    face_splits += o.face_splits;
    edge_splits += o.edge_splits;
    infeasible += o.infeasible;
    return *this;
  }
};

std::ostream& operator<<(std::ostream& os, const InsideOutsideReport& r);
std::ostream& operator<<(std::ostream& os, const MidpointCubesReport& r);
std::ostream& operator<<(std::ostream& os, const DeformReport& r);
std::ostream& operator<<(std::ostream& os, const DecimationReport& r);

}  // namespace nonobtuse
