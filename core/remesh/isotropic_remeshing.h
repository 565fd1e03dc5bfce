// Isotropic remeshing at a target edge length (Botsch & Kobbelt 2004): the
// `isotropic` method, and the initialisation of the `local` method.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "parallel/parallel_for.h"
#include "remesh/feature_detection.h"
#include "remesh/stage.h"

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

namespace nonobtuse {

struct IsotropicOptions {
  double target_edge_length = 0;  // absolute, mesh units, > 0; no default
  int iterations = 5;             // Botsch-Kobbelt passes, >= 0; default 5
  double feature_angle_deg = 60;  // degrees, [0, 180]: dihedral > this => feature; 180 = none
  // Project free vertices onto the input surface as they relax; default on.
  // Off, they only move in their tangent plane. Vertices on feature and
  // boundary curves stay on the input's curves either way.
  bool project = true;
  std::span<const Segment> seams = {};  // kept as curves, see FeatureOptions::seams
  // Threads for the relaxation's sweep (in levels, ring_sweep.h) and the input's tree; the
  // output is the same for any count.
  Parallelism parallelism = {};
};

struct IsotropicReport {
  int iterations = 0;  // passes completed
  size_t splits = 0, collapses = 0, flips = 0;
  size_t feature_edges = 0;         // input edges over the feature angle, kept as curves
  size_t pruned_feature_edges = 0;  // over the angle, but on a curve too short to keep
  size_t boundary_edges = 0;        // input boundary edges (always kept as curves)
  size_t seam_edges = 0;  // input edges under the angle kept as curves: its attributes jump there
  size_t corners = 0;     // input vertices fixed as feature/boundary corners
  size_t rejected_moves = 0;  // relaxation moves refused: they would fold a face or cut a tip
  std::vector<std::string> warnings;
};

// Remeshes `input` towards edges of length target_edge_length: each pass
// splits edges longer than 4/3 L, collapses edges shorter than 4/5 L,
// equalises valences by flips (6 inside, 4 on the boundary and on each side
// of a crease), relaxes vertices tangentially and projects them onto the
// input (an AABB tree of the input, built once per call). Unlike CGAL and pmp,
// it will not collapse or move a vertex where that would take more than a
// fraction of L off the shape (tips, fins, thin parts), so the output stays
// closer to the input at the price of a few short edges there.
//
// Sharp features (dihedral angle > feature_angle_deg) and boundaries are kept
// as curves: their edges are never flipped, are split with the new vertex on
// the input's curve, and collapse only along the curve; curve vertices relax
// along their curve; corners (vertices with 1 or >= 3 constrained edges, or
// where a curve bends by more than 60°) never move and are never collapsed.
// Feature curves shorter than L that end freely or close on themselves are
// dropped first (scan noise; at this resolution they cannot be kept anyway).
// The output has the input's components, boundary loops and genus and no
// unreferenced vertices (the input's are dropped); no operation folds a face
// over or makes one degenerate, and zero-area input faces are resampled away
// unless fixed corners hold them. Same input and options, same output, bit
// for bit.
//
// It may stop short of the target length where the constraints hold it back:
// an edge between two corners, or between two curve vertices that is not on a
// curve, is never collapsed; a collapse or a move that would fold a face, make
// a face degenerate or create an edge longer than 4/3 L is skipped. A time
// budget that runs out stops after the current pass (at least one pass runs),
// with a warning. Small feature curves on noisy scans can leave a few slivers
// between curves that no operation here may touch.
//
// Throws std::invalid_argument for options out of range and for a target
// length that would make more than 50 million faces by area; InputError for
// input that is not an oriented 2-manifold (see to_openmesh: edges with more
// than two faces, bow-tie vertices, inconsistent orientation) and for edges
// whose splitting down to the target would exceed that limit; throws
// Cancelled when `stop` is cancelled (checked between passes); when its time
// budget is spent, stops after the current pass. Empty input gives an empty
// mesh. \pre finite positions, indices in range.
TriangleMesh remesh_isotropic(const TriangleMesh& input, const IsotropicOptions& options,
                              const StopToken& stop = {}, IsotropicReport* report = nullptr);

// The mesh the passes start from, with each edge's curve id (from
// features.edge_curve, which must describe `mesh`) in the returned property.
// Where the target makes over 16 times the input's faces (and
// may_subdivide), `mesh` is first replaced by its uniform subdivision
// (subdivide_uniformly) to edges of about 2L. Bisecting a coarse mesh all the
// way down leaves ~3x the final vertices for the collapses to remove (spot
// at 190x its faces: half of the call's time), and a cube of 12 faces at
// L = 0.01 passed 1M faces during the first splits and was refused as a
// needle.
OpenMesh::EPropHandleT<int32_t> start_remeshing(TriMesh& mesh, const FeatureSet& features,
                                                double target_edge_length, bool may_subdivide);

// The passes of remesh_isotropic on a halfedge mesh in place, for methods that
// continue from its result (the local method). `curve` holds each edge's
// curve id (FeatureSet::edge_curve, kNoCurve for a free edge) and is kept up
// to date through every split, collapse and flip; `surface` and `curves` are
// built from the input. Stops like remesh_isotropic; does not validate
// options or check the face limit.
// \pre mesh has no deleted elements; options.target_edge_length > 0.
void remesh_isotropic_in_place(TriMesh& mesh, OpenMesh::EPropHandleT<int32_t> curve,
                               const AabbTree& surface, const CurveProjector& curves,
                               const IsotropicOptions& options, const StopToken& stop,
                               IsotropicReport& report);

// The target edge length that gives about `faces` equilateral triangles on a
// surface of this area: sqrt(4A / (sqrt(3) F)). 0 if faces == 0 or area <= 0.
double edge_length_for_faces(double area, uint64_t faces);

// The most faces remesh_isotropic (and the methods that start from it) will
// build: a target length that predicts more by area, or input edges whose
// splitting down to it would, is refused. The same limit as core/io's on
// input, so that a length given in the wrong unit fails fast instead of
// exhausting memory.
inline constexpr double kMaxPredictedFaces = 50e6;

// Isotropic remeshing at L makes about this many times the faces an
// equilateral tiling of the area would (measured on the shared meshes, after
// local's repairs): methods aiming at a face count shrink L by its square
// root, and the guaranteed method aims at this many faces for a given L.
inline constexpr double kIsotropicFaceExcess = 1.13;

std::ostream& operator<<(std::ostream& os, const IsotropicReport& r);

}  // namespace nonobtuse
