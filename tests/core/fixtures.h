// What several test files (and bench/bench_surface_distance.cpp) share: procedural meshes with
// known geometry, whole-file reads and writes, and the shared meshes through the real reader.
// No gtest in here, so that the benchmark can link it too: failures throw.
#pragma once

#include "mesh/triangle_mesh.h"
#include "quality/mesh_quality.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace nonobtuse::test {

// --- procedural meshes

// The icosahedron with its 12 vertices on the unit sphere, each face split into four `levels`
// times (20 * 4^levels faces), every new vertex projected onto the sphere.
TriangleMesh icosphere(int levels);

// The torus around the z axis with tube centre radius R and tube radius r,
// n x m quads (around the axis, around the tube) split along a diagonal.
TriangleMesh torus(int n, int m, double R, double r);

// The unit cube [0, 1]^3 with n x n cells on each face, welded, outward oriented.
TriangleMesh cube(int n);

// (n+1)^2 vertices `position(i, j)`, i, j in [0, n], stored row by row (index j * (n+1) + i);
// cell (i, j) is split along the diagonal from (i, j) to (i+1, j+1) when `long_diagonal(i, j)`,
// else along the other one.
TriangleMesh grid(int n, const std::function<Vec3(int, int)>& position,
                  const std::function<bool(int, int)>& long_diagonal);

// n x n quads of the square [0, size]^2 at z = 0, each split along its (i, j)-(i+1, j+1) diagonal.
TriangleMesh grid(int n, double size);

// The same square, its cells split along alternating diagonals (so no vertex has an extreme
// valence).
TriangleMesh alternating_grid(int n, double size);

// Vertices at (i*dx + j*shear, j*dy, 0): rectangles, or parallelograms when sheared; cells split
// as `long_diagonal` says (see grid above).
TriangleMesh sheared_grid(int n, double dx, double dy, double shear,
                          const std::function<bool(int, int)>& long_diagonal);

// A one-ring fan: vertex 0 at (0, 0, height), vertices 1..n on the unit circle
// at z = 0 (vertex i at angle 2π (i - 1) / n), faces (0, i, i + 1) around it,
// facing +z when height >= 0. An open disk (a cone) with n >= 3 boundary edges.
TriangleMesh fan(int n, double height = 0);

// `m` with every position moved by `t`.
TriangleMesh translated(TriangleMesh m, const Vec3& t);

// The largest distance of a vertex of `m` (unreferenced ones included) from `surface`.
double farthest_vertex(const TriangleMesh& m, const TriangleMesh& surface);

// The PEERS protocol length for `input`'s area A and face count F (F = 50,000
// above 100k faces): sqrt(4A / (sqrt(3) F)), times `scale`.
double peer_length(const MeshQuality& input, double scale = 1);

// The vertices on boundary edges (edges of one face), in increasing order.
std::set<uint32_t> boundary_vertices(const TriangleMesh& m);

// A gtest name for a shared mesh at a multiple of the PEERS length:
// "stanford_bunny_L", "spot_halfL", "homer_2L".
std::string peer_case_name(std::string model, double scale);

// --- files

// The bytes of a file; throws std::runtime_error naming it when it cannot be read.
std::string slurp(const std::string& path);
// Writes `bytes` to a file; throws std::runtime_error naming it when that fails.
void spit(const std::filesystem::path& path, std::string_view bytes);

// --- the shared meshes (test_paths.h)

// `name`.obj of the shared meshes through the real reader (read_mesh_file, vertices in file
// order), all units as one mesh. Throws InputError when the file is missing or bad.
TriangleMesh read_shared_obj(const std::string& name);
// The same, or nullopt when the file is not there (for the tests that skip without it).
std::optional<TriangleMesh> shared_obj_if_present(const std::string& name);

}  // namespace nonobtuse::test
