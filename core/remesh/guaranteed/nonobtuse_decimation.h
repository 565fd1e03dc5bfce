// Nonobtuse decimation (seed 002, Section 4): edge collapses in order of
// quadric cost, the merged vertex placed by the same constrained QP as
// deform-to-fit over the merged one-ring's feasible region, so that every
// triangle stays inside the bound after every collapse.
#pragma once

#include "mesh/openmesh_convert.h"
#include "remesh/guaranteed/ring_check.h"
#include "remesh/guaranteed/stage_reports.h"  // DecimationReport
#include "remesh/guaranteed/surface_fit.h"
#include "remesh/stage.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

struct DecimationOptions {
  size_t target_faces = 0;  // stop at or below this many faces
  double alpha = 0.5;       // fit (quadric) vs smoothness weight of the placement, in (0, 1]
  RingCheckOptions bound = {};
  // Polled every 256 collapses (every 1024 edges while queueing): once its time budget is spent,
  // decimation stops (every triangle still in bound). Not owned; nullptr = never stops.
  const StopToken* stop = nullptr;
};

// Collapses edges, cheapest first, until the mesh has at most target_faces
// faces or no collapse can keep the bound. The cost of collapsing (u, v) into
// w is the mean squared distance of w to the input planes near u and near v
// (SurfaceFit); w minimises alpha * that + (1 - alpha) * |w - centroid|^2 over
// the linearised feasible region of the merged ring, built around an in-bound
// start (the edge's midpoint or an end), and is checked exactly as stored
// (float32). Boundary edges and vertices are kept. Costs are lazy: an edge is
// re-placed when it reaches the front of the queue and re-queued if its cost
// rose past the next one. Collects garbage at the end.
// \pre every triangle within the bound.
void decimate_nonobtuse(TriMesh& mesh, const SurfaceFit& fit, const DecimationOptions& options,
                        DecimationReport* report = nullptr);

// A vertex of valence 4 or less cannot lie flat inside [θmin, 90°] (its
// angles would sum to 360° with none above 90°): on a curved part it stays
// a cone, off the input, whatever the fit does. Each interior one farther
// than min_distance from the input is collapsed into the neighbour (placed
// as decimation places it) where that keeps the bound at least cost.
// Returns the kept neighbours, to refit. Deleted elements stay marked (no
// garbage collection): vertex indices keep their meaning. With max_valence
// above 4, vertices of higher valence jammed off the input by their
// neighbours' angles go too, but only into a placement at most half their
// distance from the input.
// \pre every triangle within the bound.
std::vector<uint32_t> collapse_cones(TriMesh& mesh, const SurfaceFit& fit,
                                     const DecimationOptions& options, double min_distance,
                                     DecimationReport* report = nullptr, size_t max_valence = 4);

}  // namespace nonobtuse
