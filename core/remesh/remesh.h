// The remeshing entry point: options common to every method and the dispatch
// to one of them. Methods work on one unit (one glTF primitive) at a time.
#pragma once

#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/guaranteed_remeshing.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/local_remeshing.h"
#include "remesh/stage.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace nonobtuse {

enum class RemeshMethod {
  kNone,        // decode, weld, report, encode: the pipeline without remeshing
  kIsotropic,   // Botsch-Kobbelt isotropic remeshing (remesh/isotropic_remeshing.h); no angle bound
  kLocal,       // isotropic + obtuse-triangle elimination (remesh/local_remeshing.h): the default
  kGuaranteed,  // [θmin, 90°] by construction (remesh/guaranteed/guaranteed_remeshing.h)
};

const char* to_string(RemeshMethod method);
std::optional<RemeshMethod> parse_method(std::string_view name);
// Names accepted by parse_method, for usage messages.
std::vector<std::string> method_names();

struct RemeshOptions {
  RemeshMethod method = RemeshMethod::kLocal;
  double target_edge_length = 0;  // absolute, mesh units, > 0; 0 = from target_faces or the input
  uint64_t target_faces = 0;      // whole-document face count; 0 = keep about the input's
  AngleBounds angles = {};        // [θmin, θmax], default [30°, 90°]
  double feature_angle_deg = 60;  // dihedral angle that makes an edge a feature line; 180 = none
  bool keep_size = false;         // post-process: change the input as little as needed
  double time_budget_s = 0;       // wall-clock budget for the method, seconds; 0 = none
};

// Throws std::invalid_argument naming the first option out of range.
void validate(const RemeshOptions& options);

// The method's own report for one unit, typed: nothing is merged across units
// or flattened (a unit's target length is not another's).
using MethodDetails = std::variant<std::monostate,  // method none, or nothing to remesh
                                   IsotropicReport, LocalReport, GuaranteedReport>;

struct MethodReport {
  // Mesh units: the edge length the method aimed at for this unit (from the
  // options, or derived from the face target and the unit's area); 0 when it
  // aimed at none (method none, empty or zero-area input).
  double target_edge_length = 0;
  MethodDetails details;
  std::vector<std::string> warnings;  // every warning of the method, in order
};

// Remeshes one unit. `progress` is called between passes with the fraction
// done and the stage; returning false cancels (throws Cancelled). The time
// budget counts from the call. \pre the mesh passed core/io validation
// (finite, indices in range).
TriangleMesh remesh(const TriangleMesh& input, const RemeshOptions& options,
                    const ProgressFn& progress = {}, MethodReport* report = nullptr);

}  // namespace nonobtuse
