// Deform-to-fit (seed 002, Section 3): moves the vertices of a mesh whose
// triangles are all inside [θmin, 90°] towards the input surface, one vertex
// at a time inside the linearised feasible region of its one-ring, so that
// the bound holds after every single move; alternated with constrained
// tangential smoothing, which spreads the vertices and enlarges the regions.
#pragma once

#include "mesh/openmesh_convert.h"
#include "parallel/parallel_for.h"
#include "remesh/guaranteed/ring_check.h"
#include "remesh/guaranteed/stage_reports.h"  // DeformReport
#include "remesh/guaranteed/surface_fit.h"
#include "remesh/stage.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace nonobtuse {

struct DeformOptions {
  double alpha = 0.5;      // weight of the fit term against the smoothness term, in (0, 1]
  int max_passes = 8;      // greedy passes over the vertices per fit call, >= 1; default 8
  double min_gain = 1e-5;  // a move must gain this x (mean ring edge)^2; default 1e-5
  double smooth_normal_stiffness = 10;  // smoothing: weight of normal motion vs tangential
  RingCheckOptions bound = {};          // θmin, θmax (90 only: the region is seed 002's), margin
  // Sharp features: true (and the point) for a vertex that should go onto
  // an input feature curve or corner instead of onto the surface's planes;
  // smoothing leaves such vertices alone.
  std::function<bool(int vertex, const Vec3& x, Vec3* target)> feature_target = {};
  // Polled every 1024 vertices (edges, in the flips): once its time budget
  // is spent, the call stops early (the mesh is valid at every point: each
  // move keeps the bound). Not owned; nullptr = never stops.
  const StopToken* stop = nullptr;
  // Threads for the fit terms of each pass; the moves stay in their greedy
  // order, so the result is the same for any count.
  Parallelism parallelism = {};
};

// Greedy constrained fit: each pass visits the vertices whose neighbourhood
// changed, best expected gain first, and moves each to the minimiser of
// alpha * D(x) + (1 - alpha) * |x - C|^2 in its feasible region, where D is the
// mean squared distance to the planes around the closest input triangle
// (SurfaceFit) and C the ring's centroid. Boundary vertices stay. Positions
// are kept float32-representable. \pre every triangle within the bound.
// With `seeds`, the first pass visits only those vertices and their rings
// (after a local change); later passes follow the moves as always.
void deform_to_fit(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& options,
                   DeformReport* report = nullptr, const std::vector<uint32_t>* seeds = nullptr);

// Edge flips towards the input: an edge whose midpoint is far from the input
// surface is flipped when the other diagonal's midpoint is much closer and
// both new triangles are inside the bound (shrunk by the margin) and keep
// the old orientation. The midpoint surface's connectivity crosses the
// input's creases; these flips let edges follow them once the crease
// vertices are on. `passes` sweeps over the edges; returns the flips made.
// `touched` (if given) receives the vertices of the flipped edges' quads.
size_t fit_flips(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& options, int passes,
                 std::vector<uint32_t>* touched = nullptr);

// Flips that free vertices the midpoint surface leaves as cones: a vertex
// of valence 3 or 4 can only lie flat with all its angles at exactly 90°
// (valence 5 with little room), so where the surface must flatten (a tip of
// its stair steps) the bound pins it up to half a cell off the input. An
// interior vertex of valence <= 5 farther than `min_distance` from the input gets one of its link
// edges flipped (the opposite vertex joins its ring; neither end of the old
// edge drops below valence 4) and may move at the same time (towards or onto
// the input, or to its new ring's centroid): the new fan must be inside the
// bound (shrunk by the margin) and keep the orientation. Of the feasible
// (flip, position) pairs, the one closest to the input. Returns the flips
// made; `touched` (if given) receives the vertices of their quads.
size_t valence_flips(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& options,
                     double min_distance, std::vector<uint32_t>* touched = nullptr);

// One pass of constrained smoothing: each vertex, in index order, moves
// towards its ring centroid projected onto its tangent plane, inside its
// feasible region (normal motion penalised by smooth_normal_stiffness).
void constrained_smoothing(TriMesh& mesh, const DeformOptions& options,
                           DeformReport* report = nullptr);

}  // namespace nonobtuse
