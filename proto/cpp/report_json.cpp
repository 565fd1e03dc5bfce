#include "report_json.h"

#include <cmath>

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
  };
}

json to_json(const RemeshOptions& o) {
  json j = {
      {"method", to_string(o.method)},
      {"min_angle_deg", o.angles.min_angle_deg},
      {"max_angle_deg", o.angles.max_angle_deg},
      {"feature_angle_deg", o.feature_angle_deg},
      {"keep_size", o.keep_size},
      {"seed", o.seed},
  };
  if (o.target_edge_length > 0) j["target_edge_length"] = o.target_edge_length;
  if (o.target_faces > 0) j["target_faces"] = o.target_faces;
  if (o.time_budget_s > 0) j["time_budget_s"] = o.time_budget_s;
  return j;
}

json to_json(const RunReport& r) {
  json timings = json::object();
  for (const auto& [stage, ms] : r.timings_ms) timings[stage] = finite(ms);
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
      {"timings_ms", timings},
      {"warnings", r.warnings},
      {"units", r.units},
      {"method_stats", r.method_stats},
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
