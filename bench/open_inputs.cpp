#include "open_inputs.h"

#include "io/obj_format.h"
#include "mesh/triangle_mesh.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

namespace nonobtuse::bench {
namespace {

// A deterministic jitter in [-0.5, 0.5) (xorshift), the same on every machine.
class Jitter {
 public:
  double operator()() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return double(state_ >> 11) / double(uint64_t(1) << 53) - 0.5;
  }

 private:
  uint64_t state_ = 0x9e3779b97f4a7c15ull;
};

// An n x m grid over (u, v) in [0, 1]^2 with alternating diagonals, interior
// parameters jittered by `jitter` cells (a scan's irregular sampling, and
// obtuse triangles to remesh); `wrap_u` welds u = 1 onto u = 0 (a tube).
TriangleMesh sheet(int n, int m, const std::function<Vec3(double, double)>& at, double jitter,
                   bool wrap_u = false) {
  Jitter random;
  TriangleMesh mesh;
  const int columns = wrap_u ? n : n + 1;
  for (int j = 0; j <= m; ++j) {
    for (int i = 0; i < columns; ++i) {
      double u = double(i) / n, v = double(j) / m;
      const bool inner_u = wrap_u || (i > 0 && i < n);
      if (jitter > 0 && inner_u && j > 0 && j < m) {
        u += jitter * random() / n;
        v += jitter * random() / m;
      }
      mesh.positions.push_back(at(u, v));
    }
  }
  const auto index = [&](int i, int j) { return uint32_t(j * columns + (i % columns)); };
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) {
      const uint32_t a = index(i, j), b = index(i + 1, j), c = index(i, j + 1),
                     d = index(i + 1, j + 1);
      if ((i + j) % 2) {
        mesh.triangles.push_back({a, b, d});
        mesh.triangles.push_back({a, d, c});
      } else {
        mesh.triangles.push_back({a, b, c});
        mesh.triangles.push_back({b, d, c});
      }
    }
  }
  return mesh;
}

void write(const std::filesystem::path& path, const TriangleMesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  out << write_obj(mesh);
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

std::vector<std::filesystem::path> write_open_inputs(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  struct Input {
    const char* name;
    TriangleMesh mesh;
  };
  const Input inputs[] = {
      // A relief scan: a height field with a straight border and four corners.
      {"open-relief", sheet(
                          62, 48,
                          [](double u, double v) {
                            return Vec3(u, 0.8 * v,
                                        0.06 * std::sin(7 * u) * std::cos(5 * v) +
                                            0.02 * std::sin(23 * u + 3 * v));
                          },
                          0.6)},
      // Two bumps on a flat sheet: flat border rows, where the bound jams most.
      {"open-bump",
       sheet(
           60, 60,
           [](double u, double v) {
             const double x = u - 0.5, y = v - 0.5;
             return Vec3(
                 u, v,
                 0.15 * std::exp(-(x * x + y * y) / 0.02) +
                     0.05 * std::exp(-((x - 0.25) * (x - 0.25) + (y + 0.2) * (y + 0.2)) / 0.005));
           },
           0.6)},
      // A draped cloth, 115k faces: one boundary loop, folds.
      {"open-cloth", sheet(
                         240, 240,
                         [](double u, double v) {
                           const double x = 2 * u - 1, y = 2 * v - 1, r2 = x * x + y * y;
                           return Vec3(x, y,
                                       -0.5 * r2 + 0.08 * std::sin(9 * std::atan2(y, x)) * r2 +
                                           0.02 * std::sin(13 * x + 7 * y));
                         },
                         0.5)},
      // A bowl with a hole at its bottom: two boundary loops of different size.
      {"open-bowl", sheet(
                        64, 24,
                        [](double u, double v) {
                          const double t = 2 * M_PI * u, p = 0.5 * M_PI * (0.15 + 0.85 * v);
                          return Vec3(std::cos(t) * std::sin(p), std::sin(t) * std::sin(p),
                                      -std::cos(p));
                        },
                        0.5, true)},
      // An open tube: two boundary loops.
      {"open-tube", sheet(
                        60, 40,
                        [](double u, double v) {
                          const double t = 2 * M_PI * u;
                          return Vec3(std::cos(t), std::sin(t), 2 * v);
                        },
                        0.5, true)},
  };
  std::vector<std::filesystem::path> paths;
  for (const Input& input : inputs) {
    paths.push_back(dir / (std::string(input.name) + ".obj"));
    write(paths.back(), input.mesh);
  }
  return paths;
}

}  // namespace nonobtuse::bench
