// JSON forms of the core's reports and options, as described by
// proto/schemas/*.schema.json.
#pragma once

#include "pipeline/remesh_job.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"

#include <nlohmann/json.hpp>

namespace nonobtuse {

nlohmann::ordered_json to_json(const MeshQuality& quality);
nlohmann::ordered_json to_json(const SurfaceDistance& distance);
nlohmann::ordered_json to_json(const RemeshOptions& options);
// A method's report for one unit ("method_stats"): null for method none.
nlohmann::ordered_json to_json(const IsotropicReport& report);
nlohmann::ordered_json to_json(const LocalReport& report);
nlohmann::ordered_json to_json(const GuaranteedReport& report);
nlohmann::ordered_json to_json(const MethodReport& report);
nlohmann::ordered_json to_json(const RepairReport& report);
nlohmann::ordered_json to_json(const UnitRun& unit);
nlohmann::ordered_json to_json(const RunReport& report);

// The `nonobtuse report` document: {"mesh": quality, "error": distance?, ...}.
nlohmann::ordered_json mesh_report_json(const std::string& file, const MeshQuality& quality,
                                        const SurfaceDistance* error,
                                        const std::vector<std::string>& warnings);

}  // namespace nonobtuse
