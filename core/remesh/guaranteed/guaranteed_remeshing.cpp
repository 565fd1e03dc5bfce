// The `guaranteed` method's driver: the stages of guaranteed_remeshing.h in
// order, each a function below that says why it exists.
//
// Li & Zhang, "Guaranteed nonobtuse meshes via constrained optimizations",
// 2006 (seed 002: midpoint cubes, deform-to-fit, nonobtuse decimation); Li,
// Zhang et al., "Nonobtuse remeshing with a guaranteed angle bound" (seed
// 001: the [30°, 90°] table, feature snapping).
#include "remesh/guaranteed/guaranteed_remeshing.h"

#include "geometry/aabb_tree.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/apex_insertion.h"
#include "remesh/guaranteed/boundary_fit.h"
#include "remesh/guaranteed/boundary_growth.h"
#include "remesh/guaranteed/deform_to_fit.h"
#include "remesh/guaranteed/feature_snapping.h"
#include "remesh/guaranteed/grid_components.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/guaranteed/nonobtuse_decimation.h"
#include "remesh/guaranteed/open_surface.h"
#include "remesh/guaranteed/ring_check.h"
#include "remesh/guaranteed/surface_fit.h"
#include "remesh/guaranteed/thin_parts.h"
#include "remesh/isotropic_remeshing.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

namespace nonobtuse {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// --- Before the stages: options, input and target --------------------------

void check_options(const GuaranteedOptions& o) {
  if (!(o.target_edge_length > 0) || !std::isfinite(o.target_edge_length))
    throw std::invalid_argument("guaranteed: target edge length must be > 0");
  if (!(o.min_angle_deg >= 0 && o.min_angle_deg <= 35))
    throw std::invalid_argument(
        "guaranteed: min angle must be in [0, 35] degrees (the midpoint cubes table's bound)");
}

// Measured once: its area sizes the target, its box guards the grid, and its
// topology is what the result is compared with at the end.
MeshQuality measure_input(const TriangleMesh& input) {
  MeshQuality q = measure_quality(input);
  if (!std::isfinite(q.bbox_diagonal)) {
    throw InputError(InputErrorCode::kOutOfRange,
                     "guaranteed: the input's coordinates span more than a double can measure");
  }
  return q;
}

// The caller's face count, or what an isotropic remesher makes at the target
// edge length; refused before anything is allocated when even the grid's
// sample limit (40M) could not give that many faces.
size_t target_face_count(const GuaranteedOptions& o, const MeshQuality& in_q) {
  const double wanted =
      o.target_faces > 0
          ? double(o.target_faces)
          : std::ceil(kIsotropicFaceExcess * in_q.area /
                      (std::sqrt(3.0) / 4 * o.target_edge_length * o.target_edge_length));
  constexpr double kMaxFaces = 10e6;
  if (!(wanted <= kMaxFaces)) {
    std::ostringstream m;
    m << "guaranteed: target edge length " << o.target_edge_length << " would make about " << wanted
      << " faces (limit " << uint64_t(kMaxFaces) << ")";
    throw std::invalid_argument(m.str());
  }
  return std::max<size_t>(1, size_t(wanted));
}

// An input already inside the bound as float32, a clean oriented 2-manifold
// at about the target's size (a single acute triangle, a plane of right
// isosceles triangles, a low-poly asset made in bound), is its own best
// remesh: Hausdorff 0, its boundary and parts as they are. The grid could
// only approximate it, and below a few cells it cannot resolve it at all.
std::optional<TriangleMesh> in_bound_as_is(const TriangleMesh& input, const MeshQuality& in_q,
                                           size_t target_faces, double min_angle_deg) {
  if (in_q.non_manifold_edges > 0 || in_q.non_manifold_vertices > 0 ||
      in_q.inconsistently_oriented_edges > 0 || in_q.degenerate_faces > 0 ||
      2 * in_q.faces < target_faces || double(in_q.faces) > 1.1 * double(target_faces))
    return std::nullopt;
  TriangleMesh out = input;
  for (Vec3& p : out.positions) p = round_to_float(p);
  if (!measure_quality(out, {.min_angle_deg = min_angle_deg, .max_angle_deg = 90}).bound_met())
    return std::nullopt;
  return out;
}

// --- Stages 1 and 2: the grid and its midpoint surface ----------------------

// What an open input's surface is cut back to (open_surface.h).
struct OpenInput {
  const TriangleMesh& input;
  const AabbTree& tree;
  BoundaryCurves curves;
  double threshold = 0.5;
};

// The grid stage's state: the samples, their midpoint surface, and the
// options both were made with; for open input, the surface cut back to the
// input and its face count (what the target is measured against).
struct Grid {
  InsideOutsideOptions options;
  MidpointCubesOptions cubes;
  VoxelGrid samples;
  TriangleMesh surface;
  const OpenInput* open = nullptr;
  TriangleMesh cut;
  size_t faces = 0;
  Parallelism parallelism = {};
};

// The surface the later stages get: closed input's midpoint surface, or an
// open input's cut back to it.
void cut_surface(Grid& g, const MidpointCubesReport& cubes, GuaranteedReport& r) {
  g.faces = cubes.faces;
  if (!g.open || cubes.truncated) return;
  g.cut = cut_to_input(g.surface, g.open->tree, g.open->input, g.open->curves, {.h = g.samples.h},
                       &r.open);
  g.faces = g.cut.triangles.size();
}

// Classifies the samples and extracts their surface at the options' cell size.
void sample(const TriangleMesh& input, Grid& g, GuaranteedReport& r) {
  g.samples = classify_inside_outside(input, g.options, &r.grid);
  g.surface = extract_midpoint_surface(g.samples, g.cubes, &r.cubes);
  cut_surface(g, r.cubes, r);
}

bool grid_limited(const InsideOutsideReport& grid) {
  for (const std::string& w : grid.warnings)
    if (w.rfind("grid limited", 0) == 0) return true;
  return false;
}

// The first grid, at the cell size the target edge length asks for, sized for
// `grid_faces`. The sample limit bounds memory (8 bytes per sample while
// classifying); beyond it the cells grow, with a warning. Past the face limit
// the surface is refused (check_grid): extraction stops there rather than
// build a mesh of millions of faces first.
//
// Open input is thresholded at its winding number's jump centre, with room
// around it: the closed surface there also spans the input's holes and
// follows the grid's box, which the cut removes, so its face limit is wider
// and the box is kept away from a sheet's sides.
Grid first_grid(const TriangleMesh& input, const GuaranteedOptions& o, double grid_faces,
                const OpenInput* open, GuaranteedReport& r) {
  Grid g;
  g.options = {.cell_size = o.cell_factor * o.target_edge_length / std::sqrt(o.oversampling),
               .absolute_cell_size = true,
               .float_exact = true,
               .max_samples = 40'000'000};
  g.cubes = {.max_faces = size_t(4 * grid_faces) + 10000};
  g.open = open;
  g.parallelism = o.parallelism;
  if (open) {
    g.options.threshold = open->threshold;
    g.options.padding = 4;
    g.cubes.max_faces = size_t(16 * grid_faces) + 10000;
  }
  sample(input, g, r);
  return g;
}

// A closed input smaller than a cell (a target coarser than the shape) still
// has a volume: finer cells find it; the smallest midpoint surface is an
// octahedron of 8 faces.
void refine_until_inside(const TriangleMesh& input, Grid& g, GuaranteedReport& r) {
  for (int halvings = 0; r.grid.inside_samples == 0 && r.grid.open_edges == 0 &&
                         !grid_limited(r.grid) && halvings < 12;
       ++halvings) {
    g.options.cell_size *= 0.5;
    sample(input, g, r);
    if (r.grid.inside_samples > 0) {
      r.warnings.push_back("target size coarser than the input: cell size reduced to " +
                           std::to_string(r.grid.h) + " to resolve it");
    }
  }
}

// The midpoint surface's face count scales as 1 / h^2 but its constant
// depends on the shape (curvature, flat axis-aligned parts): one more grid at
// the corrected size lands within a few percent of `grid_faces`. Shapes far
// from a closed surface's 1 / h^2 (a needle grows as 1 / h) take a few more
// rounds.
void calibrate_cell_size(const TriangleMesh& input, double grid_faces, Grid& g,
                         GuaranteedReport& r) {
  for (int round = 0; round < 4 && r.grid.inside_samples > 0; ++round) {
    // A truncated surface has more faces than the limit: cells at least 4x larger.
    const double excess = r.cubes.truncated ? 4 * double(g.cubes.max_faces) / grid_faces
                                            : double(g.faces) / grid_faces;
    if (std::abs(excess - 1) <= 0.04) break;
    InsideOutsideOptions next = g.options;
    next.cell_size *= std::sqrt(excess);
    InsideOutsideReport next_report;
    VoxelGrid next_grid = classify_inside_outside(input, next, &next_report);
    // Cells so large that nothing is inside: the smallest surface it had is it.
    if (next_report.inside_samples == 0) break;
    MidpointCubesReport next_cubes;
    g.surface = extract_midpoint_surface(next_grid, g.cubes, &next_cubes);
    g.options = next;
    g.samples = std::move(next_grid);
    r.grid = next_report;
    r.cubes = next_cubes;
    cut_surface(g, next_cubes, r);
  }
}

// Parts thinner than a cell that the samples missed, recovered on the
// calibrated grid in a few rounds (a recovered fin can expose its own missed
// tip). A recovered part is at least a cell thick, so hair-like parts would
// multiply the faces: a round that adds more than 10% of the calibrated
// faces is undone.
// Returns false when a round was undone. `max_faces` (if > 0) replaces the
// 10% rule: refine_for_shape may spend up to 2x the target on thin parts.
bool recover_missed_parts(const TriangleMesh& input, Grid& g, GuaranteedReport& r,
                          double max_faces = 0) {
  if (g.open) return true;  // the growth rule assumes every input point lies on the closed surface
  const double face_limit = max_faces > 0 ? max_faces : 1.1 * double(r.cubes.faces);
  for (int round = 0; round < 3 && !r.cubes.truncated && !g.surface.empty(); ++round) {
    ThinPartReport step;
    std::vector<size_t> flipped;
    if (recover_thin_parts(input, g.surface, g.samples, {.parallelism = g.parallelism}, &step,
                           &flipped) == 0)
      break;
    MidpointCubesReport cubes;
    TriangleMesh recovered = extract_midpoint_surface(g.samples, g.cubes, &cubes);
    if (cubes.truncated || double(cubes.faces) > face_limit) {
      for (size_t s : flipped) g.samples.inside[s] = g.samples.inside[s] ? 0 : 1;
      r.warnings.push_back("thin parts not recovered: " + std::to_string(step.missed_points) +
                           " input points are more than 0.75 cells from the surface, but growing "
                           "them would add more than 10% faces");
      return false;
    }
    if (round == 0) {
      r.thin_parts = step;
    } else {
      r.thin_parts.flipped_samples += step.flipped_samples;
    }
    g.surface = std::move(recovered);
    r.cubes = cubes;
    r.grid.inside_samples = g.samples.count_inside();
  }
  return true;
}

// Pieces and voids the input does not have (a finger tip sampled apart from
// its hand, a pocket sealed off), joined or opened: either is a surface
// component that no vertex move can undo. Labelling the grid costs a word per
// sample: only when the surface shows more components than the input has.
void join_extra_components(const AabbTree& tree, size_t input_components, Grid& g,
                           GuaranteedReport& r) {
  // An open input's closed surface spans and boxes it: its pieces say nothing yet.
  if (g.open) return;
  if (!r.cubes.truncated && !g.surface.empty() && count_components(g.surface) > input_components &&
      repair_grid_components(g.samples, tree, input_components, {}, &r.components) > 0) {
    g.surface = extract_midpoint_surface(g.samples, g.cubes, &r.cubes);
    r.grid.inside_samples = g.samples.count_inside();
  }
}

// How far the grid's surface is from holding the input's shape: components
// (and for open input boundary loops) more or fewer than the input's, plus
// one for thin parts left out; 0 = it holds.
size_t shape_mismatch(const Grid& g, bool thin_parts_recovered, const MeshQuality& in_q) {
  const TriangleMesh& s = g.open ? g.cut : g.surface;
  if (s.empty()) return SIZE_MAX;
  auto differ = [](size_t a, size_t b) { return a > b ? a - b : b - a; };
  size_t mismatch = thin_parts_recovered ? 0 : 1;
  if (!g.open) return mismatch + differ(count_components(s), in_q.components);
  const MeshQuality q = measure_quality(s);
  return mismatch + differ(q.components, in_q.components) +
         differ(q.boundary_loops, in_q.boundary_loops);
}

// Issue 17: when the target's cell is too coarse for the input's thin parts
// (they vanish, merge, split, or could not be grown back), finer grids are
// tried; the first that holds the whole shape within 2x the target's faces
// is kept (decimation then takes what it can back towards the target).
// One that holds only more of it is not: hair far thinner than any such
// cell would only become tubes a cell thick. Past 2x, a few more grids
// measure how many faces the shape needs, for the warning. Two finer grids
// in a row that hold no more of it end the search: parts that touch or
// intersect stay merged at any cell size.
void refine_for_shape(const TriangleMesh& input, const AabbTree& tree, const MeshQuality& in_q,
                      size_t target_faces, bool thin_parts_recovered, Grid& g,
                      GuaranteedReport& r) {
  if (r.cubes.truncated) return;
  size_t mismatch = shape_mismatch(g, thin_parts_recovered, in_q);
  if (mismatch == 0) return;
  const double coarse_h = r.grid.h, limit = 2.0 * double(target_faces);
  // Measuring costs grids of up to 8x the target: bounded for large targets.
  const double measure_limit = std::max(limit, std::min(8.0 * double(target_faces), 2e5));
  bool refined = false;
  size_t needed = 0, best = mismatch, faces = g.faces;
  double needed_h = 0, cell = g.options.cell_size;
  for (int step = 0, stale = 0; step < 6 && mismatch > 0 && stale < 2; ++step) {
    // Faces grow as 1 / h^2: halve the cell's area, or land just under the
    // limit when that would pass it.
    const double grow = double(faces) * 2 <= limit || double(faces) >= 0.9 * limit
                            ? 2.0
                            : 0.97 * limit / double(faces);
    cell /= std::sqrt(grow);
    Grid finer;
    finer.options = g.options;
    finer.cubes = g.cubes;
    finer.open = g.open;
    finer.parallelism = g.parallelism;
    finer.options.cell_size = cell;
    finer.cubes.max_faces = std::max(finer.cubes.max_faces, size_t(4 * measure_limit));
    GuaranteedReport trial = r;
    // The finer grid's own recovery says again if it still leaves parts out.
    std::erase_if(trial.warnings,
                  [](const std::string& w) { return w.rfind("thin parts not recovered", 0) == 0; });
    sample(input, finer, trial);
    if (trial.cubes.truncated || double(finer.faces) > measure_limit) break;
    const bool recovered =
        recover_missed_parts(input, finer, trial, std::max(limit, 1.1 * double(finer.faces)));
    join_extra_components(tree, in_q.components, finer, trial);
    if (trial.cubes.truncated) break;
    mismatch = shape_mismatch(finer, recovered, in_q);
    stale = mismatch < best ? 0 : stale + 1;
    if (mismatch == 0 && double(finer.faces) <= limit) {
      finer.cubes.max_faces = g.cubes.max_faces;
      g = std::move(finer);
      r = std::move(trial);
      refined = true;
      faces = g.faces;
    } else if (mismatch == 0) {
      needed = finer.faces;
      needed_h = trial.grid.h;
    }
    best = std::min(best, mismatch);
  }
  std::ostringstream msg;
  msg << "the target's " << target_faces << " faces cannot hold parts thinner than its cell ("
      << coarse_h << ")";
  if (refined) msg << ": the grid used " << g.faces << " faces at cell size " << r.grid.h;
  if (needed > 0) {
    msg << "; the shape needs about " << needed << " faces (cell size " << needed_h
        << "): ask for that many to keep every part";
  } else if (mismatch > 0) {
    msg << "; finer grids (up to " << size_t(measure_limit)
        << " faces) do not hold every part either: parts that touch, intersect or lie closer "
           "than a cell merge";
  }
  r.warnings.push_back(msg.str());
}

// Passes the grid's warnings on, and refuses what no later stage can undo: a
// grid with nothing inside, and a midpoint surface far above the target
// (decimation keeps the bound, so it takes off little), before it costs
// gigabytes.
void check_grid(const Grid& g, size_t target_faces, GuaranteedReport& r) {
  r.warnings.insert(r.warnings.end(), r.grid.warnings.begin(), r.grid.warnings.end());
  if (r.grid.inside_samples == 0) {
    std::ostringstream msg;
    msg << "guaranteed: the input encloses no volume";
    if (r.grid.open_edges > 0) msg << " (it is open: " << r.grid.open_edges << " open edges)";
    msg << " at cell size " << r.grid.h;
    for (const std::string& w : r.grid.warnings)
      if (w.rfind("grid limited", 0) == 0) msg << " (" << w << ")";
    msg << "; the method meshes the boundary of a volume, so it needs a closed or nearly "
           "closed surface";
    throw InputError(InputErrorCode::kUnsupported, msg.str());
  }
  if (r.grid.open_edges > 0 && !g.open) {
    r.warnings.push_back("input has " + std::to_string(r.grid.open_edges) +
                         " open edges: holes were closed where the winding number is >= 1/2");
  }
  if (r.cubes.truncated) {
    std::ostringstream msg;
    msg << "guaranteed: the input's volume needs more than " << g.cubes.max_faces
        << " faces at the grid's cell size " << r.grid.h << " (target " << target_faces
        << "): a part far thinner or longer than the rest (a needle or spike?)";
    throw InputError(InputErrorCode::kTooLarge, msg.str());
  }
}

// Stages 1 and 2: the input's volume as a closed in-bound midpoint surface of
// about oversampling x target_faces faces, with the grid's defects repaired.
// Open input: the part of it that lies on the input (cut_to_input).
TriangleMesh initial_surface(const TriangleMesh& input, const AabbTree& tree,
                             const MeshQuality& in_q, const GuaranteedOptions& o,
                             size_t target_faces, const OpenInput* open, GuaranteedReport& r) {
  const auto start = Clock::now();
  const double grid_faces = double(target_faces) * o.oversampling;
  Grid g = first_grid(input, o, grid_faces, open, r);
  refine_until_inside(input, g, r);
  calibrate_cell_size(input, grid_faces, g, r);
  const bool recovered = recover_missed_parts(input, g, r);
  join_extra_components(tree, in_q.components, g, r);
  refine_for_shape(input, tree, in_q, target_faces, recovered, g, r);
  r.seconds_grid = seconds_since(start);
  check_grid(g, target_faces, r);
  if (open && g.cut.empty()) {
    throw InputError(InputErrorCode::kUnsupported,
                     "guaranteed: no part of the grid's surface lies on the open input at cell "
                     "size " +
                         std::to_string(r.grid.h));
  }
  return std::move(open ? g.cut : g.surface);
}

// --- Stages 3 and 5: fitting helpers -----------------------------------------

// Low-valence vertices left off the input by the fit get a link edge
// flipped and their neighbourhood refitted, a few times while that helps.
void raise_pinned_cones(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& deform,
                        double min_distance, GuaranteedReport& r) {
  std::vector<uint32_t> touched;
  for (int round = 0; round < 3; ++round) {
    touched.clear();
    const size_t flips = valence_flips(mesh, fit, deform, min_distance, &touched);
    if (flips == 0) break;
    r.valence_flips += flips;
    deform_to_fit(mesh, fit, deform, &r.fit, &touched);
  }
}

// Open output's boundary vertices farther than this many cells from the
// input after the boundary fit are trimmed (trim_protruding): a quarter of
// a cell is about what the fit itself leaves.
constexpr double kProtrudingDistance = 0.25;

// Open output's boundary vertices farther than this many cells from the
// input's boundary curves after the fit merge with a neighbour where that
// brings the boundary closer (collapse_boundary).
constexpr double kBoundaryCollapseDistance = 0.1;
// Boundary edge midpoints and vertices farther than this many cells inside
// the input's boundary curves grow triangles towards them (extend_boundary).
constexpr double kBoundaryGrowDistance = 0.25;
// The input's boundary turns by more than this at a corner, measured over
// this many cells each way (boundary_corners): the output keeps a vertex
// there. At one cell a scan's or a tessellated circle's jagged boundary
// shows false corners (a sphere's cut-off caps: Hausdorff +19 %).
constexpr double kBoundaryCornerTurnDeg = 50;
constexpr double kBoundaryCornerScale = 2;
// Fit rounds, each followed by the merges or else a trim, that the boundary gets.
constexpr int kBoundaryPasses = 6;

// Low-valence vertices farther than this many cells from the input are
// collapsed (see collapse_cones).
constexpr double kConeDistance = 0.05;
// Open output's vertices of any valence farther than this many cells from
// the input are collapsed where that halves their distance.
constexpr double kJammedDistance = 0.15;
constexpr size_t kAnyValence = std::numeric_limits<size_t>::max();

// See pull_towards_missed: input vertices farther than this many cells from
// the output pull, in this many rounds. A quarter of a cell and two rounds
// close most of the tips the one-sided fit leaves cut off, for a few percent
// of the time (the pulls move a few dozen vertices); at half a cell most
// tips stay cut off.
constexpr double kMissedDistance = 0.25;
constexpr int kMissedRounds = 2;

// Output vertices held towards input points the surface missed, and the
// point each is held to: every later fit keeps pulling them there, or it
// would let them settle back onto the planes of their closest triangles.
class HeldVertices {
 public:
  void hold(uint32_t v, const Vec3& target, double sqr_distance) {
    if (v >= held_.size()) held_.resize(size_t(v) + 1, {0.0, Vec3(0, 0, 0)});
    if (sqr_distance > held_[v].first) held_[v] = {sqr_distance, target};
  }
  // `deform` pulling the held vertices, and the others as it did.
  DeformOptions pulling(const DeformOptions& deform) const {
    DeformOptions pull = deform;
    pull.feature_target = [this, features = deform.feature_target](int v, const Vec3& x,
                                                                   Vec3* target) {
      if (size_t(v) < held_.size() && held_[size_t(v)].first > 0) {
        *target = held_[size_t(v)].second;
        return true;
      }
      return features && features(v, x, target);
    };
    return pull;
  }

 private:
  std::vector<std::pair<double, Vec3>> held_;
};

// The fit's distance is one-sided: each output vertex goes to the planes of
// its closest input triangle, so a tip of the input that no output vertex is
// closest to (a finger about a cell thick) stays cut off. Each input vertex
// farther than min_distance from the output holds the output vertex nearest
// to it (a corner of the closest output face) towards itself, the farthest
// such point per vertex, inside its feasible region as every fit move.
// Returns the vertices pulled.
size_t pull_towards_missed(TriMesh& mesh, const TriangleMesh& input, const SurfaceFit& fit,
                           const DeformOptions& deform, double min_distance, HeldVertices& held,
                           DeformReport& report) {
  const TriangleMesh out = from_openmesh_keeping_indices(mesh);
  const AabbTree tree(out, deform.parallelism);
  const std::vector<ClosestPoint> missed =
      missed_input_points(tree, input, min_distance, deform.parallelism);
  std::vector<uint8_t> pulled(mesh.n_vertices(), 0);
  std::vector<uint32_t> seeds;
  for (size_t i = 0; i < input.positions.size(); ++i) {
    const Vec3& p = input.positions[i];
    const ClosestPoint& cp = missed[i];
    if (!std::isfinite(cp.sqr_distance)) continue;
    // Missed past an open output's boundary: fit_open_boundary's to reach.
    if (on_mesh_boundary(mesh, out, cp)) continue;
    uint32_t best = 0;
    double best2 = std::numeric_limits<double>::infinity();
    for (uint32_t v : out.triangles[cp.triangle]) {
      const double d2 = (out.positions[v] - p).sqrnorm();
      if (d2 < best2) best2 = d2, best = v;
    }
    held.hold(best, p, cp.sqr_distance);
    if (!pulled[best]) seeds.push_back(best);
    pulled[best] = 1;
  }
  if (seeds.empty()) return 0;
  deform_to_fit(mesh, fit, held.pulling(deform), &report, &seeds);
  return seeds.size();
}

// --- Stage 3: fit -------------------------------------------------------------

// The fine midpoint surface is fitted first, so that decimation's quadrics
// see the input's shape.
void fit_midpoint_surface(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& deform,
                          GuaranteedReport& r) {
  deform_to_fit(mesh, fit, deform, &r.fit);
  raise_pinned_cones(mesh, fit, deform, 0.1 * r.grid.h, r);
}

// The midpoint surface rounds the input's creases off at the grid's scale:
// once the surface is close, vertices next to them are matched to them and
// pulled on. `deform` keeps pulling them in every later fit.
void snap_to_features(TriMesh& mesh, const SurfaceFit& fit, FeatureSnapping& snapping,
                      DeformOptions& deform, GuaranteedReport& r) {
  r.feature_edges = snapping.feature_edges();
  r.feature_corners = snapping.corners();
  if (snapping.feature_edges() == 0) return;
  r.feature_vertices = snapping.match(mesh, 0.5 * r.grid.h, 0.75 * r.grid.h);
  deform.feature_target = [&snapping](int v, const Vec3& x, Vec3* t) {
    return snapping.target(v, x, t);
  };
  const std::vector<uint32_t> seeds = snapping.matched();
  deform_to_fit(mesh, fit, deform, &r.fit, &seeds);
  // Matched vertices the bound holds back from their curve or corner (a
  // cube's corner, where three straight feature lines meet) get the same
  // flip-and-move as pinned cones, measured against their targets.
  raise_pinned_cones(mesh, fit, deform, 0.1 * r.grid.h, r);
}

// The midpoint surface's connectivity crosses the input's creases: once the
// crease vertices are on, edges flip to follow them, and their quads refit.
void flip_towards_input(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& deform,
                        GuaranteedReport& r) {
  std::vector<uint32_t> flipped;
  r.flips = fit_flips(mesh, fit, deform, 3, &flipped);
  if (r.flips > 0) deform_to_fit(mesh, fit, deform, &r.fit, &flipped);
}

// How close the matched vertices came to their curves: the feasible regions
// can hold some back.
double mean_feature_distance(const TriMesh& mesh, const FeatureSnapping& snapping) {
  double sum = 0;
  size_t matched = 0;
  for (auto v : mesh.vertices()) {
    Vec3 target;
    if (!snapping.target(v.idx(), mesh.point(v), &target)) continue;
    sum += (target - mesh.point(v)).norm();
    ++matched;
  }
  return matched > 0 ? sum / double(matched) : 0;
}

// The cut leaves an open surface's boundary along midpoint-surface edges
// near the input's boundary: its vertices move onto the input's boundary
// curves and the interior next to them refits, a few rounds while they move.
// Vertices the bound leaves sticking out beyond the input lose their fans,
// and the new boundary is fitted in turn.
void fit_open_boundary(TriMesh& mesh, const OpenInput* open, const SurfaceFit& fit,
                       const DeformOptions& deform, GuaranteedReport& r) {
  if (!open) return;
  std::vector<uint32_t> touched;
  const std::vector<Vec3> corners = boundary_corners(
      open->input, open->curves, kBoundaryCornerScale * r.grid.h, kBoundaryCornerTurnDeg);
  r.open.boundary_corners = corners.size();
  int trims = 0;
  for (int pass = 0; pass < kBoundaryPasses && !r.fit.stopped; ++pass) {
    const CornerTargets targets = match_corners(mesh, corners, r.grid.h);
    for (int round = 0; round < 6 && !r.fit.stopped; ++round) {
      touched.clear();
      const size_t moves = fit_boundary(mesh, open->curves, deform.bound, &touched, &targets);
      r.open.boundary_moves += moves;
      if (moves == 0) break;
      deform_to_fit(mesh, fit, deform, &r.fit, &touched);
    }
    if (pass + 1 == kBoundaryPasses) break;
    touched.clear();
    // Merged vertices stay marked deleted until the refit is done, so that
    // `touched` keeps its meaning.
    const size_t merged = collapse_boundary(mesh, open->curves, deform.bound,
                                            kBoundaryCollapseDistance * r.grid.h, &touched);
    std::vector<Vec3> missed;
    for (const Vec3& c : corners) {
      bool reached = false;
      for (const auto& [v, target] : targets)
        reached =
            reached || (target == c && (mesh.point(TriMesh::VertexHandle(int(v))) - c).norm() <
                                           kBoundaryGrowDistance * r.grid.h);
      if (!reached) missed.push_back(c);
    }
    const size_t grown =
        extend_boundary(mesh, open->curves, deform.bound, kBoundaryGrowDistance * r.grid.h,
                        &touched, missed, &targets);
    r.open.boundary_collapses += merged;
    r.open.boundary_faces_added += grown;
    if (merged + grown > 0) {
      deform_to_fit(mesh, fit, deform, &r.fit, &touched);
      mesh.garbage_collection();
      continue;
    }
    if (trims == 2) break;
    ++trims;
    TriangleMesh trimmed = from_openmesh(mesh);
    const size_t removed = trim_protruding(trimmed, open->tree, kProtrudingDistance * r.grid.h);
    if (removed == 0) break;
    r.open.trimmed_faces += removed;
    mesh = to_openmesh(trimmed);
  }
}

// --- Stage 4: decimation ------------------------------------------------------

// Only a clear excess is worth the collapse queue: at θmin = 30° few
// collapses of a fitted midpoint surface keep the bound.
void decimate_to_target(TriMesh& mesh, const SurfaceFit& fit, const DecimationOptions& decimation,
                        FeatureSnapping& snapping, GuaranteedReport& r) {
  const size_t target_faces = decimation.target_faces;
  if (!(mesh.n_faces() > 1.1 * double(target_faces))) return;
  decimate_nonobtuse(mesh, fit, decimation, &r.decimation);
  if (!r.decimation.stopped && double(r.decimation.faces_after) > 1.1 * double(target_faces)) {
    r.warnings.push_back("nonobtuse decimation stopped at " +
                         std::to_string(r.decimation.faces_after) + " faces (target " +
                         std::to_string(target_faces) + "): no further collapse keeps the bound");
  }
  // Its garbage collection renumbered the vertices the features matched.
  if (r.decimation.collapses > 0 && snapping.feature_edges() > 0)
    r.feature_vertices = snapping.match(mesh, 0.5 * r.grid.h, 0.75 * r.grid.h);
}

// --- Stage 5: finishing fits --------------------------------------------------

// Smoothing spreads the vertices and enlarges their feasible regions (after
// decimation most are tight); the fit after it takes them back onto the input.
void smooth_and_refit(TriMesh& mesh, const SurfaceFit& fit, const DeformOptions& deform, int rounds,
                      const StopToken& stop, GuaranteedReport& r) {
  for (int round = 0; round < rounds && !r.fit.stopped; ++round) {
    constrained_smoothing(mesh, deform, &r.fit);
    deform_to_fit(mesh, fit, deform, &r.fit);
    stop.checkpoint(0.7 + 0.3 * (round + 1) / rounds, "guaranteed: smoothing and fit");
  }
}

// A vertex of valence 4 cannot lie flat in bound, so on a curved part the fit
// leaves it a cone off the input (on a smooth torus, most of the error):
// collapsed where that keeps the bound, and its kept neighbours refitted.
// Before the pulls, which hold vertices by index: collapse_cones collects no
// garbage, so indices keep their meaning.
void collapse_far_cones(TriMesh& mesh, const SurfaceFit& fit, const DecimationOptions& decimation,
                        const DeformOptions& deform, const OpenInput* open, GuaranteedReport& r) {
  if (r.fit.stopped) return;
  const std::vector<uint32_t> kept =
      collapse_cones(mesh, fit, decimation, kConeDistance * r.grid.h, &r.cones);
  if (!kept.empty()) deform_to_fit(mesh, fit, deform, &r.fit, &kept);
  if (!open || r.fit.stopped) return;
  // Next to an open output's boundary the fitted boundary row jams vertices
  // of any valence off the input.
  DecimationReport jammed;
  const std::vector<uint32_t> freed =
      collapse_cones(mesh, fit, decimation, kJammedDistance * r.grid.h, &jammed, kAnyValence);
  r.cones.collapses += jammed.collapses;
  r.cones.evaluations += jammed.evaluations;
  r.cones.infeasible += jammed.infeasible;
  if (!freed.empty()) deform_to_fit(mesh, fit, deform, &r.fit, &freed);
}

// Input points the one-sided fit leaves far off (tips no output vertex is
// closest to) pull their nearest output vertices (pull_towards_missed).
void pull_onto_misses(TriMesh& mesh, const TriangleMesh& input, const SurfaceFit& fit,
                      const DeformOptions& deform, HeldVertices& held, GuaranteedReport& r) {
  for (int round = 0; round < kMissedRounds && !r.fit.stopped; ++round) {
    r.missed_pulls +=
        pull_towards_missed(mesh, input, fit, deform, kMissedDistance * r.grid.h, held, r.fit);
  }
}

// Misses the moves could not close get a vertex of their own (insert_apexes),
// held to its point as the pulled ones.
void insert_apexes_at_misses(TriMesh& mesh, const TriangleMesh& input, const AabbTree& tree,
                             const SurfaceFit& fit, const DeformOptions& deform, HeldVertices& held,
                             GuaranteedReport& r) {
  for (int round = 0; round < kMissedRounds && !r.fit.stopped; ++round) {
    const ApexOptions apex{.min_distance = kMissedDistance * r.grid.h,
                           .bound = deform.bound,
                           .skip_boundary_misses = r.open.open,
                           .parallelism = deform.parallelism};
    ApexReport step;
    std::vector<Vec3> targets;
    const std::vector<uint32_t> added = insert_apexes(mesh, input, tree, apex, &step, &targets);
    r.apexes += step;
    if (added.empty()) break;
    for (size_t i = 0; i < added.size(); ++i) held.hold(added[i], targets[i], 1);
    deform_to_fit(mesh, fit, held.pulling(deform), &r.fit, &added);
  }
}

// --- Stage 6: topology check --------------------------------------------------

// The grid resolves topology only down to its cell size: say so when the
// result's differs from a closed input's.
void warn_on_topology_change(const MeshQuality& in_q, const TriangleMesh& out,
                             GuaranteedReport& r) {
  const MeshQuality out_q = measure_quality(out);
  r.open.output_loops = out_q.boundary_loops;
  if (in_q.boundary_edges > 0 &&
      (in_q.boundary_loops != out_q.boundary_loops || in_q.components != out_q.components)) {
    std::ostringstream msg;
    msg << "open input's topology changed at cell size " << r.grid.h << ": " << in_q.boundary_loops
        << " boundary loop(s) and " << in_q.components << " component(s) in, "
        << out_q.boundary_loops << " and " << out_q.components
        << " out (holes or gaps narrower than about a cell close, strips narrower than one "
           "open or vanish, parts that touch or intersect merge; a smaller target edge length "
           "resolves all but the last)";
    r.warnings.push_back(msg.str());
  }
  if (in_q.boundary_edges == 0 && (in_q.components != out_q.components ||
                                   in_q.euler_characteristic != out_q.euler_characteristic)) {
    std::ostringstream msg;
    msg << "topology changed at cell size " << r.grid.h << ": " << in_q.components
        << " component(s), Euler characteristic " << in_q.euler_characteristic << " in, "
        << out_q.components << " and " << out_q.euler_characteristic
        << " out (parts thinner than about a cell split or vanish; a smaller target edge length "
           "resolves them)";
    r.warnings.push_back(msg.str());
  }
}

}  // namespace

TriangleMesh remesh_guaranteed(const TriangleMesh& input, const GuaranteedOptions& o,
                               const StopToken& stop, GuaranteedReport* report) {
  check_options(o);
  GuaranteedReport local;
  GuaranteedReport& r = report ? *report : local;
  r = {};
  if (input.empty()) return {};
  const MeshQuality in_q = measure_input(input);
  const size_t target_faces = target_face_count(o, in_q);
  if (std::optional<TriangleMesh> as_is =
          in_bound_as_is(input, in_q, target_faces, o.min_angle_deg)) {
    r.warnings.push_back(
        "the input is already inside the bound at the target size: returned as is");
    return std::move(*as_is);
  }

  // Stages 1-2: grid, midpoint cubes, grid repair; open input cut back to it.
  const AabbTree tree(input, o.parallelism);
  std::optional<OpenInput> open;
  if (in_q.boundary_edges > 0) {
    open.emplace(OpenInput{.input = input, .tree = tree, .curves = BoundaryCurves(input)});
    open->threshold = winding_jump_centre(input, &r.open.threshold_spread);
    r.open.open = true;
    r.open.threshold = open->threshold;
    r.open.input_loops = in_q.boundary_loops;
  }
  const OpenInput* open_input = open ? &*open : nullptr;
  TriangleMesh initial = initial_surface(input, tree, in_q, o, target_faces, open_input, r);
  stop.checkpoint(0.3, "guaranteed: grid and midpoint cubes");

  // Stage 3: deform-to-fit, features, flips.
  auto t = Clock::now();
  TriMesh mesh = to_openmesh(initial);
  initial = {};
  // Planes around the closest input triangle count within about a third of
  // a cell: the fit follows coarse, curved facets instead of their mean.
  const SurfaceFit fit(input, tree, 0.35 * r.grid.h);
  DeformOptions deform{.alpha = o.alpha, .max_passes = o.fit_passes};
  deform.bound.min_angle_deg = o.min_angle_deg;
  deform.stop = &stop;
  deform.parallelism = o.parallelism;
  fit_midpoint_surface(mesh, fit, deform, r);
  fit_open_boundary(mesh, open_input, fit, deform, r);
  stop.checkpoint(0.4, "guaranteed: deform-to-fit");
  FeatureSnapping snapping(input, o.feature_angle_deg, o.seams);
  snap_to_features(mesh, fit, snapping, deform, r);
  flip_towards_input(mesh, fit, deform, r);
  r.feature_mean_distance = mean_feature_distance(mesh, snapping);
  stop.checkpoint(0.45, "guaranteed: features");
  r.seconds_fit = seconds_since(t);

  // Stage 4: nonobtuse decimation.
  t = Clock::now();
  const DecimationOptions decimation{
      .target_faces = target_faces, .alpha = o.alpha, .bound = deform.bound, .stop = &stop};
  decimate_to_target(mesh, fit, decimation, snapping, r);
  r.seconds_decimate = seconds_since(t);
  stop.checkpoint(0.7, "guaranteed: decimation");

  // Stage 5: finishing fits.
  t = Clock::now();
  smooth_and_refit(mesh, fit, deform, o.fit_rounds, stop, r);
  collapse_far_cones(mesh, fit, decimation, deform, open_input, r);
  HeldVertices held;
  pull_onto_misses(mesh, input, fit, deform, held, r);
  insert_apexes_at_misses(mesh, input, tree, fit, deform, held, r);
  if (r.fit.stopped || r.decimation.stopped)
    r.warnings.push_back(
        "time budget reached: the fit stopped early (every angle is still in bound)");
  r.seconds_fit += seconds_since(t);

  // Stage 6: topology check.
  if (open) measure_boundary(mesh, open->curves, r.open);
  TriangleMesh out = from_openmesh(mesh);
  if (open) orient_like_input(out, input, tree);
  warn_on_topology_change(in_q, out, r);
  return out;
}

}  // namespace nonobtuse
