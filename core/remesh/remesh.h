// The remeshing entry point: options common to every method and the dispatch
// to one of them. Methods work on one unit (one glTF primitive) at a time.
#pragma once

#include "mesh/position_storage.h"
#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/guaranteed_remeshing.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/local_remeshing.h"
#include "remesh/stage.h"

#include <cstdint>
#include <optional>
#include <span>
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
  // Input edges where its attributes jump (mesh/vertex_attributes.h's seam_segments), kept as
  // feature curves by isotropic and local so that no output face straddles a seam. Not an API
  // option: the job fills it per unit; the caller keeps the segments alive during remesh().
  std::span<const Segment> seams = {};
  // Threads for the method's data-parallel parts; the output is the same for any count. Not an
  // API option: the job passes its own.
  Parallelism parallelism = {};
};

// An option out of range, before any work: field() names it as the API does
// ("min_angle_deg"), reason() says what is allowed, so the CLI can name its
// flag and the server its field. what() is "field: reason".
class OptionError : public std::invalid_argument {
 public:
  OptionError(std::string field, std::string reason);
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_, reason_;
};

// The angle bounds a method can promise, degrees, inclusive: θmin in
// [min_lo, min_hi], θmax in [max_lo, max_hi], and θmin < θmax where
// `ordered`. `why` says where the limits come from, in one sentence.
struct SupportedBounds {
  double min_lo = 0, min_hi = 60;
  double max_lo = 60, max_hi = 180;
  bool ordered = false;
  const char* why = "";
};

// none and isotropic: the bound is only measured, anything valid for the
// report; local: θmin < θmax; guaranteed: θmin <= 35°, θmax >= 90° (its
// output stays at or below 90° whatever θmax allows).
SupportedBounds supported_bounds(RemeshMethod method);

// Throws OptionError naming the first option out of range, the angle bounds
// checked against the method's supported_bounds.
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
// budget counts from the call. `storage`: how the output's positions will be
// stored, which the local method meets the bound after (LocalOptions).
// \pre the mesh passed core/io validation (finite, indices in range).
TriangleMesh remesh(const TriangleMesh& input, const RemeshOptions& options,
                    const ProgressFn& progress = {}, MethodReport* report = nullptr,
                    const PositionStorage& storage = PositionStorage::float32());

}  // namespace nonobtuse
