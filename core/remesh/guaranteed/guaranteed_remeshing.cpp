#include "remesh/guaranteed/guaranteed_remeshing.h"

#include "geometry/aabb_tree.h"
#include "mesh/input_error.h"
#include "mesh/openmesh_convert.h"
#include "quality/mesh_quality.h"
#include "remesh/guaranteed/apex_insertion.h"
#include "remesh/guaranteed/deform_to_fit.h"
#include "remesh/guaranteed/feature_snapping.h"
#include "remesh/guaranteed/grid_components.h"
#include "remesh/guaranteed/inside_outside.h"
#include "remesh/guaranteed/midpoint_cubes.h"
#include "remesh/guaranteed/nonobtuse_decimation.h"
#include "remesh/guaranteed/surface_fit.h"
#include "remesh/guaranteed/thin_parts.h"
#include "remesh/isotropic_remeshing.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace nonobtuse {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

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

// Low-valence vertices farther than this many cells from the input are
// collapsed (see collapse_cones).
constexpr double kConeDistance = 0.05;

// See pull_towards_missed: input vertices farther than this many cells from
// the output pull, in this many rounds.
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
  const AabbTree tree(out);
  const std::vector<uint8_t> used = referenced_vertices(input);
  const double min2 = min_distance * min_distance;
  std::vector<uint8_t> pulled(mesh.n_vertices(), 0);
  std::vector<uint32_t> seeds;
  for (size_t i = 0; i < input.positions.size(); ++i) {
    const Vec3& p = input.positions[i];
    // Nearly all points are near: the bounded test is far cheaper.
    if (!used[i] || tree.any_within(p, min2)) continue;
    const ClosestPoint cp = tree.closest_point(p);
    if (!(cp.sqr_distance > min2)) continue;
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

}  // namespace

TriangleMesh remesh_guaranteed(const TriangleMesh& input, const GuaranteedOptions& o,
                               const StopToken& stop, GuaranteedReport* report) {
  if (!(o.target_edge_length > 0) || !std::isfinite(o.target_edge_length))
    throw std::invalid_argument("guaranteed: target edge length must be > 0");
  if (!(o.min_angle_deg >= 0 && o.min_angle_deg <= 35))
    throw std::invalid_argument(
        "guaranteed: min angle must be in [0, 35] degrees (the midpoint cubes table's bound)");
  GuaranteedReport local;
  GuaranteedReport& r = report ? *report : local;
  r = {};
  if (input.empty()) return {};
  // Measured once: its area sizes the target, its box guards the grid, and
  // its topology is what the result is compared with at the end.
  const MeshQuality in_q = measure_quality(input);
  if (!std::isfinite(in_q.bbox_diagonal)) {
    throw InputError(InputErrorCode::kOutOfRange,
                     "guaranteed: the input's coordinates span more than a double can measure");
  }
  const double wanted =
      o.target_faces > 0
          ? double(o.target_faces)
          : std::ceil(kIsotropicFaceExcess * in_q.area /
                      (std::sqrt(3.0) / 4 * o.target_edge_length * o.target_edge_length));
  // The grid's sample limit (40M) could not give more faces than this anyway.
  constexpr double kMaxFaces = 10e6;
  if (!(wanted <= kMaxFaces)) {
    std::ostringstream m;
    m << "guaranteed: target edge length " << o.target_edge_length << " would make about " << wanted
      << " faces (limit " << uint64_t(kMaxFaces) << ")";
    throw std::invalid_argument(m.str());
  }
  const size_t target_faces = std::max<size_t>(1, size_t(wanted));
  auto check = [&](double fraction, const char* stage) { stop.checkpoint(fraction, stage); };

  // Stage 1: inside/outside. The sample limit bounds memory (8 bytes per
  // sample while classifying); beyond it the cells grow, with a warning.
  const double grid_faces = double(target_faces) * o.oversampling;
  InsideOutsideOptions grid_options{
      .cell_size = o.cell_factor * o.target_edge_length / std::sqrt(o.oversampling),
      .absolute_cell_size = true,
      .float_exact = true,
      .max_samples = 40'000'000};
  // Beyond this the result is refused (below): extraction stops there
  // rather than build a mesh of millions of faces first.
  const size_t face_limit = size_t(4 * grid_faces) + 10000;
  const MidpointCubesOptions cubes_options{.max_faces = face_limit};
  auto t = Clock::now();
  VoxelGrid grid = classify_inside_outside(input, grid_options, &r.grid);
  TriangleMesh initial = extract_midpoint_surface(grid, cubes_options, &r.cubes);
  // A closed input smaller than a cell (a target coarser than the shape)
  // still has a volume: finer cells find it; the smallest midpoint surface
  // is an octahedron of 8 faces.
  auto grid_limited = [&] {
    for (const std::string& w : r.grid.warnings)
      if (w.rfind("grid limited", 0) == 0) return true;
    return false;
  };
  for (int halvings = 0;
       r.grid.inside_samples == 0 && r.grid.open_edges == 0 && !grid_limited() && halvings < 12;
       ++halvings) {
    grid_options.cell_size *= 0.5;
    grid = classify_inside_outside(input, grid_options, &r.grid);
    initial = extract_midpoint_surface(grid, cubes_options, &r.cubes);
    if (r.grid.inside_samples > 0) {
      r.warnings.push_back("target size coarser than the input: cell size reduced to " +
                           std::to_string(r.grid.h) + " to resolve it");
    }
  }
  // The midpoint surface's face count scales as 1 / h^2 but its constant
  // depends on the shape (curvature, flat axis-aligned parts): one more grid
  // at the corrected size lands within a few percent of the target.
  // Shapes far from a closed surface's 1 / h^2 (a needle grows as 1 / h)
  // take a few more rounds.
  for (int round = 0; round < 4 && r.grid.inside_samples > 0; ++round) {
    // A truncated surface has more faces than the limit: cells at least 4x larger.
    const double excess = r.cubes.truncated ? 4 * double(face_limit) / grid_faces
                                            : double(r.cubes.faces) / grid_faces;
    if (std::abs(excess - 1) <= 0.04) break;
    InsideOutsideOptions next = grid_options;
    next.cell_size *= std::sqrt(excess);
    InsideOutsideReport next_report;
    VoxelGrid next_grid = classify_inside_outside(input, next, &next_report);
    // Cells so large that nothing is inside: the smallest surface it had is it.
    if (next_report.inside_samples == 0) break;
    MidpointCubesReport next_cubes;
    initial = extract_midpoint_surface(next_grid, cubes_options, &next_cubes);
    grid_options = next;
    grid = std::move(next_grid);
    r.grid = next_report;
    r.cubes = next_cubes;
  }
  // Parts the samples missed, recovered on the final grid (a few rounds: a
  // recovered fin can expose its own missed tip). A recovered part is at
  // least a cell thick, so hair-like parts would multiply the faces: a round
  // that adds more than 10% of the calibrated faces is undone.
  const size_t calibrated_faces = r.cubes.faces;
  for (int round = 0; round < 3 && !r.cubes.truncated && !initial.empty(); ++round) {
    ThinPartReport step;
    std::vector<size_t> flipped;
    if (recover_thin_parts(input, initial, grid, {}, &step, &flipped) == 0) break;
    MidpointCubesReport cubes;
    TriangleMesh recovered = extract_midpoint_surface(grid, cubes_options, &cubes);
    if (cubes.truncated || double(cubes.faces) > 1.1 * double(calibrated_faces)) {
      for (size_t s : flipped) grid.inside[s] = grid.inside[s] ? 0 : 1;
      r.warnings.push_back("thin parts not recovered: " + std::to_string(step.missed_points) +
                           " input points are more than 0.75 cells from the surface, but growing "
                           "them would add more than 10% faces");
      break;
    }
    if (round == 0) {
      r.thin_parts = step;
    } else {
      r.thin_parts.flipped_samples += step.flipped_samples;
    }
    initial = std::move(recovered);
    r.cubes = cubes;
    r.grid.inside_samples = grid.count_inside();
  }
  // Pieces and voids the input does not have, joined or opened (measured on
  // the 15 closed shared cases: homer at L 0.83 -> 0.67 % of the diagonal,
  // its three floating finger tips joined; cheburashka at L/2 0.40 -> 0.28 %,
  // spot at L/2 0.75 -> 0.69 %; the other 12 unchanged, with no extra piece).
  const AabbTree tree(input);
  // Labelling the grid costs a word per sample: only when the surface shows
  // more components than the input has.
  if (!r.cubes.truncated && !initial.empty() && count_components(initial) > in_q.components &&
      repair_grid_components(grid, tree, in_q.components, {}, &r.components) > 0) {
    initial = extract_midpoint_surface(grid, cubes_options, &r.cubes);
    r.grid.inside_samples = grid.count_inside();
  }
  r.seconds_grid = seconds_since(t);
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
  if (r.grid.open_edges > 0) {
    r.warnings.push_back("input has " + std::to_string(r.grid.open_edges) +
                         " open edges: holes were closed where the winding number is >= 1/2");
  }
  // What no later stage can undo (decimation keeps the bound, so it takes
  // off little): a midpoint surface far above the target is refused before
  // it costs gigabytes.
  if (r.cubes.truncated) {
    std::ostringstream msg;
    msg << "guaranteed: the input's volume needs more than " << face_limit
        << " faces at the grid's cell size " << r.grid.h << " (target " << target_faces
        << "): a part far thinner or longer than the rest (a needle or spike?)";
    throw InputError(InputErrorCode::kTooLarge, msg.str());
  }
  check(0.3, "guaranteed: grid and midpoint cubes");

  // Stage 3: deform-to-fit, alternating with constrained smoothing.
  t = Clock::now();
  TriMesh mesh = to_openmesh(initial);
  initial = {};
  // Planes around the closest input triangle count within about a third of
  // a cell: the fit follows coarse, curved facets instead of their mean.
  const SurfaceFit fit(input, tree, 0.35 * r.grid.h);
  DeformOptions deform{.alpha = o.alpha, .max_passes = o.fit_passes};
  deform.bound.min_angle_deg = o.min_angle_deg;
  deform.stop = &stop;
  // Fit the fine midpoint surface first, so that decimation's quadrics see
  // the input's shape, then decimate to the target and fit again.
  deform_to_fit(mesh, fit, deform, &r.fit);
  raise_pinned_cones(mesh, fit, deform, 0.1 * r.grid.h, r);
  check(0.4, "guaranteed: deform-to-fit");
  // Once the surface is close, vertices next to the input's creases are
  // matched to them and pulled on.
  FeatureSnapping snapping(input, o.feature_angle_deg);
  r.feature_edges = snapping.feature_edges();
  r.feature_corners = snapping.corners();
  if (snapping.feature_edges() > 0) {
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
  std::vector<uint32_t> flipped;
  r.flips = fit_flips(mesh, fit, deform, 3, &flipped);
  if (r.flips > 0) deform_to_fit(mesh, fit, deform, &r.fit, &flipped);
  // How close the matched vertices came to their curves: the feasible
  // regions can hold some back.
  size_t matched = 0;
  for (auto v : mesh.vertices()) {
    Vec3 target;
    if (!snapping.target(v.idx(), mesh.point(v), &target)) continue;
    r.feature_mean_distance += (target - mesh.point(v)).norm();
    ++matched;
  }
  if (matched > 0) r.feature_mean_distance /= double(matched);
  check(0.45, "guaranteed: features");
  r.seconds_fit = seconds_since(t);

  t = Clock::now();
  DecimationOptions decimation{
      .target_faces = target_faces, .alpha = o.alpha, .bound = deform.bound, .stop = &stop};
  // Only a clear excess is worth the collapse queue: at θmin = 30° few
  // collapses of a fitted midpoint surface keep the bound.
  if (mesh.n_faces() > 1.1 * double(target_faces)) {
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
  r.seconds_decimate = seconds_since(t);
  check(0.7, "guaranteed: decimation");

  t = Clock::now();
  for (int round = 0; round < o.fit_rounds && !r.fit.stopped; ++round) {
    constrained_smoothing(mesh, deform, &r.fit);
    deform_to_fit(mesh, fit, deform, &r.fit);
    check(0.7 + 0.3 * (round + 1) / o.fit_rounds, "guaranteed: smoothing and fit");
  }
  // Measured on the 15 closed shared cases (with the corner flips above):
  // at 0.25 h and two rounds the Hausdorff distance falls on 10 of them
  // (homer at L 1.03 -> 0.91 % of the diagonal, spot at L 1.27 -> 0.84 %,
  // homer at 2L 2.41 -> 1.54 %) and rises on 3 by at most 0.05 points, for a
  // few percent of the time (the pulls are a few dozen vertices); at 0.5 h
  // most tips stay cut off. Held (every later fit pulls them too), homer at
  // 2L falls further to 1.41 % and cheburashka at 2L 2.42 -> 2.24 %.
  // Valence-4 cones the fit left off the input go (measured on the 15
  // closed shared cases: fandisk at L 0.67 -> 0.53 % of the diagonal, homer
  // at L/2 0.29 -> 0.23 %, rocker-arm at L/2 0.23 -> 0.19 % and at 2L
  // 0.80 -> 0.70 %; spot at L/2 0.65 -> 0.72 %; within 0.02 points on the
  // other 10; a torus of 15k faces 0.29 -> 0.13 %, where they were the
  // whole error). Before the pulls: vertex indices stay as they are.
  if (!r.fit.stopped) {
    const std::vector<uint32_t> kept =
        collapse_cones(mesh, fit, decimation, kConeDistance * r.grid.h, &r.cones);
    if (!kept.empty()) deform_to_fit(mesh, fit, deform, &r.fit, &kept);
  }
  HeldVertices held;
  for (int round = 0; round < kMissedRounds && !r.fit.stopped; ++round) {
    r.missed_pulls +=
        pull_towards_missed(mesh, input, fit, deform, kMissedDistance * r.grid.h, held, r.fit);
  }
  // Misses the moves could not close get a vertex of their own, held to
  // its point as the pulled ones. Measured on the 15 closed shared cases,
  // with the held pulls: rocker-arm at 2L 1.15 -> 0.80 %, homer at L
  // 0.88 -> 0.83 %, spot at L 0.72 -> 0.71 %, unchanged on 10. Dents along
  // the normal for faces whose miss lies beside them then took fandisk at
  // L/2 0.33 -> 0.29 %, spot at L/2 0.69 -> 0.65 %, homer at L/2 0.31 ->
  // 0.29 %, none worse.
  for (int round = 0; round < kMissedRounds && !r.fit.stopped; ++round) {
    const ApexOptions apex{.min_distance = kMissedDistance * r.grid.h, .bound = deform.bound};
    ApexReport step;
    std::vector<Vec3> targets;
    const std::vector<uint32_t> added = insert_apexes(mesh, input, tree, apex, &step, &targets);
    r.apexes += step;
    if (added.empty()) break;
    for (size_t i = 0; i < added.size(); ++i) held.hold(added[i], targets[i], 1);
    deform_to_fit(mesh, fit, held.pulling(deform), &r.fit, &added);
  }
  if (r.fit.stopped || r.decimation.stopped)
    r.warnings.push_back(
        "time budget reached: the fit stopped early (every angle is still in bound)");
  r.seconds_fit += seconds_since(t);
  TriangleMesh out = from_openmesh(mesh);
  // The grid resolves topology only down to its cell size: say so when the
  // result's differs from a closed input's.
  const MeshQuality out_q = measure_quality(out);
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
  return out;
}

}  // namespace nonobtuse
