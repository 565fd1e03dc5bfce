// What the glTF tests (test_gltf_read.cpp, test_gltf_write.cpp, test_bad_input.cpp) share: GLB
// bytes taken apart and put together by hand (independently of core/io), float32 rounding,
// triangle lists compared up to rotation, the check that a Draco-decoded mesh is its input within
// half a quantisation step, a scratch directory per test and the names of shared-model tests.
#pragma once

#include "io/mesh_writer.h"
#include "mesh/triangle_mesh.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace nonobtuse::test {

// The test name of a shared model parameter (test::kSharedModels): "stanford-bunny" gives
// "stanford_bunny".
std::string model_test_name(const testing::TestParamInfo<const char*>& info);

// A directory of its own for the running test, removed when the test ends.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// --- Khronos glTF-Validator (tests/tools/validate_gltf.mjs)

struct ValidatorReport {
  int errors = -1;
  int warnings = -1;
  std::string messages;  // the first errors, as JSON
};

// Runs the validator once over all `files`; one report per file, by path.
std::map<std::string, ValidatorReport> run_validator(const std::vector<std::string>& files);
// EXPECTs a report for `file` with no errors.
void expect_valid(const std::map<std::string, ValidatorReport>& reports, const std::string& file);

// --- GLB bytes

struct GlbParts {
  nlohmann::json doc;
  std::string bin;
};

// Splits a GLB written by a well-behaved tool into its JSON and BIN chunks (no checks: the bytes
// may be those of a shared file or of a hand-made document).
GlbParts split_glb(const std::string& bytes);
// The same for our writer's output, EXPECTing a well-formed container on the way: the magic,
// version 2, the total length, a JSON chunk first and a BIN chunk after it if there is one.
GlbParts split_glb_checked(const std::string& bytes);

// A GLB of `json_text` (padded with spaces) and `bin` (padded with zeros; no BIN chunk if empty).
// WriteOptions by field (designated initializers that skip report_json trip
// -Wmissing-field-initializers).
WriteOptions write_options(MeshFormat format, bool draco = false, int bits = 16);

std::string make_glb(const std::string& json_text, std::string bin);
std::string make_glb(const nlohmann::json& doc, std::string bin);

// Appends the bytes of `values` as T, in the machine's (little-endian) order.
template <typename T>
void append_values(std::string& bin, std::initializer_list<T> values) {
  for (T v : values) bin.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// --- float32 positions

// Through a volatile float: g++ 12.2 at -O2/-O3 (SLP vectorizer) folds a plain (double)(float)
// round trip of adjacent coordinates into a no-op, so `Vec3(float(x), float(y), float(z))`
// may come back unrounded.
double float_rounded(double x);
Vec3 rounded_to_float(const Vec3& p);

// --- triangles up to rotation

// Rotates a triangle so its smallest index comes first (keeps the winding).
Triangle canonical(Triangle t);
// Every triangle canonical, the list sorted.
std::vector<Triangle> canonical_sorted(std::vector<Triangle> tris);

// --- Draco-decoded meshes against their input

// For each point of `from`, the index of the point of `to` nearest to it among those within
// Chebyshev distance `tol`, or UINT32_MAX; `max_err` gets the largest such per-axis distance.
std::vector<uint32_t> match_points(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                                   double tol, double* max_err);

// The referenced vertices of `mesh` (float32-rounded) and the triangles renumbered onto them.
TriangleMesh referenced_float_copy(const TriangleMesh& mesh);

// Half of Draco's quantisation step: the encoder quantises all three axes over one cube whose
// side is the largest bbox extent, into 2^bits - 1 intervals; the decoded value is then stored
// as a float32, which adds up to a float ulp of the largest coordinate.
double half_step(const TriangleMesh& mesh, int bits);

// `decoded` is `reference` (referenced vertices only) with every vertex within half a
// quantisation step of a distinct reference vertex, matched one to one, and the same triangles
// with the same winding.
void expect_quantised_copy(const TriangleMesh& decoded, const TriangleMesh& reference, int bits);

// --- every index of a written document resolves

// EXPECTs every reference of `doc` (accessors, views, buffers, targets, Draco views, textures,
// images, materials, nodes, skins, animations, scenes) to name an existing object, and buffers
// and images of a .gltf (`is_glb` false) to be data URIs.
void expect_no_dangling_index(const nlohmann::json& doc, bool is_glb);

// --- a sphere with morph targets

struct MorphedSphere {
  TriangleMesh mesh;  // as stored: float32 positions (each unique: the sphere has no seam)
  // Per vertex, as stored (float32): target 0's POSITION and NORMAL deltas, target 1's POSITION.
  std::vector<Vec3> inflate, inflate_normal, lift;
  std::string glb;
};

// test::icosphere(levels) as a GLB with POSITION, NORMAL and two morph targets: "inflate" moves
// every vertex 0.1 along its normal and turns its normal (NORMAL deltas); "lift" raises the
// upper half (z > 0) by 0.3 z, as a sparse accessor without bufferView that lists only those
// vertices. mesh.weights [0.25, 0.5], mesh.extras.targetNames and node weights [0.5, 0.75].
MorphedSphere morphed_sphere(int levels);

}  // namespace nonobtuse::test
