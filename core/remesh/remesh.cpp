#include "remesh/remesh.h"

#include "mesh/input_error.h"

#include <cmath>
#include <sstream>
#include <utility>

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

OptionError::OptionError(std::string field, std::string reason)
    : std::invalid_argument(field + ": " + reason),
      field_(std::move(field)),
      reason_(std::move(reason)) {}

SupportedBounds supported_bounds(RemeshMethod method) {
  switch (method) {
    case RemeshMethod::kNone:
    case RemeshMethod::kIsotropic:
      return {.why = "the method does not bound angles; the report measures against them"};
    case RemeshMethod::kLocal:
      return {.ordered = true, .why = "its repairs aim inside (θmin, θmax)"};
    case RemeshMethod::kGuaranteed:
      return {.min_hi = 35,
              .max_lo = 90,
              .why =
                  "its cube table gives angles in [35.26°, 90°] and every later step keeps "
                  "them inside"};
  }
  return {};
}

namespace {

std::string degrees(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "] degrees";
  return s.str();
}

}  // namespace

void validate(const RemeshOptions& o) {
  auto require = [](bool ok, const char* field, const std::string& reason) {
    if (!ok) throw OptionError(field, reason);
  };
  require(o.target_edge_length >= 0 && std::isfinite(o.target_edge_length), "target_edge_length",
          "must be a finite number >= 0");
  require(o.target_edge_length == 0 || o.target_faces == 0, "target_faces",
          "give either a target edge length or a target face count, not both");
  // Negated comparisons so that NaN fails them too.
  const SupportedBounds b = supported_bounds(o.method);
  const std::string method = std::string(" for method ") + to_string(o.method) + " (" + b.why + ")";
  const double lo = o.angles.min_angle_deg, hi = o.angles.max_angle_deg;
  require(lo >= b.min_lo && lo <= b.min_hi, "min_angle_deg",
          "must be in " + degrees(b.min_lo, b.min_hi) + method);
  require(hi >= b.max_lo && hi <= b.max_hi, "max_angle_deg",
          "must be in " + degrees(b.max_lo, b.max_hi) + method);
  require(!b.ordered || lo < hi, "min_angle_deg", "must be below max_angle_deg" + method);
  require(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180, "feature_angle_deg",
          "must be in [0, 180] degrees");
  require(o.time_budget_s >= 0 && std::isfinite(o.time_budget_s), "time_budget_s",
          "must be >= 0 seconds");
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

// Every warning of a method's report, in the order the report lists them.
void collect_warnings(const std::vector<std::string>& from, MethodReport& report) {
  report.warnings.insert(report.warnings.end(), from.begin(), from.end());
}

TriangleMesh run_isotropic(const TriangleMesh& input, const RemeshOptions& options,
                           const StopToken& stop, MethodReport& report) {
  if (input.empty()) return {};
  IsotropicOptions iso{.target_edge_length = options.target_edge_length,
                       .feature_angle_deg = options.feature_angle_deg,
                       .seams = options.seams,
                       .parallelism = options.parallelism};
  if (iso.target_edge_length == 0) {
    const uint64_t faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    iso.target_edge_length = edge_length_for_faces(area_of(input), faces);
  }
  if (!(iso.target_edge_length > 0)) return input;  // all faces have zero area: nothing to resample
  IsotropicReport& r = report.details.emplace<IsotropicReport>();
  TriangleMesh out = remesh_isotropic(input, iso, stop, &r);
  report.target_edge_length = iso.target_edge_length;
  collect_warnings(r.warnings, report);
  return out;
}

TriangleMesh run_local(const TriangleMesh& input, const RemeshOptions& options,
                       const PositionStorage& storage, const StopToken& stop,
                       MethodReport& report) {
  if (input.empty()) return {};
  LocalOptions local{.target_edge_length = options.target_edge_length,
                     .angles = options.angles,
                     .feature_angle_deg = options.feature_angle_deg,
                     .keep_size = options.keep_size,
                     .seams = options.seams};
  local.storage = storage;
  local.parallelism = options.parallelism;
  if (local.target_edge_length == 0 && !(options.keep_size && options.target_faces == 0)) {
    const uint64_t faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    local.target_edge_length =
        edge_length_for_faces(area_of(input), faces) * std::sqrt(kIsotropicFaceExcess);
    if (!(local.target_edge_length > 0)) return input;  // all faces have zero area
  }
  LocalReport& r = report.details.emplace<LocalReport>();
  TriangleMesh out = remesh_local(input, local, stop, &r);
  report.target_edge_length = local.target_edge_length;
  collect_warnings(r.isotropic.warnings, report);
  collect_warnings(r.warnings, report);
  return out;
}

TriangleMesh run_guaranteed(const TriangleMesh& input, const RemeshOptions& options,
                            const StopToken& stop, MethodReport& report) {
  if (input.empty()) return {};
  GuaranteedOptions g{.target_edge_length = options.target_edge_length,
                      .min_angle_deg = options.angles.min_angle_deg,
                      .feature_angle_deg = options.feature_angle_deg,
                      .seams = options.seams,
                      .parallelism = options.parallelism};
  if (g.target_edge_length == 0) {
    g.target_faces = options.target_faces > 0 ? options.target_faces : input.triangles.size();
    g.target_edge_length = edge_length_for_faces(area_of(input), g.target_faces);
    if (!(g.target_edge_length > 0)) return input;  // all faces have zero area
  }
  GuaranteedReport& r = report.details.emplace<GuaranteedReport>();
  TriangleMesh out = remesh_guaranteed(input, g, stop, &r);
  report.target_edge_length = g.target_edge_length;
  collect_warnings(r.warnings, report);
  return out;
}

}  // namespace

TriangleMesh remesh(const TriangleMesh& input, const RemeshOptions& options,
                    const ProgressFn& progress, MethodReport* report,
                    const PositionStorage& storage) {
  validate(options);
  MethodReport unused;
  MethodReport& r = report ? *report : unused;
  r = {};
  const StopToken stop(progress, options.time_budget_s);
  stop.checkpoint(0.0, to_string(options.method));
  TriangleMesh out;
  switch (options.method) {
    case RemeshMethod::kNone:
      out = input;
      break;
    case RemeshMethod::kIsotropic:
      out = run_isotropic(input, options, stop, r);
      break;
    case RemeshMethod::kLocal:
      out = run_local(input, options, storage, stop, r);
      break;
    case RemeshMethod::kGuaranteed:
      out = run_guaranteed(input, options, stop, r);
      break;
  }
  stop.checkpoint(1.0, to_string(options.method));
  return out;
}

}  // namespace nonobtuse
