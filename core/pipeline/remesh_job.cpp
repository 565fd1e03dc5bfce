#include "pipeline/remesh_job.h"

#include "geometry/aabb_tree.h"
#include "mesh/affine_transform.h"
#include "mesh/input_error.h"
#include "mesh/weld.h"
#include "parallel/parallel_for.h"
#include "pipeline/attribute_transfer.h"

#include <algorithm>
#include <chrono>

namespace nonobtuse {

namespace {

class Stopwatch {
 public:
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - last_)
        .count();
  }
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

QuantisationRefinement refine_quantisation(const MeshDocument& doc,
                                           const std::vector<TriangleMesh>& outputs,
                                           const MeshQuality& before, const QualityOptions& bounds,
                                           EncodedOutput& encoded, MeshQuality& output,
                                           const EncodeFn& encode,
                                           const std::vector<VertexAttributes>& attributes) {
  QuantisationRefinement r;
  if (!encoded.options.draco || !before.bound_met() || output.bound_met()) return r;
  // The angle bound is the product's promise: finer quantisation is tried
  // (the requested bits are a minimum) before the result is given up as is.
  const int asked = encoded.options.draco_position_bits;
  const size_t outside = output.triangles_outside_bound;
  WriteOptions write = encoded.options;
  while (write.draco_position_bits < 30 && !output.bound_met()) {
    write.draco_position_bits = std::min(30, write.draco_position_bits + 2);
    encoded = encode(doc, outputs, write, attributes);
    output = measure_quality(encoded.decoded, bounds);
  }
  r.raised_from = asked;
  r.warning = "Draco position quantisation raised from " + std::to_string(asked) + " to " +
              std::to_string(write.draco_position_bits) + " bits: at " + std::to_string(asked) +
              " bits " + std::to_string(outside) + " triangles left the angle bound" +
              (output.bound_met() ? "" : " (and some still do at 30 bits)");
  return r;
}

WriteResult write_mesh_keeping_bound(const MeshDocument& doc,
                                     const std::vector<TriangleMesh>& outputs,
                                     const QualityOptions& bounds, WriteOptions& write,
                                     QuantisationRefinement* refinement,
                                     const std::vector<VertexAttributes>& attributes) {
  EncodedOutput encoded = encode_output(doc, outputs, write, attributes);
  if (write.draco) {
    MeshQuality output = measure_quality(encoded.decoded, bounds);
    if (!output.bound_met()) {  // the usual case needs no measuring of the outputs
      TriangleMesh all;
      for (const TriangleMesh& mesh : outputs) append(all, mesh);
      const QuantisationRefinement r =
          refine_quantisation(doc, outputs, measure_quality(all, bounds), bounds, encoded, output,
                              encode_output, attributes);
      if (refinement) *refinement = r;
      write.draco_position_bits = encoded.options.draco_position_bits;
    }
  }
  WriteResult written;
  written.bytes = assemble_output(doc, encoded, write.report_json);
  written.warnings = std::move(encoded.warnings);
  written.decoded = std::move(encoded.decoded);
  written.max_position_shift = encoded.max_position_shift;
  return written;
}

namespace {

DistanceOptions distance_options(const JobOptions& options) {
  DistanceOptions d;
  d.max_automatic_samples = kReportSamplesPerSide;
  d.parallelism = options.parallelism;
  return d;
}

// Every unit into the space its viewers see it in (view_space.h), before anything measures it.
void place_in_view_space(MeshDocument& doc, RunReport& report) {
  report.units.resize(doc.units.size());
  for (size_t i = 0; i < doc.units.size(); ++i) {
    MeshUnit& unit = doc.units[i];
    UnitRun& run = report.units[i];
    const ViewSpace view = choose_view_space(unit.instances);
    run.space = view.space;
    run.instances = view.instances;
    if (!view.warning.empty()) report.warnings.push_back(unit.name + ": " + view.warning);
    if (view.space == UnitSpace::kOwn) continue;
    unit.mesh = transformed(unit.mesh, view.to_world);
    unit.to_world = view.to_world;
    report.warnings.push_back(unit.name +
                              ": drawn under a non-uniform scale or shear, remeshed in world "
                              "space (the bound holds as viewers see it)");
  }
}

// Repair first, for every unit: only what is left decides whether there is
// anything to remesh. Returns the repaired units (none without repair).
std::vector<TriangleMesh> repair_units(const MeshDocument& doc, const JobOptions& options,
                                       RunReport& report) {
  report.repair = options.repair;
  std::vector<TriangleMesh> repaired(options.repair ? doc.units.size() : 0);
  size_t faces_left = 0;
  for (size_t i = 0; i < doc.units.size(); ++i) {
    const MeshUnit& unit = doc.units[i];
    UnitRun& run = report.units[i];
    run.name = unit.name;
    run.input_faces = unit.mesh.triangles.size();
    if (!options.repair) continue;
    repaired[i] = repair_mesh(unit.mesh, &run.repairs);
    report.repairs += run.repairs;
    std::vector<std::string> said;
    append_warnings(run.repairs, said);
    for (const std::string& w : said) report.warnings.push_back(unit.name + ": " + w);
    faces_left += repaired[i].triangles.size();
  }
  if (options.repair && faces_left == 0 && doc.triangle_count() > 0) {
    throw InputError(InputErrorCode::kEmpty,
                     std::to_string(doc.triangle_count()) +
                         " triangles, all degenerate (repeated vertices or zero area): nothing "
                         "to remesh");
  }
  return repaired;
}

// How the writer stores a unit's positions (mesh_writer.cpp): glTF and STL
// as float32 in the unit's own space (through its node matrices when it is
// remeshed in world space); OBJ, PLY and OFF print every double exactly.
PositionStorage output_storage(MeshFormat format, const MeshUnit& unit) {
  const bool float32 =
      format == MeshFormat::kGlb || format == MeshFormat::kGltf || format == MeshFormat::kStl;
  return float32 ? PositionStorage::float32(unit.to_world) : PositionStorage::exact();
}

// Where each stage starts on the progress scale, in proportion to its share of a big job's time
// (a 2.2M-face upload: read 3 %, repair 5 %, remesh 66 %, attributes 10 %, storage measures 4 %,
// distance 11 %, write 1 %), so that no stage holds the bar still for long.
constexpr double kRepairFrom = 0.03, kRemeshFrom = 0.05, kRemeshTo = 0.72, kReportFrom = 0.82,
                 kDistanceFrom = 0.86, kWriteFrom = 0.97;

// Each unit on its own, with its share of a face target and of the progress
// scale [kRemeshFrom, kRemeshTo] (both by input faces).
std::vector<TriangleMesh> remesh_units(const MeshDocument& doc,
                                       const std::vector<TriangleMesh>& repaired,
                                       const JobOptions& options, const ProgressFn& progress,
                                       RunReport& report) {
  const double faces_total = std::max<double>(1, static_cast<double>(doc.triangle_count()));
  double faces_done = 0;
  std::vector<TriangleMesh> outputs;
  outputs.reserve(doc.units.size());
  for (size_t i = 0; i < doc.units.size(); ++i) {
    const MeshUnit& unit = doc.units[i];
    const TriangleMesh& mesh = repaired.empty() ? unit.mesh : repaired[i];
    RemeshOptions unit_options = options.remesh;
    if (options.remesh.target_faces > 0) {  // the face target is for the whole document
      unit_options.target_faces =
          std::max<uint64_t>(1, static_cast<uint64_t>(options.remesh.target_faces *
                                                      unit.mesh.triangles.size() / faces_total));
    }
    const double share = unit.mesh.triangles.size() / faces_total;
    ProgressFn unit_progress;
    if (progress) {
      unit_progress = [&, share](double f, std::string_view stage) {
        return progress(
            kRemeshFrom + (kRemeshTo - kRemeshFrom) * (faces_done / faces_total + f * share),
            stage);
      };
    }
    // By position, so repair's renumbering does not matter (a seam end it split is lost). On the
    // welded mesh: an OBJ keeps the file's vertices, and one that repeats them along a seam would
    // show each side as a boundary, where no two faces meet to differ.
    const std::vector<Segment> seams =
        unit.vertex_attributes.empty()
            ? std::vector<Segment>()
            : seam_segments(unit.vertex_attributes, weld_by_position(unit.mesh));
    unit_options.seams = seams;
    unit_options.parallelism = options.parallelism;
    UnitRun& run = report.units[i];
    run.seam_segments = seams.size();
    outputs.push_back(remesh(mesh, unit_options, unit_progress, &run.method,
                             output_storage(options.write.format, unit)));
    run.output_faces = outputs.back().triangles.size();
    for (const std::string& w : run.method.warnings)
      report.warnings.push_back(unit.name + ": " + w);
    faces_done += unit.mesh.triangles.size();
  }
  return outputs;
}

// Every unit's attributes carried onto its output; none at all (an empty list) when no unit has
// any, so that such documents encode exactly as before.
std::vector<VertexAttributes> transfer_units(const MeshDocument& doc,
                                             const std::vector<TriangleMesh>& outputs,
                                             Parallelism parallelism, RunReport& report) {
  const bool any = std::any_of(doc.units.begin(), doc.units.end(),
                               [](const MeshUnit& u) { return !u.vertex_attributes.empty(); });
  std::vector<VertexAttributes> carried;
  if (!any) return carried;
  carried.resize(doc.units.size());
  for (size_t i = 0; i < doc.units.size(); ++i) {
    AttributeTransferReport r;
    carried[i] = transfer_attributes(doc.units[i].mesh, doc.units[i].vertex_attributes, outputs[i],
                                     &r, parallelism);
    report.units[i].attribute_charts = r.input_charts;
    report.units[i].seam_straddling_faces = r.seam_straddling_faces;
    report.units[i].attribute_vertices = r.output_vertices;
  }
  return carried;
}

// The output as stored against the remesher's own: what float32 or Draco did
// to the angles and positions, with the bits raised where Draco broke the bound.
void measure_storage(const MeshDocument& doc, const std::vector<TriangleMesh>& outputs,
                     const std::vector<VertexAttributes>& attributes, const JobOptions& options,
                     EncodedOutput& encoded, RunReport& report) {
  const QualityOptions bounds = options.remesh.angles;
  TriangleMesh before_encoding;
  for (const TriangleMesh& mesh : outputs) append(before_encoding, mesh);
  // Only angles are compared before and after storing.
  const MeshQuality before = measure_angles(before_encoding, bounds, options.parallelism);
  report.output = measure_quality(encoded.decoded, bounds, options.parallelism);
  if (options.keep_bound_when_quantising) {
    const QuantisationRefinement refined = refine_quantisation(
        doc, outputs, before, bounds, encoded, report.output, options.encode, attributes);
    if (refined.raised_from > 0) report.warnings.push_back(refined.warning);
  }
  const WriteOptions& write = encoded.options;
  report.bound_met = report.output.bound_met();
  report.encoding.draco =
      write.draco && (write.format == MeshFormat::kGlb || write.format == MeshFormat::kGltf);
  report.encoding.position_bits = report.encoding.draco ? write.draco_position_bits : 0;
  report.encoding.min_angle_before_deg = before.min_angle_deg;
  report.encoding.max_angle_before_deg = before.max_angle_deg;
  report.encoding.obtuse_before = before.obtuse_triangles;
  report.encoding.below_min_before = before.triangles_below_min_angle;
  // Draco reorders and merges vertices: its shift is the surface distance it causes.
  report.encoding.max_position_shift =
      report.encoding.draco
          ? surface_distance(encoded.decoded, before_encoding, distance_options(options)).hausdorff
          : encoded.max_position_shift;
  if (before.bound_met() && !report.bound_met) {
    report.warnings.push_back(
        "storing positions (" +
        std::string(report.encoding.draco ? "Draco quantisation" : "float32") +
        ") moved angles outside the bound: " +
        std::to_string(report.output.triangles_outside_bound) + " triangles");
  }
}

}  // namespace

JobResult run_remesh_job(const std::function<MeshDocument()>& read, const JobOptions& options,
                         const ProgressFn& progress) {
  validate(options.remesh);
  JobResult result;
  RunReport& report = result.report;
  report.options = options.remesh;
  Stopwatch total, clock;

  MeshDocument doc = read();
  report.timings_ms.emplace_back("read", clock.lap_ms());
  report.warnings = doc.warnings;
  place_in_view_space(doc, report);

  if (progress && !progress(kRepairFrom, "repair")) throw Cancelled();
  const std::vector<TriangleMesh> repaired = repair_units(doc, options, report);
  report.timings_ms.emplace_back("repair", clock.lap_ms());

  // The input's side of the report, its quality and its tree for the distance, on a second
  // thread while the units are remeshed (one thread's work): on a 2.2M-face upload 0.8 s of a
  // 3.6 s report. On one thread it is done in the report's time, after the remeshing.
  TriangleMesh input;
  AabbTree input_tree;
  auto measure_input = [&](Parallelism parallelism) {
    input = doc.combined();
    report.input = measure_quality(input, options.remesh.angles, parallelism);
    if (options.measure_distance) input_tree = AabbTree(input);
  };
  const bool beside = options.parallelism.resolved() > 1;
  std::vector<TriangleMesh> outputs;
  if (beside) {
    parallel_chunks(2, 1, {.threads = 2}, [&](size_t chunk, size_t, size_t) {
      if (chunk == 0) {
        outputs = remesh_units(doc, repaired, options, progress, report);
      } else {
        measure_input({.threads = 1});
      }
    });
  } else {
    outputs = remesh_units(doc, repaired, options, progress, report);
  }
  report.timings_ms.emplace_back("remesh", clock.lap_ms());
  if (progress && !progress(kRemeshTo, "attributes")) throw Cancelled();
  const std::vector<VertexAttributes> attributes =
      transfer_units(doc, outputs, options.parallelism, report);
  if (!attributes.empty()) report.timings_ms.emplace_back("attributes", clock.lap_ms());
  if (progress && !progress(kReportFrom, "report")) throw Cancelled();

  if (!beside) measure_input(options.parallelism);
  double report_ms = clock.lap_ms();

  EncodedOutput encoded = options.encode(doc, outputs, options.write, attributes);
  double write_ms = clock.lap_ms();

  measure_storage(doc, outputs, attributes, options, encoded, report);
  if (progress && !progress(kDistanceFrom, "report")) throw Cancelled();
  if (options.measure_distance) {
    report.error = surface_distance(encoded.decoded, input, input_tree, distance_options(options));
  }
  for (const std::string& w : encoded.warnings) report.warnings.push_back(w);
  report_ms += clock.lap_ms();

  if (progress && !progress(kWriteFrom, "write")) throw Cancelled();
  std::string report_json;
  if (options.embed_report) {
    // The embedded copy cannot contain its own write time: it carries the time of the
    // encoding (the geometry is encoded before the report is known) and the total up to then.
    RunReport draft = report;
    draft.timings_ms.emplace_back("report", report_ms);
    draft.timings_ms.emplace_back("write", write_ms);
    draft.timings_ms.emplace_back("total", total.elapsed_ms());
    report_json = options.embed_report(draft);
  }
  result.bytes = assemble_output(doc, encoded, report_json);
  write_ms += clock.lap_ms();
  report.timings_ms.emplace_back("report", report_ms);
  report.timings_ms.emplace_back("write", write_ms);
  report.timings_ms.emplace_back("total", total.lap_ms());
  if (progress) progress(1.0, "done");
  return result;
}

}  // namespace nonobtuse
