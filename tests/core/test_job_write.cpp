// Tests for the write stage: encode_output / assemble_output (core/io/mesh_writer.h) and how
// run_remesh_job and write_mesh_keeping_bound (core/pipeline/remesh_job.h) use them. The
// geometry is encoded once per Draco bit depth; embedding the report assembles the container
// again around the same encoding, so the file with the report (the server's) is the file without
// it (the CLI's) plus asset.extras.nonobtuse_report.
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "io/mesh_writer.h"
#include "pipeline/remesh_job.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace nonobtuse {
namespace {

using nlohmann::json;
using namespace test;

std::vector<TriangleMesh> unit_meshes(const MeshDocument& doc) {
  std::vector<TriangleMesh> meshes;
  for (const MeshUnit& u : doc.units) meshes.push_back(u.mesh);
  return meshes;
}

// The GLB's JSON without asset.extras.nonobtuse_report (and without asset.extras when that was
// all it held), and its BIN chunk.
GlbParts without_report(const std::string& glb, json* report = nullptr) {
  GlbParts parts = split_glb_checked(glb);
  json& asset = parts.doc["asset"];
  if (asset.contains("extras") && asset["extras"].contains("nonobtuse_report")) {
    if (report) *report = asset["extras"]["nonobtuse_report"];
    asset["extras"].erase("nonobtuse_report");
    if (asset["extras"].empty()) asset.erase("extras");
  }
  return parts;
}

void expect_same_apart_from_report(const std::string& with, const std::string& without) {
  const GlbParts a = without_report(with), b = without_report(without);
  EXPECT_EQ(a.doc, b.doc);
  EXPECT_TRUE(a.bin == b.bin) << "the BIN chunks differ (" << a.bin.size() << " and "
                              << b.bin.size() << " bytes)";
}

MeshDocument document_of(const TriangleMesh& mesh) {
  MeshDocument doc;
  doc.format = MeshFormat::kObj;
  doc.units.resize(1);
  doc.units[0].name = "sphere";
  doc.units[0].mesh = mesh;
  doc.units[0].input_vertices = mesh.positions.size();
  return doc;
}

// Wraps encode_output, recording the Draco bits of every encode.
struct EncodeCounter {
  std::vector<int> bits;
  EncodeFn fn() {
    return [this](const MeshDocument& doc, const std::vector<TriangleMesh>& outputs,
                  const WriteOptions& write, const std::vector<VertexAttributes>& attributes) {
      bits.push_back(write.draco ? write.draco_position_bits : 0);
      return encode_output(doc, outputs, write, attributes);
    };
  }
};

TEST(EncodeAssemble, TheReportGoesAroundTheSameGeometry) {
  const MeshDocument glb = read_mesh_file(test::shared_mesh("spot.glb"));
  for (bool draco : {false, true}) {
    SCOPED_TRACE(draco ? "draco" : "float32");
    const WriteOptions options = write_options(MeshFormat::kGlb, draco);
    const EncodedOutput encoded = encode_output(glb, unit_meshes(glb), options);
    const std::string plain = assemble_output(glb, encoded);
    const std::string with = assemble_output(glb, encoded, R"({"faces": 5856})");
    json report;
    without_report(with, &report);
    EXPECT_EQ(report, json::parse(R"({"faces": 5856})"));
    expect_same_apart_from_report(with, plain);
    // write_mesh is the two steps: the same bytes, the same decoded mesh.
    WriteOptions with_report = options;
    with_report.report_json = R"({"faces": 5856})";
    EXPECT_TRUE(write_mesh(glb, unit_meshes(glb), options).bytes == plain);
    const WriteResult written = write_mesh(glb, unit_meshes(glb), with_report);
    EXPECT_TRUE(written.bytes == with);
    EXPECT_EQ(written.decoded.positions, encoded.decoded.positions);
    EXPECT_EQ(written.decoded.triangles, encoded.decoded.triangles);
    EXPECT_EQ(written.max_position_shift, encoded.max_position_shift);
  }
}

TEST(EncodeAssemble, SimpleFormatsIgnoreTheReport) {
  const MeshDocument obj = read_mesh_file(test::shared_mesh("spot.obj"));
  const EncodedOutput encoded =
      encode_output(obj, unit_meshes(obj), write_options(MeshFormat::kObj));
  EXPECT_EQ(assemble_output(obj, encoded, R"({"faces": 1})"), assemble_output(obj, encoded));
  EXPECT_EQ(assemble_output(obj, encoded),
            write_mesh(obj, unit_meshes(obj), write_options(MeshFormat::kObj)).bytes);
}

// As the server runs a job (report embedded) and as the CLI does (not embedded): one encode each,
// and the same file apart from the report, which is the one embed_report returned.
TEST(JobWrite, EmbeddingTheReportEncodesNothingAgain) {
  const MeshDocument doc = read_mesh_file(test::shared_mesh("spot.draco.glb"));
  for (bool draco : {false, true}) {
    SCOPED_TRACE(draco ? "draco" : "float32");
    JobOptions job;
    job.remesh.method = RemeshMethod::kNone;
    job.write = write_options(MeshFormat::kGlb, draco, 16);

    EncodeCounter cli_encodes;
    job.encode = cli_encodes.fn();
    const JobResult cli = run_remesh_job([&] { return doc; }, job);

    EncodeCounter server_encodes;
    job.encode = server_encodes.fn();
    std::string embedded;
    job.embed_report = [&](const RunReport& draft) {
      embedded = json{{"faces", draft.output.faces},
                      {"timings", draft.timings_ms.size()},
                      {"bound_met", draft.bound_met}}
                     .dump();
      return embedded;
    };
    const JobResult server = run_remesh_job([&] { return doc; }, job);

    EXPECT_EQ(cli_encodes.bits.size(), 1u);
    EXPECT_EQ(server_encodes.bits, cli_encodes.bits) << "embedding the report encoded again";
    expect_same_apart_from_report(server.bytes, cli.bytes);
    json report;
    without_report(server.bytes, &report);
    EXPECT_EQ(report, json::parse(embedded));
    // The draft has read, repair, remesh, report, write and total; the returned report the same
    // names.
    EXPECT_EQ(report["timings"], 6);
    ASSERT_EQ(server.report.timings_ms.size(), 6u);
    EXPECT_EQ(server.report.timings_ms[4].first, "write");
    EXPECT_EQ(server.report.output.faces, cli.report.output.faces);
    EXPECT_EQ(server.report.encoding.position_bits, cli.report.encoding.position_bits);
  }
}

// A sphere that meets the angle bound, stored at too few bits: the job raises them 2 at a time,
// encoding each depth once, and embedding the report adds no encode.
TEST(JobWrite, EachRaisedBitDepthIsEncodedOnce) {
  const MeshDocument doc = document_of(icosphere(2));
  constexpr int kAsked = 4;
  JobOptions job;
  job.remesh.method = RemeshMethod::kNone;
  job.write = write_options(MeshFormat::kGlb, true, kAsked);
  job.measure_distance = false;

  EncodeCounter plain;
  job.encode = plain.fn();
  const JobResult cli = run_remesh_job([&] { return doc; }, job);
  ASSERT_TRUE(cli.report.bound_met) << "the sphere should meet the bound at some depth";
  const int final_bits = cli.report.encoding.position_bits;
  ASSERT_GT(final_bits, kAsked) << "the test needs a refinement";
  std::vector<int> expected;
  for (int bits = kAsked; bits <= final_bits; bits += 2) expected.push_back(bits);
  EXPECT_EQ(plain.bits, expected);

  EncodeCounter embedding;
  job.encode = embedding.fn();
  job.embed_report = [](const RunReport& draft) {
    return json{{"bits", draft.encoding.position_bits}}.dump();
  };
  const JobResult server = run_remesh_job([&] { return doc; }, job);
  EXPECT_EQ(embedding.bits, expected);
  expect_same_apart_from_report(server.bytes, cli.bytes);
  json report;
  without_report(server.bytes, &report);
  EXPECT_EQ(report["bits"], final_bits);
  // What a reader sees is the last encoding, which met the bound.
  EXPECT_TRUE(
      measure_quality(read_mesh_bytes(server.bytes, "sphere.glb").combined(), {}).bound_met());
}

// The server's re-encoding of a stored result: refined like a job, assembled once around the
// last encoding with the report it is given.
TEST(JobWrite, KeepingTheBoundAssemblesAroundTheLastEncoding) {
  const MeshDocument doc = document_of(icosphere(2));
  WriteOptions write = write_options(MeshFormat::kGlb, true, 4);
  write.report_json = R"({"stored": true})";
  QuantisationRefinement refinement;
  const WriteResult written =
      write_mesh_keeping_bound(doc, unit_meshes(doc), AngleBounds{}, write, &refinement);
  EXPECT_EQ(refinement.raised_from, 4);
  EXPECT_GT(write.draco_position_bits, 4);
  EXPECT_TRUE(measure_quality(written.decoded, {}).bound_met());
  // The same bytes as writing at the final depth directly, report included.
  EXPECT_TRUE(written.bytes == write_mesh(doc, unit_meshes(doc), write).bytes);
  json report;
  without_report(written.bytes, &report);
  EXPECT_EQ(report, json::parse(R"({"stored": true})"));
}

}  // namespace
}  // namespace nonobtuse
