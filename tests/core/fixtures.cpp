#include "fixtures.h"

#include "geometry/aabb_tree.h"
#include "io/mesh_document.h"
#include "remesh/isotropic_remeshing.h"
#include "test_paths.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace nonobtuse::test {

TriangleMesh torus(int n, int m, double R, double r) {
  TriangleMesh t;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, w = 2 * M_PI * j / m;
      t.positions.push_back({(R + r * std::cos(w)) * std::cos(u),
                             (R + r * std::cos(w)) * std::sin(u), r * std::sin(w)});
    }
  }
  auto at = [&](int i, int j) { return uint32_t((i % n) * m + j % m); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      t.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      t.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return t;
}

TriangleMesh icosphere(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  m.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto [it, inserted] =
          mid.try_emplace(std::minmax(a, b), static_cast<uint32_t>(m.positions.size()));
      if (inserted) m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      return it->second;
    };
    std::vector<Triangle> next;
    for (const Triangle& f : m.triangles) {
      const uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                     ca = midpoint(f[2], f[0]);
      next.insert(next.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    m.triangles = std::move(next);
  }
  for (Vec3& p : m.positions) p.normalize();
  return m;
}

TriangleMesh grid(int n, const std::function<Vec3(int, int)>& position,
                  const std::function<bool(int, int)>& long_diagonal) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.positions.push_back(position(i, j));
  }
  auto id = [n](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (long_diagonal(i, j)) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  }
  return m;
}

namespace {

std::function<Vec3(int, int)> square(int n, double size) {
  return [n, size](int i, int j) { return Vec3(size * i / n, size * j / n, 0.0); };
}

}  // namespace

TriangleMesh cube(int n) {
  TriangleMesh m;
  std::map<std::array<int, 3>, uint32_t> index;
  auto vertex = [&](std::array<int, 3> c) {
    auto [it, inserted] = index.try_emplace(c, static_cast<uint32_t>(m.positions.size()));
    if (inserted) m.positions.emplace_back(double(c[0]) / n, double(c[1]) / n, double(c[2]) / n);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // e_u x e_v = e_axis
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * n;
            c[u] = i + di;
            c[v] = j + dj;
            return vertex(c);
          };
          const uint32_t a = at(0, 0), b = at(1, 0), c = at(1, 1), d = at(0, 1);
          if (side == 1) {
            m.triangles.push_back({a, b, c});
            m.triangles.push_back({a, c, d});
          } else {
            m.triangles.push_back({a, c, b});
            m.triangles.push_back({a, d, c});
          }
        }
      }
    }
  }
  return m;
}

double peer_length(const MeshQuality& input, double scale) {
  const uint64_t faces = input.faces > 100000 ? 50000 : input.faces;
  return edge_length_for_faces(input.area, faces) * scale;
}

std::set<uint32_t> boundary_vertices(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> count;
  for (const Triangle& t : m.triangles) {
    for (int i = 0; i < 3; ++i) ++count[std::minmax(t[i], t[(i + 1) % 3])];
  }
  std::set<uint32_t> out;
  for (const auto& [e, n] : count) {
    if (n == 1) {
      out.insert(e.first);
      out.insert(e.second);
    }
  }
  return out;
}

std::string peer_case_name(std::string model, double scale) {
  std::replace(model.begin(), model.end(), '-', '_');
  return model + (scale == 1 ? "_L" : scale < 1 ? "_halfL" : "_2L");
}

TriangleMesh grid(int n, double size) {
  return grid(n, square(n, size), [](int, int) { return true; });
}

TriangleMesh alternating_grid(int n, double size) {
  return grid(n, square(n, size), [](int i, int j) { return (i + j) % 2 == 0; });
}

TriangleMesh sheared_grid(int n, double dx, double dy, double shear,
                          const std::function<bool(int, int)>& long_diagonal) {
  return grid(
      n, [=](int i, int j) { return Vec3(i * dx + j * shear, j * dy, 0.0); }, long_diagonal);
}

TriangleMesh fan(int n, double height) {
  TriangleMesh m;
  m.positions.emplace_back(0, 0, height);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    m.positions.emplace_back(std::cos(a), std::sin(a), 0);
  }
  for (int i = 1; i <= n; ++i) m.triangles.push_back({0, uint32_t(i), uint32_t(i % n + 1)});
  return m;
}

TriangleMesh translated(TriangleMesh m, const Vec3& t) {
  for (Vec3& p : m.positions) p += t;
  return m;
}

double farthest_vertex(const TriangleMesh& m, const TriangleMesh& surface) {
  const AabbTree tree(surface);
  double worst = 0;
  for (const Vec3& p : m.positions) worst = std::max(worst, tree.closest_point(p).sqr_distance);
  return std::sqrt(worst);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void spit(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

TriangleMesh read_shared_obj(const std::string& name) {
  return read_mesh_file(shared_mesh(name + ".obj")).combined();
}

std::optional<TriangleMesh> shared_obj_if_present(const std::string& name) {
  if (!std::filesystem::exists(shared_mesh(name + ".obj"))) return std::nullopt;
  return read_shared_obj(name);
}

}  // namespace nonobtuse::test
