#include "remesh/remesh.h"

#include "mesh/input_error.h"
#include "remesh/guaranteed/guaranteed_remeshing.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/local_remeshing.h"

#include <cmath>

namespace nonobtuse {

const char* to_string(RemeshMethod method) {
  switch (method) {
    case RemeshMethod::kNone:
      return "none";
    case RemeshMethod::kIsotropic:
      return "isotropic";
    case RemeshMethod::kLocal:
      return "local";
    case RemeshMethod::kGuaranteed:
      return "guaranteed";
  }
  return "unknown";
}

std::optional<RemeshMethod> parse_method(std::string_view name) {
  if (name == "none") return RemeshMethod::kNone;
  if (name == "isotropic") return RemeshMethod::kIsotropic;
  if (name == "local") return RemeshMethod::kLocal;
  if (name == "guaranteed") return RemeshMethod::kGuaranteed;
  return std::nullopt;
}

std::vector<std::string> method_names() {
  return {"none", "isotropic", "local", "guaranteed"};
}

void validate(const RemeshOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(o.target_edge_length >= 0 && std::isfinite(o.target_edge_length),
          "target edge length must be a finite number >= 0");
  require(o.target_edge_length == 0 || o.target_faces == 0,
          "give either a target edge length or a target face count, not both");
  validate(o.angles);
  require(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180,
          "feature angle must be in [0, 180] degrees");
  require(o.time_budget_s >= 0 && std::isfinite(o.time_budget_s),
          "time budget must be >= 0 seconds");
}

namespace {

// Unit area, for a target given as a face count (or none: keep the input's).
double area_of(const TriangleMesh& m) {
  double area = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3& a = m.positions[t[0]];
    area += 0.5 * ((m.positions[t[1]] - a) % (m.positions[t[2]] - a)).norm();
  }
  return area;
}

TriangleMesh run_isotropic(const TriangleMesh& input, const RemeshOptions& options,
                           const StopToken& stop, MethodReport* report) {
  if (input.empty()) return {};
  IsotropicOptions iso{.target_edge_length = options.target_edge_length,
                       .feature_angle_deg = options.feature_angle_deg};
  if (iso.target_edge_length == 0) {
    const uint64_t faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    iso.target_edge_length = edge_length_for_faces(area_of(input), faces);
  }
  if (!(iso.target_edge_length > 0)) return input;  // all faces have zero area: nothing to resample
  IsotropicReport r;
  TriangleMesh out = remesh_isotropic(input, iso, stop, &r);
  if (report) {
    report->warnings.insert(report->warnings.end(), r.warnings.begin(), r.warnings.end());
    report->stats["target_edge_length"] = iso.target_edge_length;
    report->stats["iterations"] = r.iterations;
    report->stats["splits"] = static_cast<double>(r.splits);
    report->stats["collapses"] = static_cast<double>(r.collapses);
    report->stats["flips"] = static_cast<double>(r.flips);
    report->stats["feature_edges"] = static_cast<double>(r.feature_edges);
  }
  return out;
}

TriangleMesh run_local(const TriangleMesh& input, const RemeshOptions& options,
                       const StopToken& stop, MethodReport* report) {
  if (input.empty()) return {};
  LocalOptions local{.target_edge_length = options.target_edge_length,
                     .angles = options.angles,
                     .feature_angle_deg = options.feature_angle_deg,
                     .keep_size = options.keep_size};
  if (local.target_edge_length == 0 && !(options.keep_size && options.target_faces == 0)) {
    const uint64_t faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    local.target_edge_length =
        edge_length_for_faces(area_of(input), faces) * std::sqrt(kIsotropicFaceExcess);
    if (!(local.target_edge_length > 0)) return input;  // all faces have zero area
  }
  LocalReport r;
  TriangleMesh out = remesh_local(input, local, stop, &r);
  if (report) {
    report->warnings.insert(report->warnings.end(), r.isotropic.warnings.begin(),
                            r.isotropic.warnings.end());
    report->warnings.insert(report->warnings.end(), r.warnings.begin(), r.warnings.end());
    auto& st = report->stats;
    st["target_edge_length"] = local.target_edge_length;
    st["iterations"] = r.isotropic.iterations;
    st["isotropic_splits"] = static_cast<double>(r.isotropic.splits);
    st["isotropic_collapses"] = static_cast<double>(r.isotropic.collapses);
    st["isotropic_flips"] = static_cast<double>(r.isotropic.flips);
    st["feature_edges"] = static_cast<double>(r.isotropic.feature_edges);
    st["rounds"] = r.rounds;
    st["bad_faces_initial"] = static_cast<double>(r.bad_initial);
    st["flips"] = static_cast<double>(r.flips);
    st["relocations"] = static_cast<double>(r.relocations);
    st["smoothing_moves"] = static_cast<double>(r.smoothing_moves);
    st["splits"] = static_cast<double>(r.splits);
    st["collapses"] = static_cast<double>(r.collapses);
    st["repairs_evaluated"] = static_cast<double>(r.attempts);
    st["obtuse_left"] = static_cast<double>(r.obtuse_left);
    st["below_min_left"] = static_cast<double>(r.below_min_left);
    st["boundary_below_min"] = static_cast<double>(r.boundary_below_min);
    st["released_feature_edges"] = static_cast<double>(r.released_feature_edges);
    st["stalled"] = r.stalled ? 1 : 0;
  }
  return out;
}

TriangleMesh run_guaranteed(const TriangleMesh& input, const RemeshOptions& options,
                            const StopToken& stop, MethodReport* report) {
  if (input.empty()) return {};
  if (options.angles.max_angle_deg < 90) {
    throw std::invalid_argument(
        "method guaranteed bounds angles by 90 degrees: max angle must be >= 90");
  }
  if (options.angles.min_angle_deg > 35) {
    throw std::invalid_argument(
        "method guaranteed bounds angles from below by at most 35 degrees: min angle must be <= "
        "35");
  }
  GuaranteedOptions g{.target_edge_length = options.target_edge_length,
                      .min_angle_deg = options.angles.min_angle_deg,
                      .feature_angle_deg = options.feature_angle_deg};
  if (g.target_edge_length == 0) {
    g.target_faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    g.target_edge_length = edge_length_for_faces(area_of(input), g.target_faces);
    if (!(g.target_edge_length > 0)) return input;  // all faces have zero area
  }
  GuaranteedReport r;
  TriangleMesh out = remesh_guaranteed(input, g, stop, &r);
  if (report) {
    report->warnings.insert(report->warnings.end(), r.warnings.begin(), r.warnings.end());
    auto& st = report->stats;
    st["target_edge_length"] = g.target_edge_length;
    st["cell_size"] = r.grid.h;
    st["grid_samples"] = static_cast<double>(r.grid.samples);
    st["winding_evaluations"] = static_cast<double>(r.grid.evaluated_samples);
    st["initial_faces"] = static_cast<double>(r.cubes.faces);
    st["centre_vertices"] = static_cast<double>(r.cubes.centre_vertices);
    st["feature_edges"] = static_cast<double>(r.feature_edges);
    st["feature_corners"] = static_cast<double>(r.feature_corners);
    st["feature_vertices"] = static_cast<double>(r.feature_vertices);
    st["missed_pulls"] = static_cast<double>(r.missed_pulls);
    st["grid_pieces_joined"] = static_cast<double>(r.components.joined);
    st["grid_voids_opened"] = static_cast<double>(r.components.opened);
    st["apex_face_splits"] = static_cast<double>(r.apexes.face_splits);
    st["apex_edge_splits"] = static_cast<double>(r.apexes.edge_splits);
    st["apex_infeasible"] = static_cast<double>(r.apexes.infeasible);
    st["cone_collapses"] = static_cast<double>(r.cones.collapses);
    st["feature_mean_distance"] = r.feature_mean_distance;
    st["flips"] = static_cast<double>(r.flips);
    st["fit_moves"] = static_cast<double>(r.fit.moves);
    st["fit_rejected"] = static_cast<double>(r.fit.rejected);
    st["fit_evaluations"] = static_cast<double>(r.fit.evaluations);
    st["fit_passes"] = r.fit.passes;
    st["seconds_grid"] = r.seconds_grid;
    st["seconds_fit"] = r.seconds_fit;
    st["seconds_decimate"] = r.seconds_decimate;
    st["collapses"] = static_cast<double>(r.decimation.collapses);
    st["collapse_evaluations"] = static_cast<double>(r.decimation.evaluations);
    st["collapses_infeasible"] = static_cast<double>(r.decimation.infeasible);
  }
  return out;
}

}  // namespace

TriangleMesh remesh(const TriangleMesh& input, const RemeshOptions& options,
                    const ProgressFn& progress, MethodReport* report) {
  validate(options);
  const StopToken stop(progress, options.time_budget_s);
  stop.checkpoint(0.0, to_string(options.method));
  TriangleMesh out;
  switch (options.method) {
    case RemeshMethod::kNone:
      out = input;
      break;
    case RemeshMethod::kIsotropic:
      out = run_isotropic(input, options, stop, report);
      break;
    case RemeshMethod::kLocal:
      out = run_local(input, options, stop, report);
      break;
    case RemeshMethod::kGuaranteed:
      out = run_guaranteed(input, options, stop, report);
      break;
  }
  stop.checkpoint(1.0, to_string(options.method));
  return out;
}

}  // namespace nonobtuse
