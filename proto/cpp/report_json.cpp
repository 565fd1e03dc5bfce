#include "report_json.h"

#include <cmath>
#include <type_traits>
#include <variant>

namespace nonobtuse {

using json = nlohmann::ordered_json;

namespace {

// JSON has no NaN/Inf; a report must stay valid JSON whatever the geometry.
double finite(double v) {
  return std::isfinite(v) ? v : 0.0;
}

json vec3(const Vec3& v) {
  return json::array({finite(v[0]), finite(v[1]), finite(v[2])});
}

}  // namespace

json to_json(const MeshQuality& q) {
  json hist = json::array();
  for (size_t i = 0; i < q.angle_histogram.size(); ++i) {
    hist.push_back(
        {{"from_deg", 10 * i}, {"to_deg", 10 * (i + 1)}, {"count", q.angle_histogram[i]}});
  }
  json valence = json::object();
  for (const auto& [v, n] : q.valence_histogram) valence[std::to_string(v)] = n;
  return {
      {"vertices", q.vertices},
      {"unreferenced_vertices", q.unreferenced_vertices},
      {"faces", q.faces},
      {"boundary_edges", q.boundary_edges},
      {"boundary_loops", q.boundary_loops},
      {"non_manifold_edges", q.non_manifold_edges},
      {"non_manifold_vertices", q.non_manifold_vertices},
      {"inconsistently_oriented_edges", q.inconsistently_oriented_edges},
      {"components", q.components},
      {"euler_characteristic", q.euler_characteristic},
      {"degenerate_faces", q.degenerate_faces},
      {"min_angle_deg", finite(q.min_angle_deg)},
      {"max_angle_deg", finite(q.max_angle_deg)},
      {"mean_min_angle_deg", finite(q.mean_min_angle_deg)},
      {"obtuse_triangles", q.obtuse_triangles},
      {"obtuse_share", q.faces ? static_cast<double>(q.obtuse_triangles) / q.faces : 0.0},
      {"triangles_below_min_angle", q.triangles_below_min_angle},
      {"triangles_outside_bound", q.triangles_outside_bound},
      {"angle_bound_deg", {finite(q.min_angle_bound_deg), finite(q.max_angle_bound_deg)}},
      {"bound_met", q.bound_met()},
      {"angle_histogram", hist},
      {"valence_histogram", valence},
      {"edge_length",
       {{"min", finite(q.edge_length.min)},
        {"mean", finite(q.edge_length.mean)},
        {"max", finite(q.edge_length.max)}}},
      {"area", finite(q.area)},
      {"bbox",
       {{"min", vec3(q.bbox_min)},
        {"max", vec3(q.bbox_max)},
        {"diagonal", finite(q.bbox_diagonal)}}},
  };
}

json to_json(const SurfaceDistance& d) {
  return {
      {"hausdorff", finite(d.hausdorff)},
      {"hausdorff_percent_bbox", finite(d.hausdorff_percent_bbox)},
      {"rms", finite(d.rms)},
      {"rms_percent_bbox", finite(d.rms_percent_bbox)},
      {"mean", finite(d.mean)},
      {"hausdorff_output_to_input", finite(d.hausdorff_a_to_b)},
      {"hausdorff_input_to_output", finite(d.hausdorff_b_to_a)},
      {"rms_output_to_input", finite(d.rms_a_to_b)},
      {"rms_input_to_output", finite(d.rms_b_to_a)},
      {"reference_bbox_diagonal", finite(d.bbox_diagonal)},
      {"samples", {d.samples_a, d.samples_b}},
      {"sample_spacing", {finite(d.sample_spacing_a), finite(d.sample_spacing_b)}},
  };
}

json to_json(const RemeshOptions& o) {
  json j = {
      {"method", to_string(o.method)},
      {"min_angle_deg", o.angles.min_angle_deg},
      {"max_angle_deg", o.angles.max_angle_deg},
      {"feature_angle_deg", o.feature_angle_deg},
      {"keep_size", o.keep_size},
  };
  if (o.target_edge_length > 0) j["target_edge_length"] = o.target_edge_length;
  if (o.target_faces > 0) j["target_faces"] = o.target_faces;
  if (o.time_budget_s > 0) j["time_budget_s"] = o.time_budget_s;
  return j;
}

json to_json(const IsotropicReport& r) {
  return {
      {"iterations", r.iterations},
      {"splits", r.splits},
      {"collapses", r.collapses},
      {"flips", r.flips},
      {"feature_edges", r.feature_edges},
      {"pruned_feature_edges", r.pruned_feature_edges},
      {"boundary_edges", r.boundary_edges},
      {"seam_edges", r.seam_edges},
      {"corners", r.corners},
      {"rejected_moves", r.rejected_moves},
  };
}

json to_json(const LocalReport& r) {
  return {
      {"isotropic", to_json(r.isotropic)},
      {"rounds", r.rounds},
      {"bad_faces_initial", r.bad_initial},
      {"flips", r.flips},
      {"relocations", r.relocations},
      {"splits", r.splits},
      {"split_relaxations", r.split_relaxations},
      {"collapses", r.collapses},
      {"smoothing_moves", r.smoothing_moves},
      {"repairs_evaluated", r.attempts},
      {"released_feature_edges", r.released_feature_edges},
      {"obtuse_left", r.obtuse_left},
      {"below_min_left", r.below_min_left},
      {"boundary_below_min", r.boundary_below_min},
      {"below_boundary_min", r.below_boundary_min},
      {"forced_below_min", r.forced_below_min},
      {"min_angle_deg", finite(r.min_angle_deg)},
      {"max_angle_deg", finite(r.max_angle_deg)},
      {"bound_met", r.bound_met},
      {"min_angle_out_of_reach", r.min_angle_out_of_reach},
      {"fallback_passes", r.fallback_passes},
      {"refined_edges", r.refined_edges},
      {"fallback_min_angle_deg", finite(r.fallback_min_angle_deg)},
      {"fallback_ms", finite(r.fallback_ms)},
      {"restarts", r.restarts},
      {"stalled", r.stalled},
      {"out_of_budget", r.out_of_budget},
  };
}

json to_json(const OpenSurfaceReport& r) {
  return {
      {"threshold", finite(r.threshold)},
      {"threshold_spread", finite(r.threshold_spread)},
      {"boundary_loops_in", r.input_loops},
      {"boundary_loops_out", r.output_loops},
      {"cut_faces", r.removed_faces},
      {"restored_faces", r.restored_faces},
      {"boundary_vertices", r.boundary_vertices},
      {"boundary_moves", r.boundary_moves},
      {"trimmed_faces", r.trimmed_faces},
      {"boundary_collapses", r.boundary_collapses},
      {"boundary_faces_added", r.boundary_faces_added},
      {"boundary_corners", r.boundary_corners},
      {"boundary_max_distance", finite(r.boundary_max_distance)},
      {"boundary_mean_distance", finite(r.boundary_mean_distance)},
  };
}

json to_json(const GuaranteedReport& r) {
  json j = {
      {"cell_size", finite(r.grid.h)},
      {"grid_samples", r.grid.samples},
      {"inside_samples", r.grid.inside_samples},
      {"winding_evaluations", r.grid.evaluated_samples},
      {"open_edges", r.grid.open_edges},
      {"initial_faces", r.cubes.faces},
      {"centre_vertices", r.cubes.centre_vertices},
      {"thin_part_samples", r.thin_parts.flipped_samples},
      {"grid_pieces_joined", r.components.joined},
      {"grid_voids_opened", r.components.opened},
      {"feature_edges", r.feature_edges},
      {"feature_corners", r.feature_corners},
      {"feature_vertices", r.feature_vertices},
      {"feature_mean_distance", finite(r.feature_mean_distance)},
      {"flips", r.flips},
      {"valence_flips", r.valence_flips},
      {"missed_pulls", r.missed_pulls},
      {"apex_face_splits", r.apexes.face_splits},
      {"apex_edge_splits", r.apexes.edge_splits},
      {"apex_infeasible", r.apexes.infeasible},
      {"cone_collapses", r.cones.collapses},
      {"fit_moves", r.fit.moves},
      {"fit_rejected", r.fit.rejected},
      {"fit_evaluations", r.fit.evaluations},
      {"fit_passes", r.fit.passes},
      {"collapses", r.decimation.collapses},
      {"collapse_evaluations", r.decimation.evaluations},
      {"collapses_infeasible", r.decimation.infeasible},
      {"stopped_by_budget", r.fit.stopped || r.decimation.stopped},
      {"seconds_grid", finite(r.seconds_grid)},
      {"seconds_fit", finite(r.seconds_fit)},
      {"seconds_decimate", finite(r.seconds_decimate)},
  };
  if (r.open.open) j["open"] = to_json(r.open);
  return j;
}

json to_json(const RepairReport& r) {
  return {
      {"welded_vertices", r.welded_vertices},
      {"degenerate_faces", r.degenerate_faces},
      {"duplicate_faces", r.duplicate_faces},
      {"zero_area_faces", r.zero_area_faces},
      {"non_manifold_edges", r.non_manifold_edges},
      {"non_manifold_vertices", r.non_manifold_vertices},
      {"vertices_added", r.vertices_added},
      {"flipped_faces", r.flipped_faces},
      {"cut_edges", r.cut_edges},
      {"unreferenced_vertices", r.unreferenced_vertices},
  };
}

json to_json(const MethodReport& r) {
  return std::visit(
      [](const auto& details) -> json {
        if constexpr (std::is_same_v<std::decay_t<decltype(details)>, std::monostate>) {
          return nullptr;
        } else {
          return to_json(details);
        }
      },
      r.details);
}

json to_json(const UnitRun& u) {
  return {
      {"name", u.name},
      {"input_faces", u.input_faces},
      {"output_faces", u.output_faces},
      {"space", to_string(u.space)},
      {"instances", u.instances},
      {"repairs", to_json(u.repairs)},
      {"target_edge_length", finite(u.method.target_edge_length)},
      {"method_stats", to_json(u.method)},
      {"attributes", u.attribute_charts == 0
                         ? json(nullptr)
                         : json{{"charts", u.attribute_charts},
                                {"seam_edges", u.seam_segments},
                                {"seam_straddling_faces", u.seam_straddling_faces},
                                {"output_vertices", u.attribute_vertices}}},
  };
}

json to_json(const RunReport& r) {
  json timings = json::object();
  for (const auto& [stage, ms] : r.timings_ms) timings[stage] = finite(ms);
  json repairs = to_json(r.repairs);
  repairs["enabled"] = r.repair;
  json units = json::array();
  for (const UnitRun& u : r.units) units.push_back(to_json(u));
  json j = {
      {"method", to_string(r.options.method)},
      {"options", to_json(r.options)},
      {"input", to_json(r.input)},
      {"output", to_json(r.output)},
      {"bound_met", r.bound_met},
      {"encoding",
       {{"draco", r.encoding.draco},
        {"position_bits", r.encoding.position_bits},
        {"max_position_shift", finite(r.encoding.max_position_shift)},
        {"before",
         {{"min_angle_deg", finite(r.encoding.min_angle_before_deg)},
          {"max_angle_deg", finite(r.encoding.max_angle_before_deg)},
          {"obtuse_triangles", r.encoding.obtuse_before},
          {"triangles_below_min_angle", r.encoding.below_min_before}}}}},
      {"repairs", repairs},
      {"timings_ms", timings},
      {"warnings", r.warnings},
      {"units", units},
  };
  j["error"] = r.error ? to_json(*r.error) : json(nullptr);
  return j;
}

json mesh_report_json(const std::string& file, const MeshQuality& quality,
                      const SurfaceDistance* error, const std::vector<std::string>& warnings) {
  json j = to_json(quality);
  j["file"] = file;
  if (error) j["error"] = to_json(*error);
  j["warnings"] = warnings;
  return j;
}

}  // namespace nonobtuse
