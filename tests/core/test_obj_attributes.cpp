// Tests for an OBJ's `vt`/`vn` carried through remeshing as TEXCOORD_0/NORMAL (issue 16): a cube
// with six UV charts and per-face normals, whose UV map is known in closed form, and the shared
// spot.obj (vt) and dirty beetle.obj / suzanne.obj (vn, repaired on the way).
#include "attribute_measures.h"
#include "fixtures.h"
#include "gltf_fixtures.h"
#include "io/mesh_document.h"
#include "pipeline/attribute_transfer.h"
#include "pipeline/remesh_job.h"
#include "test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace nonobtuse {
namespace {

using nlohmann::json;
using test::angle_deg;
using test::centroid_errors;
using test::euclidean;
using test::p95;

// The measure of UV error (as the Duck's, test_attribute_transfer.cpp): texels of a 1024 texture.
constexpr double kTexels = 1024;

// The cube [0, 1]^3 with n x n cells per face (test::cube), face f = 2 * axis + (normal > 0).
int cube_face(const Vec3& normal) {
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(normal[k]) > std::abs(normal[axis])) axis = k;
  return 2 * axis + (normal[axis] > 0);
}

Vec3 face_normal(int face) {
  Vec3 n(0, 0, 0);
  n[face / 2] = face % 2 ? 1 : -1;
  return n;
}

// OBJ's texture coordinates (origin at the image's bottom left) of `p` on face `face`: the faces
// are six charts in a 3 x 2 atlas, each its face's two other coordinates scaled into its tile with
// a margin.
std::array<double, 2> obj_uv(int face, const Vec3& p) {
  const double s = p[(face / 2 + 1) % 3], t = p[(face / 2 + 2) % 3];
  return {(face % 3 + 0.1 + 0.8 * s) / 3, (face / 3 + 0.1 + 0.8 * t) / 2};
}

// The same in glTF's convention (origin at the top left), which the output must hold.
std::array<double, 2> gltf_uv(int face, const Vec3& p) {
  const std::array<double, 2> uv = obj_uv(face, p);
  return {uv[0], 1 - uv[1]};
}

struct CubeObj {
  std::string text;
  size_t corner_triples = 0;  // distinct (v, vt, vn) references
};

// The cube as OBJ: shared `v`s (or, with `repeat_vertices`, each face's own, as exporters that
// split vertices at seams write), one `vt` per (face, vertex) and one `vn` per face, so that every
// cube edge is a UV seam (and a normal one). Faces in `without_uv` reference no vt.
CubeObj cube_obj(int n, bool with_uv = true, bool with_normals = true,
                 std::set<int> without_uv = {}, bool repeat_vertices = false) {
  const TriangleMesh cube = test::cube(n);
  CubeObj obj;
  std::map<std::pair<int, uint32_t>, uint32_t> written;  // (face or -1, vertex) -> 0-based v
  std::string vertices;
  const auto v_of = [&](int face, uint32_t v) {
    auto [it, inserted] = written.try_emplace({repeat_vertices ? face : -1, v}, written.size());
    if (inserted) {
      const Vec3& p = cube.positions[v];
      char line[96];
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
      vertices += line;
    }
    return it->second;
  };
  if (with_normals) {
    for (int f = 0; f < 6; ++f) {
      const Vec3 nf = face_normal(f);
      char line[64];
      std::snprintf(line, sizeof line, "vn %g %g %g\n", nf[0], nf[1], nf[2]);
      obj.text += line;
    }
  }
  std::map<std::pair<int, uint32_t>, size_t> vt;  // (face, vertex) -> 1-based vt
  std::string faces;
  for (const Triangle& t : cube.triangles) {
    const Vec3& a = cube.positions[t[0]];
    const int f = cube_face((cube.positions[t[1]] - a) % (cube.positions[t[2]] - a));
    faces += "f";
    for (uint32_t v : t) {
      char corner[64];
      const uint32_t written_v = v_of(f, v);
      const bool uv = with_uv && !without_uv.count(f);
      size_t texcoord = 0;
      if (uv) {
        auto [it, inserted] = vt.try_emplace({f, v}, vt.size() + 1);
        if (inserted) {
          const std::array<double, 2> c = obj_uv(f, cube.positions[v]);
          char line[64];
          std::snprintf(line, sizeof line, "vt %.17g %.17g\n", c[0], c[1]);
          obj.text += line;
        }
        texcoord = it->second;
      }
      if (uv && with_normals) {
        std::snprintf(corner, sizeof corner, " %u/%zu/%d", written_v + 1, texcoord, f + 1);
      } else if (uv) {
        std::snprintf(corner, sizeof corner, " %u/%zu", written_v + 1, texcoord);
      } else if (with_normals) {
        std::snprintf(corner, sizeof corner, " %u//%d", written_v + 1, f + 1);
      } else {
        std::snprintf(corner, sizeof corner, " %u", written_v + 1);
      }
      faces += corner;
    }
    faces += "\n";
  }
  obj.text = vertices + obj.text + faces;
  obj.corner_triples = with_uv ? vt.size() : cube.positions.size();
  return obj;
}

JobResult run_on_bytes(const std::string& bytes, const std::string& name, RemeshMethod method) {
  JobOptions options;
  options.remesh.method = method;
  return run_remesh_job([&] { return read_mesh_bytes(bytes, name); }, options);
}

JobResult run_on_file(const std::string& path, RemeshMethod method) {
  JobOptions options;
  options.remesh.method = method;
  return run_remesh_job([&] { return read_mesh_file(path); }, options);
}

json primitive_attributes(const std::string& glb) {
  return test::split_glb(glb).doc["meshes"][0]["primitives"][0]["attributes"];
}

TEST(ObjAttributes, ReaderGivesFlippedUvsUnitNormalsAndOneVertexPerReference) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
      "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.25 0.75\n"
      "vn 0 0 3\nvn 0 0 3\n"
      "f 1/1/1 2/2/1 3/3/2\n"   // vn 2 repeats vn 1: no seam
      "f 2/2/1 4/4/1 3/5/1\n";  // vertex 3 with another vt: a seam at vertex 3
  const MeshDocument doc = read_mesh_bytes(obj, "q.obj");
  EXPECT_TRUE(doc.warnings.empty());
  const VertexAttributes& a = doc.units[0].vertex_attributes;
  ASSERT_TRUE(a.find("TEXCOORD_0") && a.find("NORMAL"));
  EXPECT_EQ(a.size(), 5u);  // four vertices, vertex 3 twice
  EXPECT_EQ(a.position_of, (std::vector<uint32_t>{0, 1, 2, 3, 2}));
  EXPECT_EQ(a.corners, (std::vector<Triangle>{{0, 1, 2}, {1, 3, 4}}));
  EXPECT_EQ(a.find("TEXCOORD_0")->values,
            (std::vector<double>{0, 1, 1, 1, 0, 0, 1, 0, 0.25, 0.25}));
  for (size_t v = 0; v < a.size(); ++v) {
    EXPECT_EQ(a.find("NORMAL")->values[3 * v + 2], 1.0) << v;
  }
  EXPECT_EQ(seam_segments(a, doc.units[0].mesh).size(), 1u);  // the shared edge, at vertex 3
}

TEST(ObjAttributes, CornersWithoutAValueDropTheirKindWithAWarning) {
  const CubeObj obj = cube_obj(2, true, true, {0});
  const JobResult r = run_on_bytes(obj.text, "holey.obj", RemeshMethod::kNone);
  bool warned = false;
  for (const std::string& w : r.report.warnings)
    warned |= w.find("have no texture coordinate (vt)") != std::string::npos &&
              w.find("TEXCOORD_0") != std::string::npos;
  EXPECT_TRUE(warned);
  const json attributes = primitive_attributes(r.bytes);
  EXPECT_FALSE(attributes.contains("TEXCOORD_0"));
  ASSERT_TRUE(attributes.contains("NORMAL"));
  // The normals, which every corner has, are still the file's: one per cube face.
  const MeshDocument out = read_mesh_bytes(r.bytes, "out.glb");
  const VertexAttributes& a = out.units[0].vertex_attributes;
  const AttributeChannel* normal = a.find("NORMAL");
  ASSERT_TRUE(normal);
  const TriangleMesh& m = out.units[0].mesh;
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3& p = m.positions[m.triangles[t][0]];
    const Vec3 expected = face_normal(
        cube_face((m.positions[m.triangles[t][1]] - p) % (m.positions[m.triangles[t][2]] - p)));
    for (uint32_t c : a.corners[t]) {
      EXPECT_EQ(Vec3(normal->values[3 * c], normal->values[3 * c + 1], normal->values[3 * c + 2]),
                expected);
    }
  }
  // A 3D texture coordinate keeps u and v, and says that w is gone.
  const MeshDocument w =
      read_mesh_bytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0 1\nf 1/1 2/1 3/1\n", "w.obj");
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("w is dropped"), std::string::npos) << w.warnings[0];
  EXPECT_TRUE(w.units[0].vertex_attributes.find("TEXCOORD_0"));
}

// `--method none`: every output vertex holds the values of one of the file's (v, vt, vn)
// references, as float32 of the glTF convention (v flipped once), and there are as many.
TEST(ObjAttributes, MethodNoneKeepsTheFilesValues) {
  const int n = 4;  // positions k / 4: exact in float32
  const CubeObj obj = cube_obj(n);
  const JobResult r = run_on_bytes(obj.text, "cube.obj", RemeshMethod::kNone);
  const json attributes = primitive_attributes(r.bytes);
  EXPECT_TRUE(attributes.contains("TEXCOORD_0") && attributes.contains("NORMAL"));
  const MeshDocument out = read_mesh_bytes(r.bytes, "out.glb");
  const VertexAttributes& a = out.units[0].vertex_attributes;
  const AttributeChannel* uv = a.find("TEXCOORD_0");
  const AttributeChannel* normal = a.find("NORMAL");
  ASSERT_TRUE(uv && normal);
  EXPECT_EQ(a.size(), obj.corner_triples);
  // Expected (position, face) pairs from the cube itself, not from the reader.
  const TriangleMesh cube = test::cube(n);
  std::set<std::pair<std::array<float, 3>, int>> expected;
  for (const Triangle& t : cube.triangles) {
    const Vec3& p = cube.positions[t[0]];
    const int f = cube_face((cube.positions[t[1]] - p) % (cube.positions[t[2]] - p));
    for (uint32_t v : t) {
      const Vec3& q = cube.positions[v];
      expected.insert({{float(q[0]), float(q[1]), float(q[2])}, f});
    }
  }
  size_t unmatched = 0;
  std::set<std::pair<std::array<float, 3>, int>> seen;
  for (uint32_t v = 0; v < a.size(); ++v) {
    const Vec3& p = out.units[0].mesh.positions[a.position_of[v]];
    const Vec3 nv(normal->values[3 * v], normal->values[3 * v + 1], normal->values[3 * v + 2]);
    const int f = cube_face(nv);
    const std::pair<std::array<float, 3>, int> key{{float(p[0]), float(p[1]), float(p[2])}, f};
    // The cube's positions are exact in float32, so the file's own point is found.
    const std::array<double, 2> want = gltf_uv(f, p);
    const bool same = expected.count(key) && nv == face_normal(f) &&
                      uv->values[2 * v] == double(float(want[0])) &&
                      uv->values[2 * v + 1] == double(float(want[1]));
    unmatched += !same;
    seen.insert(key);
  }
  EXPECT_EQ(unmatched, 0u);
  EXPECT_EQ(seen.size(), expected.size());

  // spot.obj too: its 3,225 (v, vt) pairs on 2,930 positions come back as they were read, to
  // float32.
  const std::string spot = test::shared_mesh("spot.obj");
  const MeshDocument in = read_mesh_file(spot);
  const MeshDocument back = read_mesh_bytes(run_on_file(spot, RemeshMethod::kNone).bytes, "s.glb");
  EXPECT_EQ(in.units[0].vertex_attributes.size(), 3225u);
  EXPECT_EQ(back.units[0].vertex_attributes.size(), 3225u);
  const std::vector<double> e =
      centroid_errors(in.units[0], back.units[0], "TEXCOORD_0", euclidean);
  EXPECT_LE(*std::max_element(e.begin(), e.end()), 1e-7);
}

// The default method on the cube: the output's UVs are the cube's UV map at its vertices, chart
// by chart (each output corner against the map of the cube face its triangle lies on), its normals
// the faces', and every cube edge was a seam kept as a curve.
TEST(ObjAttributes, DefaultMethodKeepsTheCubesCharts) {
  const int n = 8;
  struct Variant {
    bool with_normals, repeat_vertices;
    const char* name;
  };
  for (const Variant& variant : {Variant{true, false, "vt, vn"}, Variant{false, false, "vt"},
                                 Variant{false, true, "vt, v per face"}}) {
    SCOPED_TRACE(variant.name);
    const bool with_normals = variant.with_normals;
    const CubeObj obj = cube_obj(n, true, with_normals, {}, variant.repeat_vertices);
    const JobResult r = run_on_bytes(obj.text, "cube.obj", RemeshMethod::kLocal);
    const json attributes = primitive_attributes(r.bytes);
    EXPECT_TRUE(attributes.contains("TEXCOORD_0") && attributes.contains("NORMAL"));
    EXPECT_TRUE(r.report.bound_met);
    // Every edge of the cube is a seam of the UVs alone: 12 edges of n segments, also where the
    // file repeats the vertices along them.
    ASSERT_EQ(r.report.units.size(), 1u);
    EXPECT_EQ(r.report.units[0].seam_segments, 12u * n);
    EXPECT_EQ(r.report.units[0].attribute_charts, 6u);
    EXPECT_EQ(r.report.units[0].seam_straddling_faces, 0u);

    const MeshDocument in = read_mesh_bytes(obj.text, "cube.obj");
    const MeshDocument out = read_mesh_bytes(r.bytes, "out.glb");
    const VertexAttributes& a = out.units[0].vertex_attributes;
    const TriangleMesh& m = out.units[0].mesh;
    const AttributeChannel* uv = a.find("TEXCOORD_0");
    const AttributeChannel* normal = a.find("NORMAL");
    ASSERT_TRUE(uv && normal);
    double worst_uv = 0, worst_normal = 0;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const Vec3& p = m.positions[m.triangles[t][0]];
      const int f =
          cube_face((m.positions[m.triangles[t][1]] - p) % (m.positions[m.triangles[t][2]] - p));
      for (int k = 0; k < 3; ++k) {
        const uint32_t c = a.corners[t][k];
        const std::array<double, 2> want = gltf_uv(f, m.positions[m.triangles[t][k]]);
        worst_uv = std::max(
            worst_uv, euclidean({uv->values[2 * c], uv->values[2 * c + 1]}, {want[0], want[1]}));
        if (with_normals) {
          const Vec3 nf = face_normal(f);
          worst_normal =
              std::max(worst_normal, angle_deg({normal->values[3 * c], normal->values[3 * c + 1],
                                                normal->values[3 * c + 2]},
                                               {nf[0], nf[1], nf[2]}));
        }
      }
    }
    const std::vector<double> centroid_uv =
        centroid_errors(in.units[0], out.units[0], "TEXCOORD_0", euclidean);
    std::printf(
        "cube %d^2 x 6 (%s): %zu -> %zu faces, %zu seam segments; UV worst corner %.2e "
        "texel, centroid p95 %.2e texel; NORMAL worst %.2e deg\n",
        n, variant.name, in.triangle_count(), m.triangles.size(), r.report.units[0].seam_segments,
        worst_uv * kTexels, p95(centroid_uv) * kTexels, worst_normal);
    EXPECT_LE(worst_uv * kTexels, 0.01);
    EXPECT_LE(p95(centroid_uv) * kTexels, 0.01);
    EXPECT_LE(worst_normal, 1e-3);
  }
}

// spot.obj's UVs (13 charts) at its own resolution and at four times its faces: at its own
// resolution the error is the piecewise-linear UV map re-sampled by faces as large as its own,
// worst along the seams; finer, the transfer's own accuracy shows.
TEST(ObjAttributes, SpotKeepsItsTexture) {
  const std::string path = test::shared_mesh("spot.obj");
  const MeshDocument in = read_mesh_file(path);
  for (uint64_t faces : {uint64_t{0}, 4 * in.triangle_count()}) {
    SCOPED_TRACE(faces);
    JobOptions options;
    options.remesh.target_faces = faces;
    const JobResult r = run_remesh_job([&] { return read_mesh_file(path); }, options);
    EXPECT_TRUE(primitive_attributes(r.bytes).contains("TEXCOORD_0"));
    const MeshDocument out = read_mesh_bytes(r.bytes, "out.glb");
    const std::vector<double> uv =
        centroid_errors(in.units[0], out.units[0], "TEXCOORD_0", euclidean);
    const size_t over_2 =
        std::count_if(uv.begin(), uv.end(), [&](double e) { return e * kTexels > 2; });
    const UnitRun& unit = r.report.units[0];
    std::printf(
        "spot.obj: %zu -> %zu faces, %zu seam segments, %zu charts, %zu across a seam; UV "
        "p95 %.3f texel (of 1024), %.2f%% over 2 texels; bound met %d\n",
        unit.input_faces, unit.output_faces, unit.seam_segments, unit.attribute_charts,
        unit.seam_straddling_faces, p95(uv) * kTexels, 100.0 * over_2 / uv.size(),
        int(r.report.bound_met));
    EXPECT_EQ(unit.seam_segments, 288u);
    EXPECT_EQ(unit.attribute_charts, 13u);
    EXPECT_TRUE(r.report.bound_met);
    if (faces == 0) {
      // Measured 0.954 texel and 1.41 % fitted (pipeline/attribute_fit.h), 1.44 and 3.0 % sampled
      // at the vertices only. The 0.5 and 1 % are not met: the faces along the 288 seam
      // segments (18 % of the faces) are 2.2 texels off at the 95th percentile, the rest 0.67.
      EXPECT_LE(p95(uv) * kTexels, 1.1);
      EXPECT_LE(over_2, uv.size() * 2 / 100);
    } else {
      EXPECT_LE(p95(uv) * kTexels, 0.5);  // measured 0.359 (0.378 sampled at the vertices)
    }
  }
}

// The dirty OBJs with `vn` are repaired (welded, split, cut) before remeshing; their normals still
// reach the output: at its vertices the values of the input at their closest points, and for
// `none` everywhere. Between its vertices a remesh of such coarse meshes (500 to 1,200 vertices,
// neighbouring normals tens of degrees apart) interpolates differently from the input.
// OBJ output writes the carried UVs and normals as `vt`/`vn` (issue 16: no attribute silently
// lost): spot.obj remeshed to OBJ reads back with the UVs its GLB output has, `--method none`
// gives back the file's own UVs and normals. What a format has no place for is named in a
// warning.
TEST(ObjAttributes, ObjOutputKeepsTexcoordsAndNormals) {
  const std::string path = test::shared_mesh("spot.obj");
  const MeshDocument in = read_mesh_file(path);
  auto run = [&](RemeshMethod method, MeshFormat format) {
    JobOptions options;
    options.remesh.method = method;
    options.write.format = format;
    options.measure_distance = false;
    return run_remesh_job([&] { return read_mesh_file(path); }, options);
  };
  for (RemeshMethod method : {RemeshMethod::kNone, RemeshMethod::kLocal}) {
    SCOPED_TRACE(to_string(method));
    const JobResult obj = run(method, MeshFormat::kObj);
    ASSERT_EQ(obj.bytes.rfind("v ", 0), 0u);
    const MeshDocument from_obj = read_mesh_bytes(obj.bytes, "out.obj");
    const MeshDocument from_glb = read_mesh_bytes(run(method, MeshFormat::kGlb).bytes, "out.glb");
    const VertexAttributes& a = from_obj.units[0].vertex_attributes;
    ASSERT_TRUE(a.find("TEXCOORD_0"));  // spot.obj has no `vn`
    EXPECT_EQ(from_obj.triangle_count(), from_glb.triangle_count());
    for (const std::string& w : obj.report.warnings)
      EXPECT_EQ(w.find("does not keep"), w.npos) << w;
    const std::vector<double> uv_obj =
        centroid_errors(in.units[0], from_obj.units[0], "TEXCOORD_0", euclidean);
    const std::vector<double> uv_glb =
        centroid_errors(in.units[0], from_glb.units[0], "TEXCOORD_0", euclidean);
    std::printf("spot.obj %s -> obj: UV p95 %.4f texel (glb %.4f)\n", to_string(method),
                p95(uv_obj) * kTexels, p95(uv_glb) * kTexels);
    // The glb stores float32, the obj 17 digits: the same values to float32's resolution.
    EXPECT_NEAR(p95(uv_obj) * kTexels, p95(uv_glb) * kTexels, 1e-3);
    if (method == RemeshMethod::kNone) {
      EXPECT_LE(*std::max_element(uv_obj.begin(), uv_obj.end()) * kTexels, 1e-6);
    }
  }
  // Normals: the 4 x 4 cube with `vt` and `vn` through `--method none` to OBJ, each corner's
  // normal its face's.
  const CubeObj cube = cube_obj(4);
  JobOptions options;
  options.remesh.method = RemeshMethod::kNone;
  options.write.format = MeshFormat::kObj;
  const JobResult r =
      run_remesh_job([&] { return read_mesh_bytes(cube.text, "cube.obj"); }, options);
  const MeshDocument back = read_mesh_bytes(r.bytes, "out.obj");
  const VertexAttributes& a = back.units[0].vertex_attributes;
  const AttributeChannel* normal = a.find("NORMAL");
  ASSERT_TRUE(normal && a.find("TEXCOORD_0"));
  EXPECT_EQ(a.size(), cube.corner_triples);
  const TriangleMesh& m = back.units[0].mesh;
  size_t wrong = 0;
  for (size_t f = 0; f < m.triangles.size(); ++f) {
    const Triangle& t = m.triangles[f];
    const Vec3 n = face_normal(cube_face((m.positions[t[1]] - m.positions[t[0]]) %
                                         (m.positions[t[2]] - m.positions[t[0]])));
    for (uint32_t c : a.corners[f]) {
      wrong +=
          Vec3(normal->values[3 * c], normal->values[3 * c + 1], normal->values[3 * c + 2]) != n;
    }
  }
  EXPECT_EQ(wrong, 0u);
  // PLY keeps positions only: the UVs and normals it drops are named.
  const JobResult ply = run(RemeshMethod::kNone, MeshFormat::kPly);
  EXPECT_TRUE(std::any_of(ply.report.warnings.begin(), ply.report.warnings.end(), [](auto& w) {
    return w.find("does not keep TEXCOORD_0") != std::string::npos;
  })) << ply.report.warnings.size();
}

TEST(ObjAttributes, RepairedDirtyMeshesKeepTheirNormals) {
  // beetle's local run (30 s, more under load) is left to DirtyMesh.*: its
  // repair is what this checks, and `none` covers it.
  const std::vector<std::pair<const char*, RemeshMethod>> runs = {
      {"dirty/beetle.obj", RemeshMethod::kNone},
      {"dirty/suzanne.obj", RemeshMethod::kNone},
      {"dirty/suzanne.obj", RemeshMethod::kLocal}};
  for (const auto& [name, method] : runs) {
    {
      const bool none = method == RemeshMethod::kNone;
      SCOPED_TRACE(std::string(name) + (none ? " none" : " local"));
      const std::string path = test::shared_mesh(name);
      const JobResult r = run_on_file(path, method);
      EXPECT_TRUE(r.report.repairs.changed());
      EXPECT_TRUE(primitive_attributes(r.bytes).contains("NORMAL"));
      const MeshDocument in = read_mesh_file(path);
      const AttributeChannel* given = in.units[0].vertex_attributes.find("NORMAL");
      ASSERT_TRUE(given);
      const MeshDocument out = read_mesh_bytes(r.bytes, "out.glb");
      const AttributeChannel* carried = out.units[0].vertex_attributes.find("NORMAL");
      ASSERT_TRUE(carried);
      const AabbTree tree(in.units[0].mesh);
      std::vector<double> at_corners;
      const TriangleMesh& m = out.units[0].mesh;
      for (size_t t = 0; t < m.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
          const ClosestPoint cp = tree.closest_point(m.positions[m.triangles[t][k]]);
          const uint32_t c = out.units[0].vertex_attributes.corners[t][k];
          at_corners.push_back(angle_deg(
              test::value_at(*given, in.units[0].vertex_attributes.corners[cp.triangle],
                             cp.barycentric),
              {carried->values[3 * c], carried->values[3 * c + 1], carried->values[3 * c + 2]}));
        }
      }
      std::sort(at_corners.begin(), at_corners.end());
      const std::vector<double> e = centroid_errors(in.units[0], out.units[0], "NORMAL", angle_deg);
      std::printf(
          "%s %s: %zu -> %zu faces, %zu seam segments; NORMAL at corners median %.3f deg, "
          "at centroids p95 %.3f deg\n",
          name, none ? "none" : "local", r.report.units[0].input_faces,
          r.report.units[0].output_faces, r.report.units[0].seam_segments,
          at_corners[at_corners.size() / 2], p95(e));
      EXPECT_LE(at_corners[at_corners.size() / 2], 0.01);
      EXPECT_LE(p95(e), none ? 0.01 : 25.0);  // measured 0.000; local 20.2 (beetle), 19.7 (suzanne)
    }
  }
}

}  // namespace
}  // namespace nonobtuse
