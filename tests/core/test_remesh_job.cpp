// The pipeline stage (core/pipeline/remesh_job.h): bytes in, every unit remeshed on its own with
// its own typed method report, measured, written; progress, cancellation and the stage timings.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "pipeline/remesh_job.h"
#include "quality/mesh_quality.h"
#include "quality/surface_distance.h"
#include "remesh/isotropic_remeshing.h"
#include "remesh/remesh.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

namespace nonobtuse {
namespace {

using nlohmann::json;

TriangleMesh scaled(TriangleMesh m, double s) {
  for (Vec3& p : m.positions) p *= s;
  return m;
}

// One glTF mesh with one primitive per given mesh (float32 positions, uint32 indices).
std::string glb_of_primitives(const std::vector<TriangleMesh>& parts) {
  std::string bin;
  json accessors = json::array(), views = json::array(), primitives = json::array();
  for (const TriangleMesh& m : parts) {
    Vec3 lo = m.positions[0], hi = m.positions[0];
    const size_t positions_at = bin.size();
    for (const Vec3& p : m.positions) {
      for (int k = 0; k < 3; ++k) {
        test::append_values<float>(bin, {static_cast<float>(p[k])});
        lo[k] = std::min(lo[k], double(static_cast<float>(p[k])));
        hi[k] = std::max(hi[k], double(static_cast<float>(p[k])));
      }
    }
    const size_t indices_at = bin.size();
    for (const Triangle& t : m.triangles) test::append_values<uint32_t>(bin, {t[0], t[1], t[2]});
    const size_t view = views.size();
    views.push_back({{"buffer", 0},
                     {"byteOffset", positions_at},
                     {"byteLength", indices_at - positions_at},
                     {"target", 34962}});
    views.push_back({{"buffer", 0},
                     {"byteOffset", indices_at},
                     {"byteLength", bin.size() - indices_at},
                     {"target", 34963}});
    const size_t accessor = accessors.size();
    accessors.push_back({{"bufferView", view},
                         {"componentType", 5126},
                         {"count", m.positions.size()},
                         {"type", "VEC3"},
                         {"min", {lo[0], lo[1], lo[2]}},
                         {"max", {hi[0], hi[1], hi[2]}}});
    accessors.push_back({{"bufferView", view + 1},
                         {"componentType", 5125},
                         {"count", 3 * m.triangles.size()},
                         {"type", "SCALAR"}});
    primitives.push_back({{"attributes", {{"POSITION", accessor}}}, {"indices", accessor + 1}});
  }
  const json doc = {{"asset", {{"version", "2.0"}}},
                    {"scene", 0},
                    {"scenes", {{{"nodes", {0}}}}},
                    {"nodes", {{{"mesh", 0}}}},
                    {"meshes", {{{"name", "two"}, {"primitives", primitives}}}},
                    {"accessors", accessors},
                    {"bufferViews", views},
                    {"buffers", {{{"byteLength", bin.size()}}}}};
  return test::make_glb(doc, bin);
}

JobResult run_on(const std::string& glb, const RemeshOptions& remesh, const ProgressFn& p = {}) {
  JobOptions options;
  options.remesh = remesh;
  return run_remesh_job([&] { return read_mesh_bytes(glb, "two.glb", MeshFormat::kGlb); }, options,
                        p);
}

double area(const TriangleMesh& m) {
  return measure_quality(m).area;
}

// A small sphere and one ten times larger: a report summed or flattened over units would give
// neither its own target length nor its own pass count.
class TwoPrimitives : public testing::Test {
 protected:
  const TriangleMesh small_ = test::icosphere(3);
  const TriangleMesh large_ = scaled(test::icosphere(3), 10);
  const std::string glb_ = glb_of_primitives({small_, large_});
};

TEST_F(TwoPrimitives, EachUnitKeepsItsOwnTypedReport) {
  const size_t faces_in = small_.triangles.size() + large_.triangles.size();
  const JobResult result =
      run_on(glb_, {.method = RemeshMethod::kIsotropic, .target_faces = 4 * faces_in});
  const RunReport& r = result.report;
  ASSERT_EQ(r.units.size(), 2u);
  size_t faces_out = 0;
  for (size_t i = 0; i < 2; ++i) {
    const UnitRun& u = r.units[i];
    const TriangleMesh& in = i == 0 ? small_ : large_;
    EXPECT_EQ(u.input_faces, in.triangles.size()) << i;
    // The document's face target, shared out by faces: each unit aims at its
    // share over its own area.
    EXPECT_NEAR(u.method.target_edge_length,
                edge_length_for_faces(area(in), 4 * in.triangles.size()),
                1e-6 * u.method.target_edge_length)
        << i;
    const auto* iso = std::get_if<IsotropicReport>(&u.method.details);
    ASSERT_NE(iso, nullptr) << i;
    EXPECT_EQ(iso->iterations, 5) << i;  // its own passes, not the document's sum
    EXPECT_GT(iso->splits, in.triangles.size()) << i;
    faces_out += u.output_faces;
  }
  EXPECT_NE(r.units[0].name, r.units[1].name);
  EXPECT_NEAR(r.units[1].method.target_edge_length / r.units[0].method.target_edge_length, 10,
              1e-3);
  EXPECT_EQ(faces_out, r.output.faces);
}

TEST_F(TwoPrimitives, AFaceTargetIsSharedOutByFaces) {
  const JobResult result =
      run_on(glb_, {.method = RemeshMethod::kLocal, .target_faces = 4 * small_.triangles.size()});
  const RunReport& r = result.report;
  ASSERT_EQ(r.units.size(), 2u);
  for (const UnitRun& u : r.units) {
    const auto* local = std::get_if<LocalReport>(&u.method.details);
    ASSERT_NE(local, nullptr) << u.name;
    // Twice each sphere's faces: remeshed, not returned as is (they are in
    // the bound already, at their own size).
    EXPECT_EQ(local->isotropic.iterations, 5) << u.name;
    // Half the target each (equal input faces), within local's face tolerance.
    EXPECT_NEAR(double(u.output_faces), double(2 * small_.triangles.size()),
                0.15 * double(2 * small_.triangles.size()))
        << u.name;
  }
  EXPECT_TRUE(r.bound_met);
}

TEST_F(TwoPrimitives, MethodNoneReportsNoTargetAndNoStats) {
  const JobResult result = run_on(glb_, {.method = RemeshMethod::kNone});
  ASSERT_EQ(result.report.units.size(), 2u);
  for (const UnitRun& u : result.report.units) {
    EXPECT_EQ(u.method.target_edge_length, 0);
    EXPECT_TRUE(std::holds_alternative<std::monostate>(u.method.details));
    EXPECT_EQ(u.output_faces, u.input_faces);
  }
}

TEST_F(TwoPrimitives, ProgressRisesToOneAndTimingsCoverEveryStage) {
  std::vector<double> seen;
  const JobResult result =
      run_on(glb_, {.method = RemeshMethod::kIsotropic}, [&](double f, std::string_view) {
        seen.push_back(f);
        return true;
      });
  ASSERT_FALSE(seen.empty());
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1] - 1e-12) << i;
  EXPECT_EQ(seen.back(), 1.0);
  std::vector<std::string> stages;
  for (const auto& [stage, ms] : result.report.timings_ms) {
    stages.push_back(stage);
    EXPECT_GE(ms, 0) << stage;
  }
  EXPECT_EQ(stages,
            (std::vector<std::string>{"read", "repair", "remesh", "report", "write", "total"}));
  EXPECT_FALSE(result.bytes.empty());
}

// On two threads the input's quality and its tree are made while the units are remeshed; the
// file and every number of the report are those of one thread.
TEST_F(TwoPrimitives, TheInputMeasuredBesideTheRemeshingGivesTheSameReport) {
  auto run = [&](unsigned threads) {
    JobOptions options;
    options.remesh = {.method = RemeshMethod::kLocal};
    options.parallelism.threads = threads;
    return run_remesh_job([&] { return read_mesh_bytes(glb_, "two.glb", MeshFormat::kGlb); },
                          options);
  };
  const JobResult one = run(1), two = run(2);
  EXPECT_EQ(one.bytes.size(), two.bytes.size());
  EXPECT_TRUE(one.bytes == two.bytes);
  const MeshQuality &a = one.report.input, &b = two.report.input;
  EXPECT_EQ(a.faces, small_.triangles.size() + large_.triangles.size());
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.min_angle_deg, b.min_angle_deg);
  EXPECT_EQ(a.mean_min_angle_deg, b.mean_min_angle_deg);
  EXPECT_EQ(a.angle_histogram, b.angle_histogram);
  ASSERT_TRUE(one.report.error && two.report.error);
  EXPECT_GT(one.report.error->hausdorff, 0);
  EXPECT_EQ(one.report.error->hausdorff, two.report.error->hausdorff);
  EXPECT_EQ(one.report.error->rms, two.report.error->rms);
  EXPECT_EQ(one.report.error->mean, two.report.error->mean);
  EXPECT_EQ(one.report.output.faces, two.report.output.faces);
}

TEST_F(TwoPrimitives, CancellingInTheSecondUnitThrows) {
  int calls = 0;
  EXPECT_THROW(run_on(glb_, {.method = RemeshMethod::kIsotropic},
                      [&](double f, std::string_view) {
                        ++calls;
                        return f < 0.5;  // the second unit starts past the middle
                      }),
               Cancelled);
  EXPECT_GT(calls, 1);
}

// The report's density (kReportSamplesPerSide, capped and refined) against 2M samples a side on
// a shared mesh's local output: the Hausdorff distance and the RMS as a dense measure gives
// them, at far fewer samples than the dense default's.
TEST(RemeshJob, TheReportsDistanceMatchesADenseMeasure) {
  const TriangleMesh in = test::read_shared_obj("rocker-arm");
  const TriangleMesh out = remesh(in, {.method = RemeshMethod::kLocal});
  const SurfaceDistance report =
      surface_distance(out, in, DistanceOptions{.max_automatic_samples = kReportSamplesPerSide});
  const SurfaceDistance dense =
      surface_distance(out, in, DistanceOptions{.samples_per_side = 2000000});
  const SurfaceDistance standard = surface_distance(out, in, DistanceOptions{});
  EXPECT_NEAR(report.hausdorff, dense.hausdorff, 0.01 * dense.hausdorff) << report << dense;
  EXPECT_NEAR(report.hausdorff_a_to_b, dense.hausdorff_a_to_b, 0.03 * dense.hausdorff_a_to_b);
  EXPECT_NEAR(report.rms, dense.rms, 0.02 * dense.rms) << report << dense;
  EXPECT_LT(report.samples_a + report.samples_b, (standard.samples_a + standard.samples_b) / 2);
}

TEST(RemeshJob, BadOptionsAreRefusedBeforeReading) {
  bool read = false;
  JobOptions options;
  options.remesh.angles.min_angle_deg = 70;
  EXPECT_THROW(run_remesh_job(
                   [&] {
                     read = true;
                     return MeshDocument{};
                   },
                   options),
               std::invalid_argument);
  EXPECT_FALSE(read);
}

}  // namespace
}  // namespace nonobtuse
