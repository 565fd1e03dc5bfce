// Where the fitted surface still misses the input by a large fraction of an
// edge (a finger tip the grid cut off, the face of a fragment spanning air),
// no move of the existing vertices gets there inside the bound: the miss
// needs a vertex of its own. A new vertex over a face (1-to-3) or an edge
// (2-to-4) may not lie flat, its angles would be 120° or 180° around it, but
// raised (or sunk) by about 0.4 of the face's size it is a cone whose fan
// is inside [θmin, 90°]: a tip or a dent towards the missed point. A face
// whose closest input point lies beside it (across a slit narrower than a
// cell) is dented towards the input along its normal instead.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "remesh/guaranteed/ring_check.h"
#include "remesh/guaranteed/stage_reports.h"  // ApexReport

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nonobtuse {

struct ApexOptions {
  double min_distance = 0;  // misses farther than this (mesh units) get a vertex, > 0
  // Where the new vertex may go, as fractions of the way from the face (or
  // edge) to the missed point: tried from 1 outwards, overshooting up to the
  // largest (a low miss needs a higher cone than it), down to the smallest
  // (nearer the face the fan cannot be in bound anyway); default 1.3, 0.3.
  double max_fraction = 1.3, min_fraction = 0.3;
  // A new triangle's normal may turn by at most this much from the face it
  // replaces; default 89°: only folds are refused (a tent of 0.4 x the
  // face's size already leans by ~55°, and 75° refused useful ones).
  double max_normal_turn_deg = 89;
  RingCheckOptions bound = {};  // θmin, θmax, margin
  // Open output: input points whose closest output point is on its boundary
  // are left to the boundary fit (a cone there cannot reach past the edge).
  bool skip_boundary_misses = false;
  Parallelism parallelism = {};  // for the searches; the result is the same for any count
};

// For every input vertex a face uses and farther than `min_distance` from
// the surface `tree` is built over, its closest point there; an infinite
// sqr_distance for the others. What pull_towards_missed and insert_apexes
// start from.
std::vector<ClosestPoint> missed_input_points(const AabbTree& tree, const TriangleMesh& input,
                                              double min_distance, Parallelism parallelism = {});

// One round over the misses of `mesh` against `input`, both ways: input
// vertices far from the mesh (tips it cuts off) and face centroids far from
// the input (faces across air). Each face takes its farthest miss, farthest
// first, and no face changes twice in a round. `input_tree` is built over
// `input`. Returns the new vertices;
// `targets[i]` (if given) receives the missed point of the i-th, for the
// refit to pull it on. \pre every triangle of `mesh` within the bound; so
// is every triangle after.
std::vector<uint32_t> insert_apexes(TriMesh& mesh, const TriangleMesh& input,
                                    const AabbTree& input_tree, const ApexOptions& options,
                                    ApexReport* report = nullptr,
                                    std::vector<Vec3>* targets = nullptr);

}  // namespace nonobtuse
