// Every real input the project holds, remeshed with default options as a user would: the shared
// scans and CAD parts, the dirty meshes (repaired on the way) and the glTF assets. The report and
// the written file, read back, must both show the bound: 0 obtuse and 0 degenerate triangles
// everywhere, and every angle >= θmin where the input is closed.
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "pipeline/remesh_job.h"
#include "quality/mesh_quality.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <string>

namespace nonobtuse {
namespace {

const char* kCorpus[] = {
    "stanford-bunny.obj",
    "spot.obj",
    "fandisk.obj",
    "rocker-arm.obj",
    "homer.obj",
    "cheburashka.obj",
    "dirty/teapot.obj",
    "dirty/suzanne.obj",
    "dirty/beetle.obj",
    "../assets/Duck.glb",
    "../assets/CesiumMan.glb",
    "../assets/test_pos_color.gltf",
    "../assets/MultiUVTest/MultiUVTest.gltf",
};

std::string corpus_test_name(const testing::TestParamInfo<const char*>& info) {
  std::string name = info.param;
  name = name.substr(name.find_last_of('/') + 1);
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

class Corpus : public testing::TestWithParam<const char*> {};

TEST_P(Corpus, DefaultRemeshMeetsTheBoundInTheReportAndInTheFile) {
  const std::string path = test::shared_mesh(GetParam());
  JobOptions options;  // the defaults a user gets: local, [30°, 90°], repair on
  options.write = test::write_options(MeshFormat::kGlb);
  options.measure_distance = false;  // not what this test is about; it keeps it quick
  const JobResult job = run_remesh_job([&] { return read_mesh_file(path); }, options);
  const RunReport& r = job.report;
  const bool closed = r.input.boundary_edges == 0;
  SCOPED_TRACE(std::string(GetParam()) + (closed ? " (closed)" : " (open)"));

  EXPECT_EQ(r.output.obtuse_triangles, 0u);
  EXPECT_EQ(r.output.degenerate_faces, 0u);
  EXPECT_LE(r.output.max_angle_deg, 90.0 + 1e-6);  // obtuse means over θmax + 1e-6°
  if (closed) {
    EXPECT_EQ(r.output.triangles_below_min_angle, 0u);
    EXPECT_GE(r.output.min_angle_deg, 30.0);
    EXPECT_TRUE(r.bound_met);
  }

  // What a reader of the file gets (every shared asset is drawn through similarities, so the
  // primitives' own space shows the angles a viewer sees).
  const MeshDocument back = read_mesh_bytes(job.bytes, "out.glb", MeshFormat::kGlb);
  for (const UnitRun& unit : r.units) EXPECT_EQ(unit.space, UnitSpace::kOwn) << unit.name;
  const MeshQuality file = measure_quality(back.combined(), options.remesh.angles);
  EXPECT_EQ(file.faces, r.output.faces);
  EXPECT_EQ(file.obtuse_triangles, 0u);
  EXPECT_EQ(file.degenerate_faces, 0u);
  if (closed) {
    EXPECT_EQ(file.triangles_below_min_angle, 0u);
    EXPECT_GE(file.min_angle_deg, 30.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, Corpus, testing::ValuesIn(kCorpus), corpus_test_name);

}  // namespace
}  // namespace nonobtuse
