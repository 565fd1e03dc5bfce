// The `local` method: isotropic remeshing followed by obtuse-triangle
// elimination by local operations (seed 000), so that every angle of the
// output lies inside [θmin, θmax] (default [30°, 90°]).
#pragma once

#include "mesh/position_storage.h"
#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/stage.h"

#include <cstddef>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

namespace nonobtuse {

struct LocalOptions {
  // Absolute, mesh units, > 0; no default unless keep_size, where 0 means the
  // input's mean edge length (it bounds collapses and scales tolerances).
  double target_edge_length = 0;
  AngleBounds angles = {};        // [θmin, θmax], default [30°, 90°]
  double feature_angle_deg = 60;  // degrees, [0, 180]: dihedral > this => feature; 180 = none
  // Start from the input itself (post-process another tool's mesh) instead of
  // an isotropic remesh at the target length; default off.
  bool keep_size = false;
  int isotropic_iterations = 5;  // passes of the initialisation, >= 0; default 5
  int max_rounds = 200;          // repair rounds, >= 0; default 200
  // Repairs evaluated per face of the mesh the repairs start from, > 0;
  // default 20, and at least 50,000 in all (the shared meshes need at most 2
  // per face): bounds the work on inputs nothing can fix, e.g. needles whose
  // apex is far below θmin.
  double max_attempts_per_face = 20;
  // Degrees, [0, 1], default 0.01: the repairs aim at [θmin + m, θmax - m].
  double angle_margin_deg = 0.01;
  // How the output's positions are stored (default float32, in the space
  // remeshed): a face that storing could turn by m or more (~1e-4 of its
  // coordinates, where no fixed margin covers float32) is scored, and
  // counted, on its positions as stored, so the bound met is the file's.
  PositionStorage storage = PositionStorage::float32();
  // Degrees, [0, 60]: the smallest angle accepted, once the repairs stall,
  // in a face with a vertex on the boundary, where it is below θmin. Default
  // 60, i.e. θmin itself (issue 15: only a corner the input forces may stay
  // below θmin). At 20, the repairs were free to trade boundary faces down
  // to 20° for others, and the fallback then found too many left to refine:
  // the dirty beetle ended with 135 faces below 30° at its boundary.
  double boundary_min_angle_deg = 60;
  std::span<const Segment> seams = {};  // kept as curves, see FeatureOptions::seams
  // Threads for the initialisation's relaxation and the input's tree; the output is the same
  // for any count.
  Parallelism parallelism = {};
};

struct LocalReport {
  IsotropicReport isotropic;  // the initialisation (empty with keep_size)
  int rounds = 0;             // repair rounds run
  size_t bad_initial = 0;     // faces outside the working bound before the repairs
  size_t flips = 0, relocations = 0, splits = 0, collapses = 0;  // accepted repairs
  size_t split_relaxations = 0;  // splits kept only together with moves of their ring
  size_t smoothing_moves = 0;    // neighbours moved to make room for a stalled face
  size_t attempts = 0;           // repairs evaluated (accepted or not)
  // Feature edges given up where a face stayed outside the bound (a feature
  // corner sharper than θmin, noise curves on scans); never boundary edges.
  size_t released_feature_edges = 0;
  // What is left, against the working bound [θmin + m, θmax - m]:
  size_t obtuse_left = 0;         // faces with an angle over θmax - m
  size_t below_min_left = 0;      // faces with an angle below θmin + m
  size_t boundary_below_min = 0;  // ... of which touch the boundary (accepted down to 20°)
  size_t below_boundary_min = 0;  // boundary faces below boundary_min_angle_deg + m
  // ... of which have their angles below θmin + m only at boundary corners
  // sharper than θmin: the input forces them (the corner stays).
  size_t forced_below_min = 0;
  double min_angle_deg = 0, max_angle_deg = 0;  // over the output, double precision
  bool bound_met = false;  // no face over θmax - m; below θmin + m only where forced, or on the
                           // boundary down to boundary_min_angle_deg + m
  // Faces are left below θmin that the input does not force: θmin was out of
  // reach within θmax (which always comes first); min_angle_deg is the
  // smallest angle reached.
  bool min_angle_out_of_reach = false;
  // The fallback, when the rounds left faces over θmax: passes of rounds
  // run after the first, with θmin lowered step by step (to
  // fallback_min_angle_deg at the lowest) and the stuck regions refined.
  int fallback_passes = 0;
  size_t refined_edges = 0;           // edges split by the fallback's refinements
  double fallback_min_angle_deg = 0;  // the lowest θmin the fallback asked for (θmin if none)
  double fallback_ms = 0;             // time the fallback took
  // Runs made again from another isotropic start (another target length)
  // after a run left a few faces over θmax, over all parts.
  int restarts = 0;
  bool stalled = false;        // the last round changed nothing and faces were left
  bool out_of_budget = false;  // rounds or time ran out first
  std::vector<std::string> warnings;
};

// Remeshes `input` (seed 000): an isotropic remesh at target_edge_length
// (remesh_isotropic), or the input itself with keep_size, then rounds of
// targeted repairs of the faces outside [θmin + m, θmax - m] until none is
// left, a round changes nothing, or the rounds or the time budget run out:
// - an obtuse face: flip its longest edge, else move one of its vertices,
//   else split its longest edge and flip one or two edges of the new vertex's
//   star (raising its valence) with the new vertex placed optimally;
// - a face with a small angle: flip, move, else collapse one of its edges
//   into an optimally placed vertex;
// - a face none of these helps: move the vertices around it first (making room
//   in their feasible regions, seed 002), then retry.
// A move places a vertex where the worst margin min(angle - θmin, θmax - angle)
// over its star is largest (pattern search in the tangent plane, every
// candidate projected onto the input surface, or onto its curve). Every
// repair is evaluated before it is applied and kept only if the worst margin
// of the faces it replaces does not get worse and the patch gets better; it
// never turns a face over (a face already folded over, more than 90° off the
// input's orientation around it, must come out facing the input's way
// instead), folds two faces onto each other, breaks
// manifoldness, moves a curve (feature or boundary) off itself, moves a corner,
// makes an edge longer than 4/3 L by collapsing, or takes a face further than
// 0.1 L off the input (unless it was already). So faces that are inside the
// bound stay inside it, and the repairs converge.
//
// θmax comes first: no repair is accepted that takes a face further or more
// over θmax - m. Where the rounds leave faces over θmax (or a few below
// θmin), a fallback refines the region around them and runs more rounds,
// lowering the θmin it asks step by step while faces are over θmax, then asks
// θmin again (report: fallback_*). A connected part thinner than the target
// edge (a quarter of the square root of its area, or its thickness 3V/A if
// closed) is remeshed apart at that length; one of at most 32 faces (a piece a
// repair cut off a dirty mesh) is also built from its own faces, each face over
// θmax split at its altitude's foot (local/altitude_split.h), and the built one
// is kept where it leaves less (faces over θmax, then unmet; not remeshed at all
// when it leaves nothing).
//
// Features and boundaries are kept exactly as remesh_isotropic keeps them.
// Where the repairs stall (a feature corner sharper than θmin, a boundary
// that turns too sharply), faces outside the bound are left and listed in the
// report's counts, with a warning. Same input and options, same output, bit
// for bit.
//
// Throws std::invalid_argument for options out of range or a target length
// that would make more than 50 million faces; InputError (kUnsupported) for
// input that is not an oriented 2-manifold (see to_openmesh: edges with more
// than two faces, bow-tie vertices, inconsistent orientation); throws Cancelled when `stop`
// is cancelled (checked between passes and rounds); when its time budget is
// spent, the repairs stop after the current round. Empty input gives an
// empty mesh. \pre finite positions, indices in range.
TriangleMesh remesh_local(const TriangleMesh& input, const LocalOptions& options,
                          const StopToken& stop = {}, LocalReport* report = nullptr);

std::ostream& operator<<(std::ostream& os, const LocalReport& r);

}  // namespace nonobtuse
