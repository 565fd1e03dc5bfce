#include "remesh/guaranteed/grid_components.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace nonobtuse {
namespace {

constexpr int32_t kNone = -1;

struct Sample {
  int i, j, k;
};

Sample sample_of(const VoxelGrid& g, size_t s) {
  const int i = int(s % size_t(g.dims[0]));
  const size_t rest = s / size_t(g.dims[0]);
  return {i, int(rest % size_t(g.dims[1])), int(rest / size_t(g.dims[1]))};
}

// Calls f(neighbour index) for the neighbours of s on the grid across faces
// (6) or, with `edges`, also across cube edges (18).
template <class F>
void for_neighbours(const VoxelGrid& g, size_t s, bool edges, F&& f) {
  const Sample p = sample_of(g, s);
  for (int dk = -1; dk <= 1; ++dk) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int steps = std::abs(di) + std::abs(dj) + std::abs(dk);
        if (steps == 0 || steps > (edges ? 2 : 1)) continue;
        if (!g.in_range(p.i + di, p.j + dj, p.k + dk)) continue;
        f(g.index(p.i + di, p.j + dj, p.k + dk));
      }
    }
  }
}

bool on_grid_boundary(const VoxelGrid& g, size_t s) {
  const Sample p = sample_of(g, s);
  return p.i == 0 || p.j == 0 || p.k == 0 || p.i == g.dims[0] - 1 || p.j == g.dims[1] - 1 ||
         p.k == g.dims[2] - 1;
}

// Components of the samples as the midpoint surface separates them: inside
// ones joined across faces only (the table cuts each inside corner of an
// ambiguous face off on its own), outside ones across faces and the
// diagonals of faces (18-connected; across a cube's body diagonal the table
// cuts both corners off). One label per sample for both sides.
struct Components {
  std::vector<int32_t> label;             // per sample
  std::vector<size_t> size, seed;         // per component
  std::vector<uint8_t> inside, exterior;  // per component; exterior: touches the grid's boundary
};

Components label_components(const VoxelGrid& g) {
  Components c;
  c.label.assign(g.inside.size(), kNone);
  // Breadth first: the queue holds a front of the region, not all of it.
  std::vector<size_t> queue;
  for (size_t s = 0; s < g.inside.size(); ++s) {
    if (c.label[s] != kNone) continue;
    const bool inside = g.inside[s] != 0;
    const int32_t id = int32_t(c.size.size());
    size_t n = 0;
    bool exterior = false;
    c.label[s] = id;
    queue.assign(1, s);
    for (size_t head = 0; head < queue.size(); ++head) {
      const size_t t = queue[head];
      ++n;
      exterior = exterior || on_grid_boundary(g, t);
      for_neighbours(g, t, !inside, [&](size_t u) {
        if ((g.inside[u] != 0) == inside && c.label[u] == kNone) {
          c.label[u] = id;
          queue.push_back(u);
        }
      });
      // Drop the visited part now and then: the front stays small.
      if (head > 4096 && head * 2 > queue.size()) {
        queue.erase(queue.begin(), queue.begin() + long(head) + 1);
        head = size_t(-1);
      }
    }
    c.size.push_back(n);
    c.seed.push_back(s);
    c.inside.push_back(inside ? 1 : 0);
    c.exterior.push_back(exterior ? 1 : 0);
  }
  return c;
}

std::vector<size_t> members(const VoxelGrid& g, const Components& c, int32_t id) {
  const bool edges = !c.inside[size_t(id)];
  std::vector<size_t> out{c.seed[size_t(id)]};
  std::unordered_set<size_t> seen{out.front()};
  for (size_t head = 0; head < out.size(); ++head) {
    for_neighbours(g, out[head], edges, [&](size_t u) {
      if (c.label[u] == id && seen.insert(u).second) out.push_back(u);
    });
  }
  return out;
}

// The cheapest chain of at most `max_chain` samples on the other side of
// `from`'s (each step to a neighbour: 6 for pieces, 18 for voids) that ends
// next to a sample `reached` accepts; a step costs 1 plus its sample's
// distance to the input in cells, so the chain follows the input (the thin
// part a piece belongs to, the thin lid over a void). Empty if none.
template <class Reached>
std::vector<size_t> cheapest_chain(const VoxelGrid& g, const AabbTree& tree,
                                   const std::vector<size_t>& from, bool edges, int max_chain,
                                   Reached&& reached) {
  const uint8_t medium = g.inside[from.front()] ? 0 : 1;
  std::unordered_map<size_t, double> distance_cells;
  auto cost = [&](size_t s) {
    auto [it, fresh] = distance_cells.try_emplace(s, 0.0);
    if (fresh) {
      const Sample p = sample_of(g, s);
      it->second = std::sqrt(tree.closest_point(g.point(p.i, p.j, p.k)).sqr_distance) / g.h;
    }
    return 1 + it->second;
  };
  struct Node {
    double cost;
    size_t sample;
    int length;
    bool operator>(const Node& o) const { return cost > o.cost; }
  };
  std::priority_queue<Node, std::vector<Node>, std::greater<Node>> queue;
  std::unordered_map<size_t, std::pair<double, size_t>> best;  // cost, previous
  constexpr size_t kStart = SIZE_MAX;
  // Reaches u (a sample on the other side) from `previous` at this cost.
  auto relax = [&](size_t u, double base, size_t previous, int length) {
    if (g.inside[u] != medium) return;
    const double c = base + cost(u);
    auto it = best.find(u);
    if (it != best.end() && it->second.first <= c) return;
    best[u] = {c, previous};
    queue.push({c, u, length});
  };
  for (size_t s : from) for_neighbours(g, s, edges, [&](size_t u) { relax(u, 0, kStart, 1); });
  while (!queue.empty()) {
    const Node n = queue.top();
    queue.pop();
    if (best[n.sample].first < n.cost) continue;
    bool done = false;
    for_neighbours(g, n.sample, edges, [&](size_t u) { done = done || reached(u); });
    if (done) {
      std::vector<size_t> chain;
      for (size_t s = n.sample; s != kStart; s = best[s].second) chain.push_back(s);
      return chain;
    }
    if (n.length >= max_chain) continue;
    for_neighbours(g, n.sample, edges, [&](size_t u) { relax(u, n.cost, n.sample, n.length + 1); });
  }
  return {};
}

// A piece joined through one chain may still touch the body across cube
// edges elsewhere (a rim a sample thick along its length, joined at one end):
// the table cuts each such diagonal, and the surface runs through the
// material between. Each sample of the piece with an edge-neighbour inside
// (not in the piece) and both elbows between them outside gets the elbow
// nearer the input flipped. Returns the samples flipped.
int& coordinate(Sample& s, int axis) {
  return axis == 0 ? s.i : axis == 1 ? s.j : s.k;
}

size_t thicken_join(VoxelGrid& g, const AabbTree& tree, const std::vector<size_t>& piece,
                    const std::vector<int32_t>& label, int32_t id) {
  size_t flipped = 0;
  auto inside = [&](const Sample& e) { return g.is_inside(e.i, e.j, e.k); };
  auto distance = [&](const Sample& e) {
    return tree.closest_point(g.point(e.i, e.j, e.k)).sqr_distance;
  };
  for (size_t s : piece) {
    const Sample p = sample_of(g, s);
    // The 12 edge-neighbours: a step along each of two axes u < w, either
    // way; the elbows between p and one are the two single steps.
    for (int u = 0; u < 3; ++u) {
      for (int w = u + 1; w < 3; ++w) {
        for (int signs = 0; signs < 4; ++signs) {
          Sample eu = p, ew = p;
          coordinate(eu, u) += signs & 1 ? 1 : -1;
          coordinate(ew, w) += signs & 2 ? 1 : -1;
          Sample diagonal = eu;
          coordinate(diagonal, w) = coordinate(ew, w);
          if (!inside(diagonal) || label[g.index(diagonal.i, diagonal.j, diagonal.k)] == id ||
              inside(eu) || inside(ew))
            continue;
          // Between two samples in range, both elbows are in range too.
          const Sample& e = distance(eu) <= distance(ew) ? eu : ew;
          g.set(e.i, e.j, e.k, true);
          ++flipped;
        }
      }
    }
  }
  return flipped;
}

}  // namespace

size_t repair_grid_components(VoxelGrid& grid, const AabbTree& input_tree, size_t input_components,
                              const GridComponentOptions& o, GridComponentReport* report) {
  GridComponentReport r;
  size_t flipped = 0;
  if (!grid.inside.empty() && !input_tree.empty()) {
    const Components c = label_components(grid);
    size_t largest = 0;
    for (size_t id = 0; id < c.size.size(); ++id) {
      if (c.inside[id]) {
        ++r.pieces;
        if (!c.inside[largest] || c.size[id] > c.size[largest]) largest = id;
      } else if (!c.exterior[id]) {
        ++r.voids;
      }
    }
    const long extra = long(r.pieces + r.voids) - long(std::max<size_t>(1, input_components));
    if (r.pieces > 0 && extra > 0) {
      // Candidates, smallest first: every piece but the largest, every void.
      std::vector<int32_t> candidates;
      for (size_t id = 0; id < c.size.size(); ++id) {
        if (c.inside[id] ? id != largest : !c.exterior[id]) candidates.push_back(int32_t(id));
      }
      std::stable_sort(candidates.begin(), candidates.end(),
                       [&](int32_t a, int32_t b) { return c.size[size_t(a)] < c.size[size_t(b)]; });
      long done = 0;
      for (int32_t id : candidates) {
        if (done >= extra) break;
        const bool piece = c.inside[size_t(id)] != 0;
        const std::vector<size_t> from = members(grid, c, id);
        // A piece to an inside sample of another piece, across faces; a void
        // to an outside sample of the exterior, across faces and their diagonals.
        const std::vector<size_t> chain =
            cheapest_chain(grid, input_tree, from, !piece, o.max_chain, [&](size_t u) {
              const size_t other = size_t(c.label[u]);
              return piece ? grid.inside[u] != 0 && c.label[u] != id
                           : grid.inside[u] == 0 && !c.inside[other] && c.exterior[other];
            });
        if (chain.empty()) {
          ++r.unresolved;
          continue;
        }
        for (size_t s : chain) grid.inside[s] = grid.inside[s] ? 0 : 1;
        flipped += chain.size();
        if (piece) flipped += thicken_join(grid, input_tree, from, c.label, id);
        ++(piece ? r.joined : r.opened);
        ++done;
      }
    }
  }
  r.flipped_samples = flipped;
  if (report) *report = r;
  return flipped;
}

}  // namespace nonobtuse
