// surface_distance between two different ~100k-face surfaces: an icosphere of
// 81,920 faces against a slightly wavy UV sphere of 99,500 faces. The budget is
// under 2 s per call on one core (Release); the point is to stay well under 1 s.
#include "geometry/aabb_tree.h"
#include "quality/surface_distance.h"

#include "../tests/core/fixtures.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using nonobtuse::TriangleMesh;
using nonobtuse::test::icosphere;

// Poles on z, `rings` latitude circles of `segments` vertices; radius wobbles by 1%.
TriangleMesh wavy_uv_sphere(uint32_t segments, uint32_t rings) {
  TriangleMesh m;
  m.positions.emplace_back(0, 0, 1);
  for (uint32_t r = 1; r <= rings; ++r) {
    const double theta = M_PI * r / (rings + 1);
    for (uint32_t s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      const double radius = 1 + 0.01 * std::sin(5 * theta) * std::cos(3 * phi);
      m.positions.emplace_back(radius * std::sin(theta) * std::cos(phi),
                               radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta));
    }
  }
  m.positions.emplace_back(0, 0, -1);
  const uint32_t south = static_cast<uint32_t>(m.positions.size() - 1);
  auto id = [segments](uint32_t r, uint32_t s) { return 1 + (r - 1) * segments + s % segments; };
  for (uint32_t s = 0; s < segments; ++s) {
    m.triangles.push_back({0, id(1, s), id(1, s + 1)});
    m.triangles.push_back({south, id(rings, s + 1), id(rings, s)});
  }
  for (uint32_t r = 1; r < rings; ++r) {
    for (uint32_t s = 0; s < segments; ++s) {
      m.triangles.push_back({id(r, s), id(r + 1, s), id(r + 1, s + 1)});
      m.triangles.push_back({id(r, s), id(r + 1, s + 1), id(r, s + 1)});
    }
  }
  return m;
}

const TriangleMesh& mesh_a() {
  static const TriangleMesh m = icosphere(6);  // 81,920 faces
  return m;
}
const TriangleMesh& mesh_b() {
  static const TriangleMesh m = wavy_uv_sphere(250, 199);  // 99,500 faces
  return m;
}

void report(benchmark::State& state, const nonobtuse::SurfaceDistance& d) {
  state.counters["faces_a"] = static_cast<double>(mesh_a().triangles.size());
  state.counters["faces_b"] = static_cast<double>(mesh_b().triangles.size());
  state.counters["samples"] = static_cast<double>(d.samples_a + d.samples_b);
  state.counters["hausdorff_pct"] = d.hausdorff_percent_bbox;
  state.counters["rms_pct"] = d.rms_percent_bbox;
}

void BM_SurfaceDistance(benchmark::State& state) {
  nonobtuse::SurfaceDistance d;
  for (auto _ : state) {
    d = nonobtuse::surface_distance(mesh_a(), mesh_b());
    benchmark::DoNotOptimize(d);
  }
  report(state, d);
}
BENCHMARK(BM_SurfaceDistance)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_SurfaceDistancePrebuiltTree(benchmark::State& state) {
  const nonobtuse::AabbTree tree_b(mesh_b());
  nonobtuse::SurfaceDistance d;
  for (auto _ : state) {
    d = nonobtuse::surface_distance(mesh_a(), mesh_b(), tree_b);
    benchmark::DoNotOptimize(d);
  }
  report(state, d);
}
BENCHMARK(BM_SurfaceDistancePrebuiltTree)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_AabbTreeBuild(benchmark::State& state) {
  for (auto _ : state) {
    nonobtuse::AabbTree tree(mesh_b());
    benchmark::DoNotOptimize(tree);
  }
}
BENCHMARK(BM_AabbTreeBuild)->Unit(benchmark::kMillisecond);

// Unbounded queries from random-order points: the cost without coherence.
void BM_AabbTreeUnboundedQuery(benchmark::State& state) {
  const nonobtuse::AabbTree tree(mesh_b());
  const auto& pos = mesh_a().positions;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.closest_point(pos[i]));
    i = (i + 7919) % pos.size();
  }
}
BENCHMARK(BM_AabbTreeUnboundedQuery);

}  // namespace
