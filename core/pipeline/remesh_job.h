// One remeshing run from bytes to bytes: read, remesh every unit, measure,
// write. The CLI and the server both call this, so their reports agree.
#pragma once

#include "io/mesh_document.h"
#include "io/mesh_writer.h"
#include "mesh/repair.h"
#include "pipeline/view_space.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/remesh.h"

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nonobtuse {

struct EncodingEffect {
  bool draco = false;
  int position_bits = 0;  // Draco position quantisation (0 without Draco)
  double min_angle_before_deg = 0, max_angle_before_deg = 0;  // remesher's double-precision result
  size_t obtuse_before = 0, below_min_before = 0;
  double max_position_shift = 0;  // largest vertex move caused by float32/Draco storage
};

// One unit (a glTF primitive, or the whole mesh of a simple format) as remeshed.
struct UnitRun {
  std::string name;
  size_t input_faces = 0, output_faces = 0;  // output as remeshed, before storage
  UnitSpace space = UnitSpace::kOwn;         // where it was remeshed (pipeline/view_space.h)
  size_t instances = 0;                      // scene nodes that draw it (glTF)
  RepairReport repairs;                      // what repair changed before remeshing
  MethodReport method;                       // the method's own report for this unit
  size_t attribute_charts = 0;               // input charts of the carried attributes (0: none)
  size_t seam_segments = 0;                  // input edges where the attributes jump
  size_t seam_straddling_faces = 0;          // output faces across a seam: one chart's values
  size_t attribute_vertices = 0;             // output vertices, split along the seams
};

struct RunReport {
  MeshQuality input;
  MeshQuality output;                    // measured on the geometry as written (after encoding)
  std::optional<SurfaceDistance> error;  // output vs input
  RemeshOptions options;
  bool bound_met = false;  // every output angle inside [θmin, θmax]
  EncodingEffect encoding;
  std::vector<std::pair<std::string, double>> timings_ms;  // read, remesh, report, write, total
  std::vector<std::string> warnings;
  bool repair = true;          // whether the units were repaired before remeshing
  RepairReport repairs;        // summed over the units
  std::vector<UnitRun> units;  // in document order
};

struct QuantisationRefinement {
  int raised_from = 0;  // the requested bits when they were raised, else 0
  std::string warning;  // what was done, for the report
};

// Encodes the outputs for one WriteOptions: encode_output, or a wrapper of it
// in a test that counts encodes.
using EncodeFn =
    std::function<EncodedOutput(const MeshDocument&, const std::vector<TriangleMesh>&,
                                const WriteOptions&, const std::vector<VertexAttributes>&)>;

// With Draco in `encoded.options`: when `encoded` (of `outputs`, whose decoded
// mesh measures `output`) breaks `bounds` although `before` (the outputs as
// remeshed) met them, encodes again with the position bits raised 2 at a time
// (up to 30) until the decoded mesh meets them. Each bit depth is encoded
// once; `encoded` and `output` end as the last try.
// `attributes` are the outputs' carried attributes (empty: none), passed on to `encode`.
QuantisationRefinement refine_quantisation(const MeshDocument& doc,
                                           const std::vector<TriangleMesh>& outputs,
                                           const MeshQuality& before, const QualityOptions& bounds,
                                           EncodedOutput& encoded, MeshQuality& output,
                                           const EncodeFn& encode = encode_output,
                                           const std::vector<VertexAttributes>& attributes = {});

// write_mesh, then refine_quantisation against `bounds` with the outputs' own
// quality as `before` (for re-encoding a stored result in another form). The
// file is assembled once, around the last encoding, with write.report_json;
// `write.draco_position_bits` ends as the bits used.
WriteResult write_mesh_keeping_bound(const MeshDocument& doc,
                                     const std::vector<TriangleMesh>& outputs,
                                     const QualityOptions& bounds, WriteOptions& write,
                                     QuantisationRefinement* refinement = nullptr,
                                     const std::vector<VertexAttributes>& attributes = {});

// The report's distance samples each side at every vertex and about this many points in all,
// spread over the area, then again where the distance is largest (DistanceOptions' capped
// density), instead of ~6 points per face (at least 100k) and every edge midpoint: against 3M
// samples a side on local's output of the six shared meshes the Hausdorff distance is the same
// (an input vertex holds it there), the output's one-sided maximum as close or closer (refined),
// the RMS within 2 % (the dense default: 0.4-4.8 % high), at a third of the cost (issue 19: the
// report was 30-45 % of a local job).
constexpr size_t kReportSamplesPerSide = 15000;

struct JobOptions {
  RemeshOptions remesh;
  WriteOptions write;
  bool measure_distance = true;
  // Threads for the job's data-parallel stages (the methods' parallel sweeps and searches, the
  // attribute transfer, the report's distance); the output and the report's numbers are the
  // same for any count.
  Parallelism parallelism = {};
  // Make each unit an oriented 2-manifold before remeshing (repair_mesh):
  // default on. Off, input the methods cannot take is refused (InputError).
  bool repair = true;
  // Draco output: raise the position bits (2 at a time, up to 30) while the
  // quantised mesh breaks an angle bound the remesher met; default on.
  bool keep_bound_when_quantising = true;
  // Serialises the report for embedding into the glTF asset extras (empty: not embedded).
  // The report goes into the container assembled around the encoded geometry: embedding it
  // encodes nothing again.
  std::function<std::string(const RunReport&)> embed_report;
  // Encodes the outputs, once and then once per raised Draco bit depth.
  EncodeFn encode = encode_output;
};

struct JobResult {
  std::string bytes;
  RunReport report;
};

// `read` produces the input document (and may throw InputError). Throws
// Cancelled when `progress` returns false, std::invalid_argument for bad options.
JobResult run_remesh_job(const std::function<MeshDocument()>& read, const JobOptions& options,
                         const ProgressFn& progress = {});

}  // namespace nonobtuse
