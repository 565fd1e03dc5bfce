// nonobtuse: command-line front end of the core pipeline.
//
// Exit codes: 0 done, 1 internal error, 2 usage, 3 bad input, 4 angle bound
// not met with --strict.
#include "io/mesh_document.h"
#include "mesh/input_error.h"
#include "pipeline/remesh_job.h"
#include "report_json.h"

#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace nonobtuse {
namespace {

constexpr int kExitOk = 0, kExitInternal = 1, kExitUsage = 2, kExitBadInput = 3,
              kExitBoundNotMet = 4;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The flag of an option as core and the API name it (OptionError::field).
std::string flag_of(const std::string& field) {
  static const std::map<std::string, std::string> flags = {
      {"target_edge_length", "--target-edge"},  {"target_faces", "--target-faces"},
      {"min_angle_deg", "--min-angle"},         {"max_angle_deg", "--max-angle"},
      {"feature_angle_deg", "--feature-angle"}, {"time_budget_s", "--time-budget"}};
  const auto it = flags.find(field);
  return it != flags.end() ? it->second : field;
}

const char* kMainHelp = R"(nonobtuse - remeshing with bounded triangle angles (default [30°, 90°])

usage: nonobtuse <command> [options]

commands:
  remesh   remesh a mesh file and write the result (glb, gltf, obj, ply, off, stl)
  report   print the quality report of a mesh file as JSON
  help     show this help, or `nonobtuse help <command>`

Run `nonobtuse <command> --help` for a command's options.
)";

const char* kRemeshHelp = R"(usage: nonobtuse remesh INPUT -o OUTPUT [options]

Reads INPUT (.glb .gltf .drc .obj .ply .off .stl; glTF may use KHR_draco_mesh_compression),
remeshes every triangle primitive and writes OUTPUT in the format of its extension.

options:
  -o, --output FILE        output file (required); .glb .gltf .obj .ply .off .stl
  --method NAME            remeshing method: {methods} (default: local)
  --target-faces N         target face count for the whole file (default: keep the input's)
  --target-edge L          target edge length in mesh units (default: from the face count)
  --min-angle DEG          smallest allowed angle θmin (default: 30)
  --max-angle DEG          largest allowed angle θmax (default: 90)
  --feature-angle DEG      dihedral angle above which edges are kept as features; 180 = off (default: 60)
  --keep-size              post-process: change the input as little as needed to meet the bound
  --time-budget S          stop the method after S seconds (default: 0 = no limit)
  --draco                  compress glTF output with KHR_draco_mesh_compression
  --draco-bits N           Draco position quantisation bits, 1..30 (default: 16)
  --report FILE            write the JSON report to FILE ("-" for stdout)
  --no-distance            skip the Hausdorff/RMS measurement in the report
  --threads N              threads for the data-parallel stages; 0 = one per core (default: 0);
                           the output and the report's numbers are the same for any N
  --no-repair              refuse input that is not an oriented 2-manifold instead of repairing
                           it (duplicate/degenerate faces, bow-ties, fins, flipped faces)
  --strict                 exit with code 4 if any output angle is outside [θmin, θmax]
  -q, --quiet              no progress bar and no summary on stderr
  -h, --help               show this help

exit codes: 0 done, 1 internal error, 2 usage, 3 bad input, 4 bound not met (--strict)
)";

const char* kReportHelp = R"(usage: nonobtuse report MESH [options]

Prints the quality report of MESH as JSON on stdout: counts, topology, angle statistics
and histograms, valences, edge lengths; with --ref, the two-sided Hausdorff and RMS
distance to the reference surface.

options:
  --ref FILE               reference mesh for the distance measurement
  --min-angle DEG          θmin for triangles_below_min_angle (default: 30)
  --max-angle DEG          θmax for obtuse_triangles / the bound check (default: 90)
  -h, --help               show this help
)";

// The method list comes from the core, so the help cannot fall out of date.
std::string remesh_help() {
  std::string names;
  for (const std::string& m : method_names()) names += (names.empty() ? "" : ", ") + m;
  std::string help = kRemeshHelp;
  help.replace(help.find("{methods}"), 9, names);
  return help;
}

class Args {
 public:
  Args(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) items_.emplace_back(argv[i]);
  }
  bool done() const { return pos_ >= items_.size(); }
  std::string next() { return items_[pos_++]; }
  std::string value(const std::string& flag) {
    if (done()) throw UsageError(flag + " needs a value");
    return next();
  }

 private:
  std::vector<std::string> items_;
  size_t pos_ = 0;
};

double parse_double(const std::string& flag, const std::string& text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    throw UsageError(flag + ": '" + text + "' is not a number");
  }
  return v;
}

uint64_t parse_count(const std::string& flag, const std::string& text) {
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError(flag + ": '" + text + "' is not a non-negative integer");
  }
  return v;
}

void write_file(const std::string& path, const std::string& bytes) {
  if (path == "-") {
    std::cout << bytes;
    std::cout.flush();
    return;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("writing '" + path + "' failed");
}

// A one-line bar redrawn in place; only on a terminal, so logs stay clean.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  ~ProgressBar() { finish(); }
  bool update(double fraction, std::string_view stage) {
    if (!enabled_) return true;
    const int width = 30;
    const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% %-16.*s", filled, "##############################",
                 width - filled, "", static_cast<int>(fraction * 100),
                 static_cast<int>(stage.size()), stage.data());
    std::fflush(stderr);
    drawn_ = true;
    return true;
  }
  void finish() {
    if (drawn_) std::fputs("\r\033[K", stderr);
    drawn_ = false;
  }

 private:
  bool enabled_;
  bool drawn_ = false;
};

int run_remesh(Args& args) {
  std::string input, output, report_path;
  JobOptions job;
  job.parallelism.threads = 0;  // a command-line job has the machine to itself
  bool strict = false, quiet = false;
  std::optional<double> target_edge;
  std::optional<uint64_t> target_faces;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::cout << remesh_help();
      return kExitOk;
    } else if (a == "-o" || a == "--output") {
      output = args.value(a);
    } else if (a == "--method") {
      const std::string name = args.value(a);
      const auto method = parse_method(name);
      if (!method) throw UsageError("unknown method '" + name + "'");
      job.remesh.method = *method;
    } else if (a == "--target-faces") {
      target_faces = parse_count(a, args.value(a));
    } else if (a == "--target-edge") {
      target_edge = parse_double(a, args.value(a));
    } else if (a == "--min-angle") {
      job.remesh.angles.min_angle_deg = parse_double(a, args.value(a));
    } else if (a == "--max-angle") {
      job.remesh.angles.max_angle_deg = parse_double(a, args.value(a));
    } else if (a == "--feature-angle") {
      job.remesh.feature_angle_deg = parse_double(a, args.value(a));
    } else if (a == "--keep-size") {
      job.remesh.keep_size = true;
    } else if (a == "--time-budget") {
      job.remesh.time_budget_s = parse_double(a, args.value(a));
    } else if (a == "--draco") {
      job.write.draco = true;
    } else if (a == "--draco-bits") {
      job.write.draco_position_bits = static_cast<int>(parse_count(a, args.value(a)));
    } else if (a == "--report") {
      report_path = args.value(a);
    } else if (a == "--no-distance") {
      job.measure_distance = false;
    } else if (a == "--threads") {
      const uint64_t n = parse_count(a, args.value(a));
      if (n > 1024) throw UsageError("--threads must be in 0..1024");
      job.parallelism.threads = static_cast<unsigned>(n);
    } else if (a == "--no-repair") {
      job.repair = false;
    } else if (a == "--strict") {
      strict = true;
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-' && a != "-") {
      throw UsageError("unknown option '" + a + "'");
    } else if (input.empty()) {
      input = a;
    } else {
      throw UsageError("unexpected argument '" + a + "'");
    }
  }
  if (input.empty()) throw UsageError("remesh needs an INPUT file");
  if (output.empty()) throw UsageError("remesh needs -o OUTPUT");
  if (target_edge && target_faces)
    throw UsageError("give --target-faces or --target-edge, not both");
  if (target_edge) {
    if (*target_edge <= 0) throw UsageError("--target-edge must be > 0");
    job.remesh.target_edge_length = *target_edge;
  }
  if (target_faces) {
    if (*target_faces == 0) throw UsageError("--target-faces must be > 0");
    job.remesh.target_faces = *target_faces;
  }
  if (job.write.draco_position_bits < 1 || job.write.draco_position_bits > 30) {
    throw UsageError("--draco-bits must be in 1..30");
  }
  job.write.format = format_from_path(output);
  if (job.write.format == MeshFormat::kUnknown || job.write.format == MeshFormat::kDraco) {
    throw UsageError("cannot tell the output format from '" + output +
                     "' (use .glb, .gltf, .obj, .ply, .off or .stl)");
  }
  try {
    validate(job.remesh);
  } catch (const OptionError& e) {
    throw UsageError(flag_of(e.field()) + ": " + e.reason());
  }

  ProgressBar bar(!quiet);
  JobResult result =
      run_remesh_job([&] { return read_mesh_file(input); }, job,
                     [&](double f, std::string_view stage) { return bar.update(f, stage); });
  bar.finish();
  write_file(output, result.bytes);
  const RunReport& r = result.report;
  if (!report_path.empty()) write_file(report_path, to_json(r).dump(2) + "\n");
  if (!quiet) {
    for (const std::string& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::fprintf(
        stderr,
        "%s: %zu -> %zu faces, angles [%.3f°, %.3f°], %zu obtuse, %zu below %.0f°, bound %s\n",
        output.c_str(), r.input.faces, r.output.faces, r.output.min_angle_deg,
        r.output.max_angle_deg, r.output.obtuse_triangles, r.output.triangles_below_min_angle,
        r.options.angles.min_angle_deg, r.bound_met ? "met" : "NOT met");
  }
  if (strict && !r.bound_met) {
    std::fprintf(stderr, "nonobtuse: %zu triangles are outside [%g°, %g°] (--strict)\n",
                 r.output.triangles_outside_bound, r.options.angles.min_angle_deg,
                 r.options.angles.max_angle_deg);
    return kExitBoundNotMet;
  }
  return kExitOk;
}

int run_report(Args& args) {
  std::string mesh, ref;
  QualityOptions bounds;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::cout << kReportHelp;
      return kExitOk;
    } else if (a == "--ref") {
      ref = args.value(a);
    } else if (a == "--min-angle") {
      bounds.min_angle_deg = parse_double(a, args.value(a));
    } else if (a == "--max-angle") {
      bounds.max_angle_deg = parse_double(a, args.value(a));
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else if (mesh.empty()) {
      mesh = a;
    } else {
      throw UsageError("unexpected argument '" + a + "'");
    }
  }
  if (mesh.empty()) throw UsageError("report needs a MESH file");
  try {
    validate(bounds);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const MeshDocument doc = read_mesh_file(mesh);
  const TriangleMesh combined = doc.combined();
  nlohmann::ordered_json j =
      mesh_report_json(mesh, measure_quality(combined, bounds), nullptr, doc.warnings);
  if (!ref.empty()) {
    const TriangleMesh reference = read_mesh_file(ref).combined();
    DistanceOptions options;
    options.parallelism.threads = 0;
    const SurfaceDistance d = surface_distance(combined, reference, options);
    j["reference"] = ref;
    const nlohmann::ordered_json distance = to_json(d);  // named: items() would outlive a temporary
    for (auto& [k, v] : distance.items()) j[k] = v;
  }
  std::cout << j.dump(2) << "\n";
  return kExitOk;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kMainHelp;
    return kExitUsage;
  }
  const std::string command = argv[1];
  Args args(argc, argv, 2);
  try {
    if (command == "remesh") return run_remesh(args);
    if (command == "report") return run_report(args);
    if (command == "help" || command == "-h" || command == "--help") {
      const std::string topic = argc > 2 ? argv[2] : "";
      std::cout << (topic == "remesh"   ? remesh_help()
                    : topic == "report" ? kReportHelp
                                        : kMainHelp);
      return kExitOk;
    }
    if (command == "--version") {
      std::cout << "nonobtuse 0.1.0\n";
      return kExitOk;
    }
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    std::cerr << "nonobtuse: " << e.what() << "\n(see `nonobtuse "
              << (command == "remesh" || command == "report" ? command + " --help"
                                                             : std::string("--help"))
              << "`)\n";
    return kExitUsage;
  } catch (const InputError& e) {
    std::cerr << "nonobtuse: bad input [" << to_string(e.code()) << "]: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "nonobtuse: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace
}  // namespace nonobtuse

int main(int argc, char** argv) {
  return nonobtuse::run(argc, argv);
}
