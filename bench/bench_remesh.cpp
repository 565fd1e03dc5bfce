// Our remeshing methods side by side with CGAL 5.5's
// Polygon_mesh_processing::isotropic_remeshing on the shared meshes, with the
// protocol of ../shared/PEERS.md: target edge length L = sqrt(4A / (sqrt(3) F))
// from the input's area A and triangle count F (F = 50,000 above 100k
// triangles), CGAL with 5 iterations and its other options at their defaults,
// and the remeshing call alone timed on both sides (std::chrono::steady_clock).
// Every output, CGAL's included, is converted to our TriangleMesh and measured
// by the same code: core/quality measure_quality and surface_distance (to the
// input). Prints one Markdown table per mesh and a summary.
//
// --scaling: time per output face (and peak RSS, each run in a fresh child
// process) of each method from ~10k to ~1M output faces on one shared mesh.
//
// Built only with -DNONOBTUSE_BUILD_CGAL_BENCH=ON (make bench); CGAL is linked
// by this program alone.
#include "geometry/aabb_tree.h"
#include "io/mesh_document.h"
#include "io/mesh_writer.h"
#include "mesh/normals.h"
#include "mesh/repair.h"
#include "pipeline/remesh_job.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/local_remeshing.h"
#include "remesh/remesh.h"

#include "open_inputs.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#ifndef NONOBTUSE_SHARED_MESHES
#define NONOBTUSE_SHARED_MESHES "../shared/meshes"
#endif

namespace {

namespace fs = std::filesystem;
namespace PMP = CGAL::Polygon_mesh_processing;
using Clock = std::chrono::steady_clock;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using nonobtuse::MeshQuality;
using nonobtuse::SurfaceDistance;
using nonobtuse::TriangleMesh;

constexpr const char* kCgal = "CGAL";
// Not a remesher: the pipeline's repair stage alone (mesh/repair.h), timed
// on the input, so that its cost reads beside the methods' (issue 15: at most
// 10 % of local's time).
constexpr const char* kRepair = "repair";
constexpr int kCgalIterations = 5;

// --- small helpers

std::string fmt(double value, int precision) {
  if (!std::isfinite(value)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, value);
  return buf;
}

std::string fmt_g(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", value);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Process CPU time, seconds: a cross-check of the wall-clock time on a busy
// machine (all of the timed code is single-threaded).
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Wall clock (steady_clock) and CPU time of one timed section.
struct Stopwatch {
  Clock::time_point wall0 = Clock::now();
  double cpu0 = cpu_now();
  double wall() const { return std::chrono::duration<double>(Clock::now() - wall0).count(); }
  double cpu() const { return cpu_now() - cpu0; }
};

// "VmHWM" / "VmRSS" of /proc/self/status, KiB; 0 if unavailable.
long proc_status_kib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) return std::atol(line.c_str() + prefix.size());
  }
  return 0;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// A Markdown table whose columns are padded to a common width (readable raw).
class Table {
 public:
  // align: one 'l' or 'r' per column.
  Table(std::vector<std::string> header, std::string align)
      : header_(std::move(header)), align_(std::move(align)) {}
  void add(std::vector<std::string> row) {
    row.resize(header_.size());
    rows_.push_back(std::move(row));
  }
  void print(std::ostream& os) const {
    std::vector<size_t> width(header_.size(), 3);
    auto chars = [](const std::string& s) {  // UTF-8 code points, for "°", "×", "—", "µ"
      return static_cast<size_t>(
          std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
    };
    for (size_t c = 0; c < header_.size(); ++c) {
      width[c] = std::max(width[c], chars(header_[c]));
      for (const auto& r : rows_) width[c] = std::max(width[c], chars(r[c]));
    }
    auto line = [&](const std::vector<std::string>& cells) {
      os << '|';
      for (size_t c = 0; c < cells.size(); ++c) {
        const std::string pad(width[c] - chars(cells[c]), ' ');
        os << ' ' << (align_[c] == 'r' ? pad + cells[c] : cells[c] + pad) << " |";
      }
      os << '\n';
    };
    line(header_);
    os << '|';
    for (size_t c = 0; c < header_.size(); ++c) {
      os << (align_[c] == 'r' ? std::string(width[c] + 1, '-') + ":"
                              : std::string(width[c] + 2, '-'))
         << '|';
    }
    os << '\n';
    for (const auto& r : rows_) line(r);
  }

 private:
  std::vector<std::string> header_;
  std::string align_;
  std::vector<std::vector<std::string>> rows_;
};

// --- the protocol

// PEERS.md: L = sqrt(4A / (sqrt(3) F)), F = 50,000 for inputs over 100k triangles.
uint64_t protocol_faces(uint64_t input_faces) {
  return input_faces > 100'000 ? 50'000 : input_faces;
}

double edge_length_for(double area, uint64_t faces) {
  if (faces == 0 || !(area > 0)) return 0;
  return std::sqrt(4 * area / (std::sqrt(3.0) * static_cast<double>(faces)));
}

// What PEERS.md publishes for "CGAL 5.5 isotropic_remeshing, 5 it." per mesh.
struct PeerCgal {
  double L = 0;
  double faces = 0, obtuse = 0, hausdorff_pct = 0, seconds = 0;
};

std::map<std::string, PeerCgal> read_peers(const fs::path& path) {
  std::map<std::string, PeerCgal> out;
  std::ifstream in(path);
  std::string line, mesh;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      mesh = trim(line.substr(3, line.find(" (") - 3));
      const size_t eq = line.find("L = ");
      if (eq != std::string::npos) out[mesh].L = std::atof(line.c_str() + eq + 4);
    } else if (!mesh.empty() && line.rfind("| CGAL 5.5 isotropic_remeshing, 5 it.", 0) == 0) {
      std::vector<std::string> cells;
      std::string cell;
      std::istringstream row(line);
      while (std::getline(row, cell, '|')) cells.push_back(trim(cell));
      // "", peer, faces, min, max, obtuse, Hausdorff %, RMS %, remesh s
      if (cells.size() >= 9) {
        PeerCgal& p = out[mesh];
        p.faces = std::atof(cells[2].c_str());
        p.obtuse = std::atof(cells[5].c_str());
        p.hausdorff_pct = std::atof(cells[6].c_str());
        p.seconds = std::atof(cells[8].c_str());
      }
    }
  }
  return out;
}

// --- CGAL side

// Our mesh as a CGAL Surface_mesh, unreferenced vertices dropped (the others in
// their original order). Faces CGAL refuses (non-manifold) are counted.
SurfaceMesh to_surface_mesh(const TriangleMesh& m, size_t* refused) {
  std::vector<char> used(m.positions.size(), 0);
  for (const auto& t : m.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  SurfaceMesh sm;
  sm.reserve(static_cast<SurfaceMesh::size_type>(m.positions.size()),
             static_cast<SurfaceMesh::size_type>(3 * m.triangles.size() / 2),
             static_cast<SurfaceMesh::size_type>(m.triangles.size()));
  std::vector<SurfaceMesh::Vertex_index> map(m.positions.size(), SurfaceMesh::null_vertex());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    if (!used[i]) continue;
    const auto& p = m.positions[i];
    map[i] = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
  }
  size_t bad = 0;
  for (const auto& t : m.triangles) {
    if (sm.add_face(map[t[0]], map[t[1]], map[t[2]]) == SurfaceMesh::null_face()) ++bad;
  }
  if (refused) *refused = bad;
  return sm;
}

TriangleMesh from_surface_mesh(const SurfaceMesh& sm) {
  TriangleMesh out;
  std::vector<uint32_t> index(sm.num_vertices(), std::numeric_limits<uint32_t>::max());
  out.positions.reserve(sm.number_of_vertices());
  for (auto v : sm.vertices()) {
    index[v.idx()] = static_cast<uint32_t>(out.positions.size());
    const auto& p = sm.point(v);
    out.positions.emplace_back(p.x(), p.y(), p.z());
  }
  out.triangles.reserve(sm.number_of_faces());
  for (auto f : sm.faces()) {
    nonobtuse::Triangle t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[k] = index[v.idx()];
      ++k;
    }
    if (k != 3) throw std::runtime_error("CGAL output has a face that is not a triangle");
    out.triangles.push_back(t);
  }
  return out;
}

// One remeshing, timed: CGAL or one of our methods (by name). Throws on failure.
struct Run {
  TriangleMesh output;
  double seconds = 0, cpu_seconds = 0;
  std::vector<std::string> warnings;
  size_t forced_below_min = 0;  // local's faces below θmin at input-forced boundary corners
};

// One of our methods with its angle bound: "local", "local@40" (θmin 40°) or "local@30-80"
// (θmin 30°, θmax 80°), the rows of --min-angles.
struct MethodSpec {
  std::string method;
  nonobtuse::AngleBounds angles = {};
  unsigned threads = 1;
};

// NAME[/THREADS][@MIN[-MAX]], e.g. guaranteed/2 or local@40.
MethodSpec parse_spec(const std::string& name) {
  MethodSpec spec;
  const size_t at = name.find('@');
  spec.method = name.substr(0, at);
  const size_t slash = spec.method.find('/');
  if (slash != std::string::npos) {
    spec.threads = static_cast<unsigned>(std::stoul(spec.method.substr(slash + 1)));
    spec.method.resize(slash);
  }
  if (at == std::string::npos) return spec;
  const std::string bound = name.substr(at + 1);
  const size_t dash = bound.find('-');
  spec.angles.min_angle_deg = std::stod(bound.substr(0, dash));
  if (dash != std::string::npos) spec.angles.max_angle_deg = std::stod(bound.substr(dash + 1));
  return spec;
}

Run run_once(const std::string& method, const TriangleMesh& input, double L) {
  Run run;
  if (method == kRepair) {
    const Stopwatch watch;
    nonobtuse::RepairReport report;
    run.output = nonobtuse::repair_mesh(input, &report);
    run.seconds = watch.wall();
    run.cpu_seconds = watch.cpu();
    if (report.changed()) {
      std::ostringstream what;
      what << report;
      run.warnings.push_back(what.str());
    }
    return run;
  }
  if (method == kCgal) {
    size_t refused = 0;
    SurfaceMesh sm = to_surface_mesh(input, &refused);
    if (refused) {
      run.warnings.push_back("CGAL refused " + std::to_string(refused) + " non-manifold faces");
    }
    const Stopwatch watch;
    PMP::isotropic_remeshing(faces(sm), L, sm,
                             CGAL::parameters::number_of_iterations(kCgalIterations));
    run.seconds = watch.wall();
    run.cpu_seconds = watch.cpu();
    run.output = from_surface_mesh(sm);
    return run;
  }
  const MethodSpec spec = parse_spec(method);
  const auto m = nonobtuse::parse_method(spec.method);
  if (!m) throw std::invalid_argument("unknown method " + method);
  nonobtuse::RemeshOptions options;
  options.method = *m;
  options.target_edge_length = L;
  options.angles = spec.angles;
  options.parallelism.threads = spec.threads;
  nonobtuse::MethodReport report;
  const Stopwatch watch;
  run.output = nonobtuse::remesh(input, options, {}, &report);
  run.seconds = watch.wall();
  run.cpu_seconds = watch.cpu();
  run.warnings = std::move(report.warnings);
  if (const auto* local = std::get_if<nonobtuse::LocalReport>(&report.details)) {
    run.forced_below_min = local->forced_below_min;
  }
  return run;
}

// Median time of `repeat` runs; output, quality and distance of the last one.
struct Row {
  std::string name;
  bool ok = false;
  std::string error;
  double seconds = std::numeric_limits<double>::quiet_NaN();  // wall clock, median
  double cpu_seconds = std::numeric_limits<double>::quiet_NaN();
  MeshQuality quality;
  std::optional<SurfaceDistance> distance;
  size_t forced_below_min = 0;  // Run's
};

Row measure(const std::string& method, const TriangleMesh& input,
            const nonobtuse::AabbTree& input_tree, double L, int repeat) {
  Row row;
  row.name = method;
  try {
    std::vector<double> times, cpu_times;
    Run run;
    for (int r = 0; r < repeat; ++r) {
      run = run_once(method, input, L);
      times.push_back(run.seconds);
      cpu_times.push_back(run.cpu_seconds);
    }
    for (const auto& w : run.warnings) std::cerr << "  " << method << ": warning: " << w << '\n';
    row.seconds = median(times);
    row.cpu_seconds = median(cpu_times);
    row.quality = nonobtuse::measure_quality(run.output, parse_spec(method).angles);
    row.forced_below_min = run.forced_below_min;
    if (!run.output.empty()) {
      row.distance = nonobtuse::surface_distance(run.output, input, input_tree);
    }
    row.ok = true;
  } catch (const std::exception& e) {
    row.error = e.what();
    std::cerr << "  " << method << ": error: " << e.what() << '\n';
  }
  return row;
}

// --- the per-mesh tables

struct Options {
  fs::path dir = NONOBTUSE_SHARED_MESHES;
  fs::path peers;  // default: dir/../PEERS.md
  std::vector<std::string> meshes;
  std::vector<std::string> methods;  // empty = CGAL and all of ours
  std::vector<double> scales{1.0};
  int repeat = 1;
  bool scaling = false;
  std::string scaling_mesh = "spot";
  std::vector<uint64_t> scaling_faces{10'000, 20'000, 50'000, 100'000, 200'000, 500'000, 1'000'000};
  bool big = false;
  bool jobs = false;  // --jobs: the whole job per mesh, method and thread count, beside CGAL
  fs::path big_dir = fs::temp_directory_path() / "nonobtuse-big-inputs";  // --big's inputs
  bool open = false;
  fs::path open_dir = fs::temp_directory_path() / "nonobtuse-open-inputs";  // --open's inputs
};

std::vector<std::string> methods_to_run(const Options& o) {
  std::vector<std::string> all{kCgal};
  for (const auto& name : nonobtuse::method_names()) {
    if (name != "none") all.push_back(name);
  }
  if (o.methods.empty()) return all;
  all.push_back(kRepair);  // only when asked for
  std::vector<std::string> out;
  for (const auto& m : o.methods) {
    if (std::find(all.begin(), all.end(), parse_spec(m).method) != all.end()) {
      out.push_back(m);
    } else {
      std::cerr << "bench_remesh: no method '" << m << "' (have:";
      for (const auto& a : all) std::cerr << ' ' << a;
      std::cerr << "); skipped\n";
    }
  }
  return out;
}

struct MeshResult {
  std::string mesh;
  double L = 0;
  std::vector<Row> rows;  // rows[0] is the input
  const Row* find(const std::string& name) const {
    for (const auto& r : rows) {
      if (r.name == name && r.ok) return &r;
    }
    return nullptr;
  }
};

void print_mesh_table(const MeshResult& mr, std::ostream& os) {
  const Row* cgal = mr.find(kCgal);
  Table t({"", "time s", "× CGAL", "faces", "min °", "max °", "obtuse", "% < θmin", "Hausdorff %",
           "RMS %", "cpu s", "cpu × CGAL"},
          "lrrrrrrrrrrr");
  for (const auto& r : mr.rows) {
    if (!r.ok) {
      t.add({r.name, "error: " + r.error});
      continue;
    }
    const auto& q = r.quality;
    const double below = q.faces ? 100.0 * q.triangles_below_min_angle / q.faces : 0;
    const bool timed = std::isfinite(r.seconds);
    t.add({r.name, timed ? fmt(r.seconds, 3) : "",
           timed && cgal ? fmt(r.seconds / cgal->seconds, 2) + "×" : "", std::to_string(q.faces),
           fmt(q.min_angle_deg, 2), fmt(q.max_angle_deg, 2), std::to_string(q.obtuse_triangles),
           fmt(below, 2), r.distance ? fmt(r.distance->hausdorff_percent_bbox, 3) : "",
           r.distance ? fmt(r.distance->rms_percent_bbox, 4) : "",
           timed ? fmt(r.cpu_seconds, 3) : "",
           timed && cgal ? fmt(r.cpu_seconds / cgal->cpu_seconds, 2) + "×" : ""});
  }
  t.print(os);
}

MeshResult bench_mesh(const fs::path& path, double scale, const std::vector<std::string>& methods,
                      const Options& o, const std::map<std::string, PeerCgal>& peers) {
  MeshResult mr;
  mr.mesh = path.stem().string();
  const TriangleMesh input = nonobtuse::read_mesh_file(path.string()).combined();
  Row in;
  in.name = "input";
  in.ok = true;
  in.quality = nonobtuse::measure_quality(input);
  const uint64_t F = protocol_faces(input.triangles.size());
  mr.L = scale * edge_length_for(in.quality.area, F);
  mr.rows.push_back(in);

  std::cout << "\n## " << mr.mesh << " (L = " << fmt_g(mr.L);
  if (scale != 1) std::cout << " = " << fmt_g(scale) << " × protocol L";
  std::cout << "; A = " << fmt_g(in.quality.area) << ", F = " << F << ")\n\n";
  std::cerr << "bench_remesh: " << mr.mesh << ", L = " << fmt_g(mr.L) << '\n';

  const nonobtuse::AabbTree tree(input);
  for (const auto& m : methods) {
    std::cerr << "  running " << m << " ..." << std::endl;
    mr.rows.push_back(measure(m, input, tree, mr.L, o.repeat));
  }
  print_mesh_table(mr, std::cout);
  if (const auto it = peers.find(mr.mesh); it != peers.end() && scale == 1) {
    const PeerCgal& p = it->second;
    std::cout << "\nPEERS.md, CGAL 5.5 (5 it.) at L = " << fmt_g(p.L) << ": " << fmt(p.faces, 0)
              << " faces, " << fmt(p.obtuse, 0) << " obtuse, Hausdorff " << fmt(p.hausdorff_pct, 3)
              << " %, " << fmt(p.seconds, 2) << " s\n";
  }
  std::cout.flush();
  return mr;
}

// The --min-angles rows against local at [30°, 90°] and CGAL, with issue 21's targets.
void print_min_angle_summary(const std::vector<MeshResult>& results) {
  std::ostringstream out;
  for (const MeshResult& mr : results) {
    const Row* base = mr.find("local");
    const Row* cgal = mr.find(kCgal);
    for (const Row& r : mr.rows) {
      if (!r.ok || r.name.rfind("local@", 0) != 0 || !base || base->quality.faces == 0) continue;
      const auto& q = r.quality;
      // Faces below θmin at boundary corners the input forces are allowed (issue 15), as in
      // the report.
      const bool met = q.obtuse_triangles == 0 && q.triangles_below_min_angle <= r.forced_below_min;
      out << "  " << mr.mesh << " " << r.name << ": bound " << (met ? "met" : "MISSED") << " (min "
          << fmt(q.min_angle_deg, 2) << "°, " << q.obtuse_triangles << " obtuse"
          << (r.forced_below_min > 0 ? ", " + std::to_string(r.forced_below_min) + " forced" : "")
          << "), faces " << fmt(static_cast<double>(q.faces) / base->quality.faces, 2) << "×, time "
          << fmt(r.seconds / base->seconds, 2) << "×";
      if (cgal && cgal->distance && r.distance && cgal->distance->hausdorff > 0)
        out << ", Hausdorff " << fmt(r.distance->hausdorff / cgal->distance->hausdorff, 2)
            << "× CGAL";
      out << "\n";
    }
  }
  if (out.str().empty()) return;
  std::cout << "\nθmin rows against local at 30° (issue 21 targets: bound met, faces ≤ 1.5×, time "
               "≤ 2×, Hausdorff ≤ 1.25× CGAL):\n"
            << out.str();
}

void print_summary(const std::vector<MeshResult>& results, const std::vector<std::string>& methods,
                   const std::map<std::string, PeerCgal>& peers, double scale) {
  std::vector<std::string> ours;
  for (const auto& m : methods) {
    if (m != kCgal) ours.push_back(m);
  }
  const bool with_cgal = std::find(methods.begin(), methods.end(), kCgal) != methods.end();
  std::vector<std::string> header{"mesh", "L"};
  std::string align = "lr";
  if (with_cgal) {
    header.insert(header.end(), {"CGAL s", "CGAL faces", "CGAL obtuse", "CGAL Hausdorff %"});
    align += "rrrr";
  }
  for (const auto& m : ours) {
    header.insert(header.end(),
                  {m + " s", "× CGAL", "obtuse", "% < 30°", "Hausdorff %", "H × CGAL"});
    align += "rrrrrr";
  }
  Table t(header, align);
  // Per method: time ratios and Hausdorff ratios over the meshes, and total obtuse.
  std::map<std::string, std::vector<double>> time_ratio, haus_ratio;
  std::map<std::string, size_t> obtuse_total;
  for (const auto& mr : results) {
    const Row* cgal = mr.find(kCgal);
    const auto peer = peers.find(mr.mesh);
    const bool show_peer = peer != peers.end() && scale == 1;
    std::vector<std::string> row{mr.mesh, fmt_g(mr.L)};
    if (with_cgal) {
      if (cgal) {
        auto with_peer = [&](const std::string& v, double p) {
          return show_peer ? v + " (" + fmt_g(p) + ")" : v;
        };
        row.insert(row.end(),
                   {with_peer(fmt(cgal->seconds, 3), peer->second.seconds),
                    with_peer(std::to_string(cgal->quality.faces), peer->second.faces),
                    with_peer(std::to_string(cgal->quality.obtuse_triangles), peer->second.obtuse),
                    with_peer(cgal->distance ? fmt(cgal->distance->hausdorff_percent_bbox, 3) : "",
                              peer->second.hausdorff_pct)});
      } else {
        row.insert(row.end(), {"error", "", "", ""});
      }
    }
    for (const auto& m : ours) {
      const Row* r = mr.find(m);
      if (!r) {
        row.insert(row.end(), {"error", "", "", "", "", ""});
        continue;
      }
      const auto& q = r->quality;
      const double tr = cgal ? r->seconds / cgal->seconds : NAN;
      const double h = r->distance ? r->distance->hausdorff_percent_bbox : NAN;
      const double hr = cgal && cgal->distance ? h / cgal->distance->hausdorff_percent_bbox : NAN;
      if (std::isfinite(tr)) time_ratio[m].push_back(tr);
      if (std::isfinite(hr)) haus_ratio[m].push_back(hr);
      obtuse_total[m] += q.obtuse_triangles;
      row.insert(row.end(),
                 {fmt(r->seconds, 3), fmt(tr, 2) + "×", std::to_string(q.obtuse_triangles),
                  fmt(q.faces ? 100.0 * q.triangles_below_min_angle / q.faces : 0, 2), fmt(h, 3),
                  fmt(hr, 2) + "×"});
    }
    t.add(row);
  }
  if (!ours.empty() && results.size() > 1) {
    for (const bool is_max : {true, false}) {
      std::vector<std::string> row{is_max ? "**max**" : "**median**", ""};
      if (with_cgal) row.insert(row.end(), {"", "", "", ""});
      auto agg = [&](const std::vector<double>& v) {
        if (v.empty()) return std::string("—");
        return fmt(is_max ? *std::max_element(v.begin(), v.end()) : median(v), 2) + "×";
      };
      for (const auto& m : ours) {
        row.insert(row.end(), {"", agg(time_ratio[m]), "", "", "", agg(haus_ratio[m])});
      }
      t.add(row);
    }
    std::vector<std::string> row{"**total obtuse**", ""};
    if (with_cgal) row.insert(row.end(), {"", "", "", ""});
    for (const auto& m : ours) {
      row.insert(row.end(), {"", "", std::to_string(obtuse_total[m]), "", "", ""});
    }
    t.add(row);
  }
  std::cout << "\n## Summary";
  if (scale != 1) std::cout << " (" << fmt_g(scale) << " × protocol L)";
  std::cout << "\n\n";
  t.print(std::cout);
  if (with_cgal && scale == 1 && !peers.empty()) {
    std::cout << "\nIn parentheses: PEERS.md's CGAL 5.5 (5 it.) figures at the same L.\n";
  }
  // The repair stage against the method it comes before, where both ran.
  std::string repair_line;
  for (const MeshResult& mr : results) {
    const Row *repair = nullptr, *local = nullptr;
    for (const Row& r : mr.rows) {
      if (r.ok && r.name == kRepair) repair = &r;
      if (r.ok && r.name == "local") local = &r;
    }
    if (repair && local && local->seconds > 0) {
      repair_line += (repair_line.empty() ? "" : ", ") + mr.mesh + " " +
                     fmt(100 * repair->seconds / local->seconds, 1) + " %";
    }
  }
  if (!repair_line.empty())
    std::cout << "\nrepair as % of local's time (issue 15 target: ≤ 10 %): " << repair_line << "\n";
  print_min_angle_summary(results);
  std::cout << "Issue 3 targets: `local` ≤ 1.0× and `isotropic` ≤ 0.7× CGAL's time on every mesh; "
               "Hausdorff ≤ 1.25× CGAL's per mesh and ≤ 1.0× over the median; 0 obtuse.\n";
}

// --- big (issue 22): a whole job on a 2.2M-face upload beside CGAL's remeshing of it.

// The inputs, made once into `dir` (kept for later runs): spot.obj refined by our isotropic method
// to 2M target faces (~2.2M), and a scan-like copy with every vertex moved along its normal by a
// seeded random 0-20 % of the mean edge length.
std::vector<fs::path> big_inputs(const fs::path& shared, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path smooth = dir / "spot-2m.glb", scan = dir / "spot-2m-scan.glb";
  if (fs::exists(smooth) && fs::exists(scan)) return {smooth, scan};
  std::cerr << "bench_remesh --big: making " << smooth << " and " << scan << "\n";
  nonobtuse::MeshDocument doc = nonobtuse::read_mesh_file((shared / "spot.glb").string());
  nonobtuse::RemeshOptions options;
  options.method = nonobtuse::RemeshMethod::kIsotropic;
  options.target_faces = 2'000'000;
  TriangleMesh big = nonobtuse::remesh(doc.units.at(0).mesh, options);
  auto write = [&](const TriangleMesh& m, const fs::path& path) {
    const nonobtuse::WriteResult w = nonobtuse::write_mesh(doc, {m});
    std::ofstream(path, std::ios::binary)
        .write(w.bytes.data(), static_cast<std::streamsize>(w.bytes.size()));
  };
  write(big, smooth);
  const MeshQuality q = nonobtuse::measure_quality(big);
  const std::vector<nonobtuse::Vec3> normals = nonobtuse::vertex_normals(big);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> share(0.0, 0.2);
  for (size_t v = 0; v < big.positions.size(); ++v)
    big.positions[v] += share(rng) * q.edge_length.mean * normals[v];
  write(big, scan);
  return {smooth, scan};
}

int run_big(const Options& o) {
  const std::vector<fs::path> inputs = big_inputs(o.dir, o.big_dir);
  std::cout << "# Big uploads: the whole job (`nonobtuse remesh` defaults: local, the input's face "
               "count, all cores) beside CGAL "
            << CGAL_VERSION_STR << " isotropic_remeshing (" << kCgalIterations
            << " it.) at the same edge length, the remeshing call alone\n\n";
  Table table({"input", "faces in", "faces out", "read s", "repair s", "remesh s", "report s",
               "write s", "job s", "report share", "peak RSS MiB", "CGAL s", "job / CGAL"},
              "lrrrrrrrrrrrr");
  for (const fs::path& path : inputs) {
    const TriangleMesh input = nonobtuse::read_mesh_file(path.string()).combined();
    const MeshQuality q = nonobtuse::measure_quality(input);
    const double L = edge_length_for(q.area, q.faces);
    nonobtuse::JobOptions job;
    job.remesh.target_edge_length = L;
    job.parallelism.threads = 0;
    const nonobtuse::JobResult result =
        nonobtuse::run_remesh_job([&] { return nonobtuse::read_mesh_file(path.string()); }, job);
    std::map<std::string, double> ms(result.report.timings_ms.begin(),
                                     result.report.timings_ms.end());
    const long peak_kib = proc_status_kib("VmHWM");
    const Run cgal = run_once(kCgal, input, L);
    const double total = ms["total"] / 1000;
    table.add({path.stem().string(), std::to_string(q.faces),
               std::to_string(result.report.output.faces), fmt(ms["read"] / 1000, 2),
               fmt(ms["repair"] / 1000, 2), fmt(ms["remesh"] / 1000, 2),
               fmt(ms["report"] / 1000, 2), fmt(ms["write"] / 1000, 2), fmt(total, 2),
               fmt(100 * ms["report"] / ms["total"], 1) + " %", std::to_string(peak_kib / 1024),
               fmt(cgal.seconds, 2), fmt(total / cgal.seconds, 2)});
  }
  table.print(std::cout);
  std::cout << "\nPeak RSS is the process's high-water mark so far (it includes making the "
               "inputs on a first run).\n";
  return 0;
}

// --- jobs (issue 19): the whole job on each shared mesh, per method and thread count, in
// alternating pairs with CGAL's remeshing at the same edge length.

int run_jobs(const Options& o, const std::vector<fs::path>& files,
             const std::vector<std::string>& methods) {
  const int pairs = std::max(o.repeat, 1);
  std::cout << "# Whole jobs (read, repair, remesh, attributes, report, write) beside CGAL "
            << CGAL_VERSION_STR << " isotropic_remeshing (" << kCgalIterations
            << " it.) at the protocol's edge length; medians of " << pairs
            << " alternating pairs (job, CGAL); `remesh` includes the input's measure beside it "
               "on two threads\n\n";
  Table table({"mesh", "method", "threads", "read s", "repair s", "remesh s", "attributes s",
               "report s", "write s", "job s", "report share", "CGAL s", "remesh / CGAL",
               "job / CGAL", "largest stage"},
              "llrrrrrrrrrrrrl");
  for (const fs::path& path : files) {
    const TriangleMesh input = nonobtuse::read_mesh_file(path.string()).combined();
    const MeshQuality q = nonobtuse::measure_quality(input);
    const double L = edge_length_for(q.area, protocol_faces(input.triangles.size()));
    std::cerr << "bench_remesh --jobs: " << path.stem().string() << ", L = " << fmt_g(L) << '\n';
    for (const std::string& m : methods) {
      if (m == kCgal || m == kRepair) continue;
      const MethodSpec spec = parse_spec(m);
      const auto method = nonobtuse::parse_method(spec.method);
      if (!method) continue;
      nonobtuse::JobOptions job;
      job.remesh.method = *method;
      job.remesh.angles = spec.angles;
      job.remesh.target_edge_length = L;
      job.parallelism.threads = spec.threads;
      std::map<std::string, std::vector<double>> ms;
      std::vector<double> cgal;
      for (int r = 0; r < pairs; ++r) {
        const nonobtuse::JobResult result = nonobtuse::run_remesh_job(
            [&] { return nonobtuse::read_mesh_file(path.string()); }, job);
        for (const auto& [stage, t] : result.report.timings_ms) ms[stage].push_back(t / 1000);
        cgal.push_back(run_once(kCgal, input, L).seconds);
      }
      std::map<std::string, double> med;
      for (const auto& [stage, v] : ms) med[stage] = median(v);
      const double cgal_s = median(cgal), total = med["total"];
      std::string largest;
      double most = -1;
      for (const auto& [stage, t] : med) {
        if (stage != "total" && t > most) most = t, largest = stage;
      }
      auto stage = [&](const char* name) {
        return med.count(name) ? fmt(med[name], 3) : std::string("—");
      };
      table.add({path.stem().string(), spec.method, std::to_string(spec.threads), stage("read"),
                 stage("repair"), stage("remesh"), stage("attributes"), stage("report"),
                 stage("write"), fmt(total, 3), fmt(100 * med["report"] / total, 1) + " %",
                 fmt(cgal_s, 3), fmt(med["remesh"] / cgal_s, 2), fmt(total / cgal_s, 2), largest});
    }
  }
  table.print(std::cout);
  return 0;
}

// --- scaling: each run in a fresh child process (exec of this program), so
// that its VmHWM is the peak of that run alone (plus reading the input file).

struct ChildResult {
  bool ok = false;
  uint64_t input_faces = 0, output_faces = 0;
  double seconds = 0, cpu_seconds = 0;
  long rss_loaded_kib = 0, hwm_kib = 0;
  std::string error;
};

// The child: `bench_remesh --child-run PATH METHOD L REPEAT`; prints one line
// "RESULT input_faces output_faces seconds cpu_seconds rss_after_load_kib vmhwm_kib".
int child_run(const std::string& path, const std::string& method, double L, int repeat) {
  try {
    const TriangleMesh input = nonobtuse::read_mesh_file(path).combined();
    const long rss_loaded = proc_status_kib("VmRSS");
    std::vector<double> times, cpu_times;
    size_t faces = 0;
    for (int r = 0; r < repeat; ++r) {
      Run run = run_once(method, input, L);
      times.push_back(run.seconds);
      cpu_times.push_back(run.cpu_seconds);
      faces = run.output.triangles.size();
    }
    std::printf("RESULT %zu %zu %.9g %.9g %ld %ld\n", input.triangles.size(), faces, median(times),
                median(cpu_times), rss_loaded, proc_status_kib("VmHWM"));
    return 0;
  } catch (const std::exception& e) {
    std::printf("ERROR %s\n", e.what());
    return 1;
  }
}

ChildResult spawn_child(const std::string& path, const std::string& method, double L, int repeat) {
  ChildResult res;
  int fds[2];
  if (pipe(fds) != 0) {
    res.error = "pipe failed";
    return res;
  }
  const std::string l = fmt_g(L), rep = std::to_string(repeat);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    res.error = "fork failed";
    close(fds[0]);
    close(fds[1]);
    return res;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    char l_buf[64];
    std::snprintf(l_buf, sizeof l_buf, "%.17g", L);
    const char* argv[] = {"bench_remesh", "--child-run", path.c_str(), method.c_str(),
                          l_buf,          rep.c_str(),   nullptr};
    execv("/proc/self/exe", const_cast<char* const*>(argv));
    _exit(127);
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  std::istringstream in(out);
  std::string tag;
  in >> tag;
  if (tag == "RESULT") {
    in >> res.input_faces >> res.output_faces >> res.seconds >> res.cpu_seconds >>
        res.rss_loaded_kib >> res.hwm_kib;
    res.ok = static_cast<bool>(in);
  } else if (tag == "ERROR") {
    std::getline(in, res.error);
    res.error = trim(res.error);
  }
  if (!res.ok && res.error.empty()) {
    res.error = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                    : "exit status " + std::to_string(WEXITSTATUS(status));
  }
  return res;
}

int run_scaling(const Options& o, const std::vector<std::string>& methods) {
  const fs::path path = o.dir / (o.scaling_mesh + ".obj");
  const MeshQuality q =
      nonobtuse::measure_quality(nonobtuse::read_mesh_file(path.string()).combined());
  std::cout << "# Scaling on " << o.scaling_mesh << " (A = " << fmt_g(q.area) << ", " << q.faces
            << " input faces)\n\n"
            << "L = sqrt(4A / (sqrt(3) N)) for each target N; s = wall-clock time of the "
               "remeshing call alone, cpu s = its process CPU time"
            << (o.repeat > 1 ? " (medians of " + std::to_string(o.repeat) + ")" : "")
            << "; µs / face per output face; each run in a fresh process. Peak RSS = that "
               "process's VmHWM (includes reading the OBJ; 'RSS loaded' = VmRSS just before "
               "remeshing). Budget = 1 KiB per input face + 1 KiB per output face.\n";
  for (const auto& m : methods) {
    std::cout << "\n## " << m << "\n\n";
    std::vector<ChildResult> results;
    std::vector<double> wall_us, cpu_us;  // per output face, successful runs
    for (const uint64_t n : o.scaling_faces) {
      const double L = edge_length_for(q.area, n);
      std::cerr << "bench_remesh --scaling: " << m << ", N = " << n << ", L = " << fmt_g(L)
                << std::endl;
      results.push_back(spawn_child(path.string(), m, L, o.repeat));
      const auto& r = results.back();
      if (r.ok && r.output_faces) {
        wall_us.push_back(1e6 * r.seconds / static_cast<double>(r.output_faces));
        cpu_us.push_back(1e6 * r.cpu_seconds / static_cast<double>(r.output_faces));
      }
    }
    auto min_of = [](const std::vector<double>& v) {
      return v.empty() ? NAN : *std::min_element(v.begin(), v.end());
    };
    auto max_of = [](const std::vector<double>& v) {
      return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
    };
    const double best_wall = min_of(wall_us), best_cpu = min_of(cpu_us);
    Table t({"target N", "L", "faces", "s", "µs / face", "× min", "cpu s", "cpu µs / face", "× min",
             "peak RSS MiB", "RSS loaded MiB", "peak / budget"},
            "rrrrrrrrrrrr");
    for (size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      const uint64_t n = o.scaling_faces[i];
      if (!r.ok) {
        t.add({std::to_string(n), fmt_g(edge_length_for(q.area, n)), "error: " + r.error});
        continue;
      }
      const double faces = static_cast<double>(r.output_faces);
      const double us = faces > 0 ? 1e6 * r.seconds / faces : NAN;
      const double cpu = faces > 0 ? 1e6 * r.cpu_seconds / faces : NAN;
      const double budget_kib = static_cast<double>(r.input_faces + r.output_faces);
      t.add({std::to_string(n), fmt_g(edge_length_for(q.area, n)), std::to_string(r.output_faces),
             fmt(r.seconds, 3), fmt(us, 2), fmt(us / best_wall, 2) + "×", fmt(r.cpu_seconds, 3),
             fmt(cpu, 2), fmt(cpu / best_cpu, 2) + "×", fmt(r.hwm_kib / 1024.0, 1),
             fmt(r.rss_loaded_kib / 1024.0, 1), fmt(r.hwm_kib / budget_kib, 2) + "×"});
    }
    t.print(std::cout);
    if (wall_us.size() > 1) {
      std::cout << "\nµs per output face, max / min over the curve: "
                << fmt(max_of(wall_us) / best_wall, 2) << "× wall clock, "
                << fmt(max_of(cpu_us) / best_cpu, 2) << "× CPU (issue 3 target ≤ 1.5×)\n";
    }
    std::cout.flush();
  }
  return 0;
}

void usage(std::ostream& os) {
  os << "usage: bench_remesh [--dir DIR] [--mesh NAME]... [--method NAME]... [--scale S[,S...]]\n"
        "                    [--repeat N] [--peers PEERS.md]\n"
        "       bench_remesh --scaling [--scaling-mesh NAME] [--scaling-faces N[,N...]]\n"
        "                    [--method NAME]... [--repeat N]\n"
        "  --dir DIR       the shared meshes (default " NONOBTUSE_SHARED_MESHES
        "); every DIR/*.obj is a mesh\n"
        "  --mesh NAME     only this mesh (file stem; repeatable or comma-separated)\n"
        "  --method NAME   only this method: CGAL or one of ours (repeatable or comma-separated);\n"
        "                  NAME@MIN or NAME@MIN-MAX sets its angle bound, e.g. local@40\n"
        "                  NAME/N runs it on N threads (default 1), e.g. guaranteed/2\n"
        "  --min-angles A,B,...  CGAL, local, and local at each θmin (issue 21: 30,35,40,45)\n"
        "  --scale S       target edge length S × the protocol's L (e.g. 0.5 or 2; list allowed)\n"
        "  --repeat N      time the median of N runs (default 1)\n"
        "  --scaling       time per output face from ~10k to ~1M faces, each run in a child\n"
        "                  process with its peak RSS (default mesh spot)\n"
        "  --jobs          the whole job per mesh and method (NAME/N: on N threads), beside\n"
        "                  CGAL in alternating pairs (--repeat N pairs); default methods\n"
        "                  local, local/2, guaranteed, guaranteed/2\n"
        "  --big           the whole job on a 2.2M-face spot and a scan-like copy, beside CGAL\n"
        "                  (made once into --big-dir, default $TMPDIR/nonobtuse-big-inputs)\n"
        "  --open          open inputs (relief, bump, cloth, bowl, tube) instead of DIR, made\n"
        "                  into --open-dir (default $TMPDIR/nonobtuse-open-inputs)\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 5 && args[0] == "--child-run") {
    return child_run(args[1], args[2], std::atof(args[3].c_str()), std::atoi(args[4].c_str()));
  }
  Options o;
  try {
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        usage(std::cout);
        return 0;
      } else if (a == "--dir") {
        o.dir = value();
      } else if (a == "--peers") {
        o.peers = value();
      } else if (a == "--mesh") {
        for (const auto& m : split(value(), ',')) o.meshes.push_back(m);
      } else if (a == "--method") {
        for (const auto& m : split(value(), ',')) o.methods.push_back(m);
      } else if (a == "--min-angles") {
        // The θmin column of issue 21: local at each θmin, beside CGAL and local at 30°.
        if (o.methods.empty()) o.methods = {kCgal, "local"};
        for (const auto& v : split(value(), ',')) o.methods.push_back("local@" + v);
      } else if (a == "--scale") {
        o.scales.clear();
        for (const auto& s : split(value(), ',')) {
          const double v = std::stod(s);
          if (!(v > 0)) throw std::invalid_argument("--scale must be > 0");
          o.scales.push_back(v);
        }
      } else if (a == "--repeat") {
        o.repeat = std::stoi(value());
        if (o.repeat < 1) throw std::invalid_argument("--repeat must be >= 1");
      } else if (a == "--scaling") {
        o.scaling = true;
      } else if (a == "--big") {
        o.big = true;
      } else if (a == "--jobs") {
        o.jobs = true;
      } else if (a == "--big-dir") {
        o.big_dir = value();
      } else if (a == "--open") {
        o.open = true;
      } else if (a == "--open-dir") {
        o.open_dir = value();
      } else if (a == "--scaling-mesh") {
        o.scaling_mesh = value();
      } else if (a == "--scaling-faces") {
        o.scaling_faces.clear();
        for (const auto& s : split(value(), ',')) o.scaling_faces.push_back(std::stoull(s));
      } else {
        throw std::invalid_argument("unknown argument " + a);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_remesh: " << e.what() << '\n';
    usage(std::cerr);
    return 2;
  }

  const std::vector<std::string> methods = methods_to_run(o);
  if (methods.empty()) {
    std::cerr << "bench_remesh: nothing to run\n";
    return 2;
  }
  if (o.scaling) return run_scaling(o, methods);
  if (o.big) return run_big(o);
  if (o.open) {
    try {
      nonobtuse::bench::write_open_inputs(o.open_dir);
    } catch (const std::exception& e) {
      std::cerr << "bench_remesh: " << e.what() << '\n';
      return 2;
    }
    o.dir = o.open_dir;
    if (o.peers.empty()) o.peers = o.open_dir / "no-peers";  // none: CGAL runs beside
  }

  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(o.dir, ec)) {
    if (entry.path().extension() != ".obj") continue;
    const std::string stem = entry.path().stem().string();
    if (o.meshes.empty() || std::find(o.meshes.begin(), o.meshes.end(), stem) != o.meshes.end()) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  if (ec || files.empty()) {
    std::cerr << "bench_remesh: no matching .obj mesh in " << o.dir
              << (ec ? ": " + ec.message() : "") << '\n';
    return 2;
  }
  if (o.jobs) {
    const std::vector<std::string> job_methods =
        o.methods.empty()
            ? std::vector<std::string>{"local", "local/2", "guaranteed", "guaranteed/2"}
            : methods;
    return run_jobs(o, files, job_methods);
  }
  const auto peers = read_peers(o.peers.empty() ? o.dir / ".." / "PEERS.md" : o.peers);

  std::cout << "# bench_remesh: CGAL " << CGAL_VERSION_STR << " isotropic_remeshing ("
            << kCgalIterations << " it.) vs nonobtuse";
  for (const auto& m : methods) {
    if (m != kCgal) std::cout << " `" << m << "`";
  }
  std::cout << "\n\nTime = the remeshing call alone (wall clock; cpu s = process CPU time of it)"
            << (o.repeat > 1 ? ", median of " + std::to_string(o.repeat) + " runs" : "")
            << "; obtuse = max angle > 90° + 1e-6°; Hausdorff (two-sided) and RMS in % of the "
               "input's bounding-box diagonal; all outputs measured by core/quality.\n";
  int failures = 0;
  for (const double scale : o.scales) {
    std::vector<MeshResult> results;
    for (const auto& f : files) {
      try {
        results.push_back(bench_mesh(f, scale, methods, o, peers));
        for (const auto& r : results.back().rows) failures += !r.ok;
      } catch (const std::exception& e) {
        std::cerr << "bench_remesh: " << f << ": " << e.what() << '\n';
        ++failures;
      }
    }
    print_summary(results, methods, peers, scale);
  }
  return failures ? 1 : 0;
}
