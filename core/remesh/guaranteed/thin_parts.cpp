#include "remesh/guaranteed/thin_parts.h"

#include "geometry/aabb_tree.h"
#include "parallel/parallel_for.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace nonobtuse {
namespace {

// Of the corners of the grid cell around p, nearest first, picks the first
// that touches (across a face) a sample already on the side it would take:
// the change grows a part the grid has, never starts a new one. The flip is
// queued in `pending` (applied after the pass, so that a pass grows one
// layer whatever the order of the points). Returns true when p is settled
// (a corner picked now or before, or p off the grid).
bool pick_flip(const VoxelGrid& grid, std::vector<uint8_t>& done, const Vec3& p,
               std::vector<size_t>& pending) {
  int base[3];
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const double t = std::floor((p[a] - grid.origin[a]) / grid.h);
    if (!(t >= 0 && t < grid.dims[a])) return true;
    base[a] = int(t);
    frac[a] = (p[a] - grid.origin[a]) / grid.h - t;
  }
  std::array<std::pair<double, int>, 8> corners;
  for (int k = 0; k < 8; ++k) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = (k >> a & 1) ? 1 - frac[a] : frac[a];
      d2 += d * d;
    }
    corners[k] = {d2, k};
  }
  std::sort(corners.begin(), corners.end());
  for (const auto& [d2, k] : corners) {
    const int i = base[0] + (k & 1), j = base[1] + (k >> 1 & 1), l = base[2] + (k >> 2 & 1);
    if (!grid.in_range(i, j, l)) continue;
    const size_t s = grid.index(i, j, l);
    if (done[s]) return true;
    const bool side = !grid.inside[s];
    bool touches = false;
    for (int a = 0; a < 3 && !touches; ++a) {
      for (int step : {-1, 1}) {
        int q[3] = {i, j, l};
        q[a] += step;
        if (grid.is_inside(q[0], q[1], q[2]) == side) touches = true;  // beyond: outside
      }
    }
    if (!touches) continue;
    done[s] = 1;
    pending.push_back(s);
    return true;
  }
  return false;
}

constexpr size_t kPointBatch = size_t(1) << 16;

}  // namespace

size_t recover_thin_parts(const TriangleMesh& input, const TriangleMesh& surface, VoxelGrid& grid,
                          const ThinPartOptions& o, ThinPartReport* report,
                          std::vector<size_t>* flipped_samples) {
  ThinPartReport r;
  size_t flipped = 0;
  if (!input.empty() && !surface.empty() && !grid.inside.empty()) {
    const AabbTree tree(surface, o.parallelism);
    const double limit = o.max_distance_cells * grid.h;
    const double limit2 = limit * limit;
    std::vector<uint8_t> done(grid.inside.size(), 0);
    // The points in batches, each batch's searches at once, in the points'
    // order: a few million points would otherwise be held all together.
    std::vector<Vec3> points, missed;
    std::vector<char> near;
    auto measure_batch = [&] {
      // The search only needs to know whether the surface is that close.
      near.assign(points.size(), 0);
      parallel_chunks(points.size(), 1024, o.parallelism, [&](size_t, size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) near[i] = tree.any_within(points[i], limit2) ? 1 : 0;
      });
      for (size_t i = 0; i < points.size(); ++i)
        if (!near[i]) missed.push_back(points[i]);
      r.input_points += points.size();
      points.clear();
    };
    auto measure = [&](const Vec3& p) {
      points.push_back(p);
      if (points.size() == kPointBatch) measure_batch();
    };
    // Slivers far longer than a cell would take n^2 points each: the points
    // across triangles stop at a few million.
    const size_t budget = 2 * input.positions.size() + 4'000'000;
    std::vector<char> seen(input.positions.size(), 0);
    for (const Triangle& t : input.triangles) {
      for (uint32_t v : t) {
        if (!seen[v]) {
          seen[v] = 1;
          measure(input.positions[v]);
        }
      }
      // A triangle larger than a cell (CAD faces) is measured across its
      // area too, at about one point per cell, at most 64 per side.
      const Vec3 &a = input.positions[t[0]], &b = input.positions[t[1]], &c = input.positions[t[2]];
      const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
      if (!(longest > grid.h) || r.input_points + points.size() > budget) continue;
      const int n = int(std::min(64.0, std::ceil(longest / grid.h)));
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; i + j <= n; ++j) {
          if ((i == 0 && j == 0) || (i == n && j == 0) || (i == 0 && j == n)) continue;
          const double u = double(i) / n, w = double(j) / n;
          measure((1 - u - w) * a + u * b + w * c);
        }
      }
    }
    measure_batch();
    // Passes until nothing changes: a fin longer than a cell grows from
    // the part it hangs on, one layer of samples per pass.
    r.missed_points = missed.size();
    std::vector<char> settled(missed.size(), 0);
    std::vector<size_t> pending;
    for (int pass = 0; pass < o.max_passes; ++pass) {
      pending.clear();
      for (size_t i = 0; i < missed.size(); ++i) {
        if (!settled[i]) settled[i] = pick_flip(grid, done, missed[i], pending);
      }
      if (pending.empty()) break;
      for (size_t s : pending) grid.inside[s] = grid.inside[s] ? 0 : 1;
      flipped += pending.size();
      if (flipped_samples)
        flipped_samples->insert(flipped_samples->end(), pending.begin(), pending.end());
    }
  }
  r.flipped_samples = flipped;
  if (report) *report = r;
  return flipped;
}

}  // namespace nonobtuse
