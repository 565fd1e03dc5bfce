#include "mesh/ring_sweep.h"

#include <algorithm>
#include <numeric>

namespace nonobtuse {

Parallelism ring_sweep_levels(const TriMesh& mesh, const std::vector<uint32_t>& order,
                              Parallelism parallelism, size_t min_level_size,
                              std::vector<uint32_t>& items, std::vector<size_t>& level_begin) {
  auto in_order = [&] {
    items.resize(order.size());
    std::iota(items.begin(), items.end(), 0u);
    level_begin = {0, order.size()};
    return Parallelism{.threads = 1};
  };
  if (parallelism.resolved() <= 1) return in_order();
  constexpr uint32_t kNone = UINT32_MAX;
  std::vector<uint32_t> rank(mesh.n_vertices(), kNone), level(order.size(), 0);
  uint32_t levels = 0;
  for (uint32_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = i;
    uint32_t l = 0;
    for (auto w : mesh.vv_range(TriMesh::VertexHandle(int(order[i])))) {
      const uint32_t j = rank[w.idx()];
      if (j != kNone && j < i) l = std::max(l, level[j] + 1);
    }
    level[i] = l;
    levels = std::max(levels, l + 1);
  }
  if (order.size() < min_level_size * levels) return in_order();
  level_begin.assign(size_t(levels) + 1, 0);
  for (uint32_t l : level) ++level_begin[l + 1];
  for (size_t l = 0; l < levels; ++l) level_begin[l + 1] += level_begin[l];
  items.resize(order.size());
  std::vector<size_t> fill(level_begin.begin(), level_begin.end() - 1);
  for (uint32_t i = 0; i < order.size(); ++i) items[fill[level[i]]++] = i;
  return parallelism;
}

}  // namespace nonobtuse
