// The attribute transfer (pipeline/attribute_transfer.h) beside the remeshing it follows, on
// the shared assets and the shared meshes that carry attributes (issue 16, item 7: the transfer
// costs at most 15 % of the default method's remeshing time). Each file goes through the whole
// job (core/pipeline/remesh_job.h, default options but no distance measure) --repeat times, each
// run in a fresh child process (fork) as a command-line job runs: the transfer allocates several
// MB, and whether those pages are new to the process (they are in a CLI job) or come back from
// the heap of earlier jobs (a long-lived server) changes its time by ~20 %; --in-process runs
// the jobs in this process, one after the other. The job's own timings give the remeshing
// ("remesh": every unit) and the transfer ("attributes": every unit) of the same run; the table
// shows their medians and the median of the per-run ratios.
//
// --transfer-only N: remesh each file once (its units as the job would, without repair and view
// space) and then time the transfer alone N times: a loop to run under `perf record`.
//
// Needs no CGAL: built with the other benchmarks (NONOBTUSE_BUILD_BENCH).
#include "io/mesh_document.h"
#include "mesh/vertex_attributes.h"
#include "mesh/weld.h"
#include "pipeline/attribute_transfer.h"
#include "pipeline/remesh_job.h"
#include "remesh/remesh.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef NONOBTUSE_SHARED_DIR
#define NONOBTUSE_SHARED_DIR "../shared"
#endif

namespace {

namespace fs = std::filesystem;
using namespace nonobtuse;

// The shared files with vertex attributes: every asset, and the one mesh with UVs.
const char* const kDefaultFiles[] = {
    "assets/Duck.glb",
    "assets/CesiumMan.glb",
    "assets/MultiUVTest/MultiUVTest.gltf",
    "assets/test_pos_color.gltf",
    "meshes/spot.obj",
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double timing(const RunReport& report, const std::string& name) {
  for (const auto& [key, ms] : report.timings_ms)
    if (key == name) return ms;
  return 0;
}

struct Row {
  std::string file;
  size_t input_faces = 0, output_faces = 0, charts = 0;
  double remesh_ms = 0, transfer_ms = 0, ratio = 0;
  std::string error;
};

// One job's numbers.
struct Run {
  double remesh_ms = 0, transfer_ms = 0;
  size_t input_faces = 0, output_faces = 0, charts = 0;
};

Run run_job(const fs::path& path, unsigned threads) {
  JobOptions options;
  options.measure_distance = false;
  options.parallelism.threads = threads;
  const JobResult result = run_remesh_job([&] { return read_mesh_file(path.string()); }, options);
  const RunReport& report = result.report;
  Run run{timing(report, "remesh"), timing(report, "attributes")};
  for (const UnitRun& u : report.units) {
    run.input_faces += u.input_faces;
    run.output_faces += u.output_faces;
    run.charts += u.attribute_charts;
  }
  return run;
}

// run_job in a child process, which sends its Run back through a pipe.
Run run_job_in_child(const fs::path& path, unsigned threads) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    int status = 0;
    try {
      const Run run = run_job(path, threads);
      status = write(fds[1], &run, sizeof run) == static_cast<ssize_t>(sizeof run) ? 0 : 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_transfer: %s: %s\n", path.c_str(), e.what());
      status = 1;
    }
    _exit(status);
  }
  close(fds[1]);
  Run run;
  const ssize_t got = read(fds[0], &run, sizeof run);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof run) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the job failed");
  return run;
}

Row bench_job(const fs::path& path, int repeat, unsigned threads, bool in_process) {
  Row row;
  row.file = path.filename().string();
  std::vector<double> remesh, transfer, ratio;
  for (int r = 0; r < repeat; ++r) {
    const Run run = in_process ? run_job(path, threads) : run_job_in_child(path, threads);
    remesh.push_back(run.remesh_ms);
    transfer.push_back(run.transfer_ms);
    ratio.push_back(run.remesh_ms > 0 ? run.transfer_ms / run.remesh_ms : 0);
    row.input_faces = run.input_faces;
    row.output_faces = run.output_faces;
    row.charts = run.charts;
  }
  row.remesh_ms = median(remesh);
  row.transfer_ms = median(transfer);
  row.ratio = median(ratio);
  return row;
}

// Remeshes every unit once, then times transfer_attributes alone `loops` times (median ms).
double transfer_only(const fs::path& path, int loops, unsigned threads) {
  const MeshDocument doc = read_mesh_file(path.string());
  std::vector<TriangleMesh> outputs;
  for (const MeshUnit& unit : doc.units) {
    const std::vector<Segment> seams =
        unit.vertex_attributes.empty()
            ? std::vector<Segment>()
            : seam_segments(unit.vertex_attributes, weld_by_position(unit.mesh));
    RemeshOptions options;
    options.seams = seams;
    outputs.push_back(remesh(unit.mesh, options));
  }
  Parallelism parallelism;
  parallelism.threads = threads;
  std::vector<double> times;
  for (int l = 0; l < loops; ++l) {
    const auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < doc.units.size(); ++i) {
      if (doc.units[i].vertex_attributes.empty()) continue;
      transfer_attributes(doc.units[i].mesh, doc.units[i].vertex_attributes, outputs[i], nullptr,
                          parallelism);
    }
    times.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
  }
  return median(times);
}

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

void usage(std::ostream& os) {
  os << "usage: bench_transfer [--repeat N] [--threads N] [--in-process] [--transfer-only N] "
        "[FILE]...\n"
        "  FILE              a mesh or asset (default: the shared files with attributes "
        "under " NONOBTUSE_SHARED_DIR
        ")\n"
        "  --repeat N        jobs per file; medians of N (default 5)\n"
        "  --threads N       the job's parallelism (default 1; 0 = one per core)\n"
        "  --in-process      run the jobs in this process (default: each in a fresh child)\n"
        "  --transfer-only N remesh once, then time the transfer alone N times (for perf)\n";
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5, transfer_loops = 0;
  unsigned threads = 1;
  bool in_process = false;
  std::vector<fs::path> files;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&] {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return std::stoi(argv[++i]);
      };
      if (a == "--help" || a == "-h") {
        usage(std::cout);
        return 0;
      } else if (a == "--repeat") {
        repeat = std::max(1, value());
      } else if (a == "--threads") {
        threads = static_cast<unsigned>(std::max(0, value()));
      } else if (a == "--in-process") {
        in_process = true;
      } else if (a == "--transfer-only") {
        transfer_loops = std::max(1, value());
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown argument " + a);
      } else {
        files.emplace_back(a);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_transfer: " << e.what() << '\n';
    usage(std::cerr);
    return 2;
  }
  if (files.empty()) {
    for (const char* f : kDefaultFiles) files.push_back(fs::path(NONOBTUSE_SHARED_DIR) / f);
  }

  int failures = 0;
  if (transfer_loops > 0) {
    for (const fs::path& f : files) {
      try {
        std::cout << f.filename().string() << ": transfer "
                  << fixed(transfer_only(f, transfer_loops, threads), 2) << " ms (median of "
                  << transfer_loops << ")\n";
      } catch (const std::exception& e) {
        std::cerr << "bench_transfer: " << f << ": " << e.what() << '\n';
        ++failures;
      }
    }
    return failures ? 1 : 0;
  }

  std::cout << "# bench_transfer: attribute transfer beside the default method (`local`)\n\n"
            << "Whole jobs (no distance measure), "
            << (in_process ? "one after the other in one process" : "each in a fresh process")
            << ", " << threads << " thread(s), medians of " << repeat
            << " runs; remesh and transfer are the job's own timings of the same run, "
               "transfer/remesh the median of the per-run ratios (issue 16 target: <= 15 %).\n\n"
            << "| file | input faces | output faces | charts | remesh ms | transfer ms | "
               "transfer/remesh | <= 15 % |\n"
            << "|---|---:|---:|---:|---:|---:|---:|:---:|\n";
  for (const fs::path& f : files) {
    try {
      const Row r = bench_job(f, repeat, threads, in_process);
      std::cout << "| " << r.file << " | " << r.input_faces << " | " << r.output_faces << " | "
                << r.charts << " | " << fixed(r.remesh_ms, 1) << " | " << fixed(r.transfer_ms, 1)
                << " | " << fixed(100 * r.ratio, 1) << " % | " << (r.ratio <= 0.15 ? "yes" : "no")
                << " |\n";
    } catch (const std::exception& e) {
      std::cerr << "bench_transfer: " << f << ": " << e.what() << '\n';
      std::cout << "| " << f.filename().string() << " | error: " << e.what() << " | | | | | | |\n";
      ++failures;
    }
    std::cout.flush();
  }
  return failures ? 1 : 0;
}
