#include "remesh/remesh.h"

#include <cmath>

namespace nonobtuse {

const char* to_string(RemeshMethod method) {
  switch (method) {
    case RemeshMethod::kNone:
      return "none";
  }
  return "unknown";
}

std::optional<RemeshMethod> parse_method(std::string_view name) {
  if (name == "none") return RemeshMethod::kNone;
  return std::nullopt;
}

std::vector<std::string> method_names() {
  return {"none"};
}

void validate(const RemeshOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(o.target_edge_length >= 0 && std::isfinite(o.target_edge_length),
          "target edge length must be a finite number >= 0");
  require(o.target_edge_length == 0 || o.target_faces == 0,
          "give either a target edge length or a target face count, not both");
  require(o.min_angle_deg >= 0 && o.min_angle_deg <= 60, "min angle must be in [0, 60] degrees");
  require(o.max_angle_deg >= 60 && o.max_angle_deg <= 180,
          "max angle must be in [60, 180] degrees");
  require(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180,
          "feature angle must be in [0, 180] degrees");
  require(o.time_budget_s >= 0 && std::isfinite(o.time_budget_s),
          "time budget must be >= 0 seconds");
}

TriangleMesh remesh(const TriangleMesh& input, const RemeshOptions& options,
                    const ProgressFn& progress, MethodReport* report) {
  (void)report;
  validate(options);
  if (progress && !progress(0.0, to_string(options.method))) throw Cancelled();
  TriangleMesh out;
  switch (options.method) {
    case RemeshMethod::kNone:
      out = input;
      break;
  }
  if (progress && !progress(1.0, to_string(options.method))) throw Cancelled();
  return out;
}

}  // namespace nonobtuse
