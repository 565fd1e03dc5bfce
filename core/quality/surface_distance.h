// Two-sided distance between two triangle surfaces (Hausdorff, RMS, mean), the
// approximation-error part of the quality report. Metro-style: dense
// deterministic sampling of each surface, exact point-to-surface distance to the
// other one through an AabbTree.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"

#include <cstddef>
#include <cstdint>
#include <iosfwd>

namespace nonobtuse {

struct DistanceOptions {
  // Samples per side, >= 0; default 0 = automatic: max(6 * faces, 100000). Every
  // referenced vertex and every edge midpoint is always sampled (so a side can get
  // more than this); the remainder is spread over the faces in proportion to area.
  size_t samples_per_side = 0;
  // The automatic count is capped at this per side (or at the side's vertices plus an eighth
  // of its faces, if more): meshes of more than 250k faces, whose six samples per face cost
  // more than remeshing them. Capped, every vertex is still measured, the other samples are
  // spread over the area and alone carry the RMS and mean (stratified Monte Carlo: unbiased, to
  // a sampling error that is small where the distance is spread and a few percent where it sits
  // on a few dozen faces), and the maxima are refined where they are: the faces at or above a
  // quarter of the side's largest distance (1 % of the faces and 1024 at most, the largest
  // first) and their neighbours get edge midpoints and 8 points each, and the 32 largest of
  // those 64 more. Below the cap the automatic count is as above.
  size_t max_automatic_samples = 1500000;
  uint64_t seed = 1;  // seed of the in-face sample positions; same seed, same result
  // Threads for the sampling; the result is the same for any count (parallel/parallel_for.h).
  Parallelism parallelism = {};
};

struct SurfaceDistance {
  double hausdorff = 0;  // max of the two one-sided maxima, mesh units
  double hausdorff_a_to_b = 0, hausdorff_b_to_a = 0;
  double rms = 0;  // max of the two one-sided area-weighted RMS values, mesh units
  double rms_a_to_b = 0, rms_b_to_a = 0;
  double mean = 0;           // area-weighted, two-sided average distance, mesh units
  double bbox_diagonal = 0;  // of b (the reference), over its referenced vertices
  double hausdorff_percent_bbox = 0, rms_percent_bbox = 0;  // 100 * value / bbox_diagonal (0 if 0)
  size_t samples_a = 0, samples_b = 0;                      // samples taken on each side
  // The stated density, per side: sqrt(area / samples), the mean spacing of the samples, mesh
  // units (0 for a side of no area). The distance is 1-Lipschitz, so a one-sided maximum can
  // miss the true one by at most about the spacing, far less where the surfaces are smooth.
  double sample_spacing_a = 0, sample_spacing_b = 0;
};

// Two-sided distance between surface a (e.g. a remeshed result) and reference b
// (e.g. the input). Each side is sampled at all referenced vertices, all edge
// midpoints and stratified area-proportional points in each face, and each
// sample's exact distance to the other surface is measured with an AabbTree.
// The maxima are exact over the samples. RMS and mean weight each face's area
// equally over its in-face samples and its three edge midpoints (exact for a
// distance that is linear over a face, e.g. between parallel planes); vertices
// count for the maxima only. Unreferenced vertices are ignored.
// Capped (see DistanceOptions::max_automatic_samples), the RMS and mean are the area samples'
// alone and the maxima are refined where they are largest.
// Cost: O((F_a + F_b) log F) time, O(F + V) memory, spread over options.parallelism; about 0.75 s
// on one thread for two meshes of ~100k faces (bench/bench_surface_distance, Release), most of
// it in the ~6 exact queries per face; two 2.2M-face meshes, capped, 2.2 s on two threads.
// Empty meshes: all zeros if both are empty; throws std::invalid_argument if
// exactly one is. \pre every triangle index < positions.size() (asserted).
SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const DistanceOptions& options = {});

// Same, reusing a prebuilt tree of b (the remeshers keep one per job).
// \pre tree_b was built from b.
SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const AabbTree& tree_b, const DistanceOptions& options = {});

// One-line summary for logs and test failures.
std::ostream& operator<<(std::ostream& os, const SurfaceDistance& d);

}  // namespace nonobtuse
