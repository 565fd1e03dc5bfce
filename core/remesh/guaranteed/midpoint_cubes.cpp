// Midpoint marching cubes with an angle-bounded case table.
//
// Lorensen & Cline, "Marching cubes", SIGGRAPH 1987 (the cube-by-cube
// extraction); Li & Zhang, "Guaranteed nonobtuse meshes via constrained
// optimizations", 2006 (seed 002) and Li, Zhang et al., "Nonobtuse remeshing
// with a guaranteed angle bound" (seed 001): with every vertex at a cube-edge
// midpoint and a few centre vertices, the extracted triangles can be kept in
// [30°, 90°].
//
// The table is derived here instead of being copied, because published
// tables of this kind contain errors. Per configuration: each cube face
// contributes oriented segments between the midpoints of its sign-changing
// edges (a face with two changes has one; an ambiguous face has two, chosen
// by a rule that looks at that face only, so neighbouring cubes agree); each
// sign-changing cube edge lies on exactly two faces, so the segments chain
// into closed polygons; every polygon is then triangulated by whichever
// option is best: one of its diagonal triangulations or a fan from the cube
// centre. Welding across cubes is then automatic: the polygon edges on a face
// are a function of the face's corners, and no diagonal lies in a face.
#include "remesh/guaranteed/midpoint_cubes.h"

#include "quality/mesh_quality.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <ostream>
#include <unordered_map>

namespace nonobtuse {
namespace {

// Angles are decided with this tolerance, in degrees: the table's exact right
// angles (case 2 and case 8 quads) come out of atan2 as 90 +- 1e-14.
constexpr double kTableToleranceDeg = 1e-9;
constexpr double kMinAngle = 30, kMaxAngle = 90;
constexpr double kMinDihedralDeg = 1;

std::array<int, 2> other_axes(int axis) {
  return axis == 0 ? std::array<int, 2>{1, 2}
                   : (axis == 1 ? std::array<int, 2>{0, 2} : std::array<int, 2>{0, 1});
}

Vec3 corner_position(int c) {
  return Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
}

// The two faces (2 * axis + side) an edge lies on.
std::array<int, 2> edge_faces(int edge) {
  const int axis = edge / 4, u = edge & 1, v = (edge >> 1) & 1;
  const auto o = other_axes(axis);
  return {2 * o[0] + u, 2 * o[1] + v};
}

bool share_face(int ea, int eb) {
  const auto fa = edge_faces(ea), fb = edge_faces(eb);
  return fa[0] == fb[0] || fa[0] == fb[1] || fa[1] == fb[0] || fa[1] == fb[1];
}

using Tri = std::array<uint8_t, 3>;

struct Candidate {
  std::vector<Tri> triangles;
  bool uses_centre = false;
  bool feasible = false;  // in bound and unfolded
  double min_deg = 0, max_deg = 180;
  double min_dihedral_deg = 180;  // between triangles sharing an edge; 180 = flat
};

Vec3 normal_of(const Tri& t) {
  const Vec3 a = midpoint_cube_vertex(t[0]), b = midpoint_cube_vertex(t[1]),
             c = midpoint_cube_vertex(t[2]);
  return OpenMesh::cross(b - a, c - a);
}

void score(Candidate& cand) {
  cand.min_deg = 180;
  cand.max_deg = 0;
  for (const Tri& t : cand.triangles) {
    const TriangleAngles a = triangle_angles(midpoint_cube_vertex(t[0]), midpoint_cube_vertex(t[1]),
                                             midpoint_cube_vertex(t[2]));
    cand.min_deg = std::min(cand.min_deg, a.min_deg);
    cand.max_deg = std::max(cand.max_deg, a.max_deg);
  }
  // Two triangles of one polygon that share an edge must not fold onto each
  // other (dihedral angle near 0°): angles alone would accept a polygon
  // triangulated "inside out" over itself.
  cand.min_dihedral_deg = 180;
  for (size_t i = 0; i < cand.triangles.size(); ++i) {
    for (size_t j = i + 1; j < cand.triangles.size(); ++j) {
      int shared = 0;
      for (uint8_t a : cand.triangles[i])
        for (uint8_t b : cand.triangles[j]) shared += a == b;
      if (shared < 2) continue;
      const Vec3 ni = normal_of(cand.triangles[i]), nj = normal_of(cand.triangles[j]);
      const double cos_n = OpenMesh::dot(ni, nj) / (ni.norm() * nj.norm());
      cand.min_dihedral_deg = std::min(cand.min_dihedral_deg,
                                       180 - std::acos(std::clamp(cos_n, -1.0, 1.0)) * 180 / M_PI);
    }
  }
  const bool folded = cand.min_dihedral_deg < kMinDihedralDeg;
  cand.feasible = !folded && cand.min_deg >= kMinAngle - kTableToleranceDeg &&
                  cand.max_deg <= kMaxAngle + kTableToleranceDeg;
}

// Strictly better: feasible first, then the larger minimum angle, then fewer
// triangles (diagonals before the centre fan), then the smaller maximum angle.
bool better(const Candidate& a, const Candidate& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (std::abs(a.min_deg - b.min_deg) > kTableToleranceDeg) return a.min_deg > b.min_deg;
  if (a.triangles.size() != b.triangles.size()) return a.triangles.size() < b.triangles.size();
  return a.max_deg < b.max_deg - kTableToleranceDeg;
}

// All triangulations of polygon `loop` by non-crossing diagonals, none of
// which joins two midpoints of one cube face.
class Triangulations {
 public:
  explicit Triangulations(const std::vector<int>& loop) : loop_(loop) {}

  std::vector<std::vector<Tri>> all() { return between(0, static_cast<int>(loop_.size()) - 1); }

 private:
  bool allowed(int i, int j) const {
    const int n = static_cast<int>(loop_.size());
    if (j - i == 1 || (i == 0 && j == n - 1)) return true;  // a polygon edge
    return !share_face(loop_[i], loop_[j]);
  }
  const std::vector<std::vector<Tri>>& between(int i, int j) {
    const auto key = std::make_pair(i, j);
    if (auto it = memo_.find(key); it != memo_.end()) return it->second;
    std::vector<std::vector<Tri>> out;
    if (j - i == 1) {
      out.emplace_back();
    } else {
      for (int k = i + 1; k < j; ++k) {
        if (!allowed(i, k) || !allowed(k, j)) continue;
        const auto& left = between(i, k);
        const auto& right = between(k, j);
        for (const auto& l : left) {
          for (const auto& r : right) {
            std::vector<Tri> t = l;
            t.insert(t.end(), r.begin(), r.end());
            t.push_back({uint8_t(loop_[i]), uint8_t(loop_[k]), uint8_t(loop_[j])});
            out.push_back(std::move(t));
          }
        }
      }
    }
    return memo_[key] = std::move(out);
  }

  const std::vector<int>& loop_;
  std::map<std::pair<int, int>, std::vector<std::vector<Tri>>> memo_;
};

// Oriented segments of the midpoint surface on every face of configuration
// `config`, as next[from_edge] = to_edge (-1 where the edge does not change
// sign). A segment runs along N x n_face, N pointing from the face's inside
// corners to its outside ones and n_face the face's outward normal: the
// boundary direction of counter-clockwise triangles (seen from outside)
// whose interior lies inside the cube. n_face flips for the cube across the
// face, so the two cubes traverse the segment in opposite directions.
std::array<int, 12> face_segments(int config, AmbiguousFaceRule rule) {
  std::array<int, 12> next;
  next.fill(-1);
  auto is_in = [&](int c) { return ((config >> c) & 1) != 0; };
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2, side = face % 2;
    Vec3 n_face(0, 0, 0);
    n_face[axis] = side ? 1 : -1;
    std::vector<int> edges;  // the face's sign-changing edges
    for (int e = 0; e < 12; ++e) {
      const auto f = edge_faces(e);
      if (f[0] != face && f[1] != face) continue;
      const auto c = cube_edge_corners(e);
      if (is_in(c[0]) != is_in(c[1])) edges.push_back(e);
    }
    std::vector<int> corners;  // the face's corners
    for (int c = 0; c < 8; ++c)
      if (((c >> axis) & 1) == side) corners.push_back(c);

    auto add = [&](int p, int q, const Vec3& towards_outside) {
      const Vec3 d = midpoint_cube_vertex(q) - midpoint_cube_vertex(p);
      if (OpenMesh::dot(d, OpenMesh::cross(towards_outside, n_face)) < 0) std::swap(p, q);
      assert(next[p] == -1);
      next[p] = q;
    };
    if (edges.size() == 2) {
      Vec3 in(0, 0, 0), out(0, 0, 0);
      int n_in = 0;
      for (int c : corners) {
        (is_in(c) ? in : out) += corner_position(c);
        n_in += is_in(c);
      }
      add(edges[0], edges[1], out / double(4 - n_in) - in / double(n_in));
    } else if (edges.size() == 4) {
      // Cut off each inside corner (separate) or each outside corner (join).
      const bool cut_inside = rule == AmbiguousFaceRule::kSeparateInside;
      for (int c : corners) {
        if (is_in(c) != cut_inside) continue;
        int at[2], k = 0;
        for (int e : edges) {
          const auto ec = cube_edge_corners(e);
          if (ec[0] == c || ec[1] == c) at[k++] = e;
        }
        assert(k == 2);
        const Vec3 mid = 0.5 * (midpoint_cube_vertex(at[0]) + midpoint_cube_vertex(at[1]));
        const Vec3 corner = corner_position(c);
        add(at[0], at[1], is_in(c) ? Vec3(mid - corner) : Vec3(corner - mid));
      }
    } else {
      assert(edges.empty());
    }
  }
  return next;
}

MidpointCase build_case(int config, AmbiguousFaceRule rule, TriangulationPolicy policy) {
  MidpointCase result;
  const std::array<int, 12> next = face_segments(config, rule);
  std::vector<std::vector<int>> loops;
  std::array<bool, 12> seen{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || seen[start]) continue;
    std::vector<int> loop;
    for (int e = start; !seen[e]; e = next[e]) {
      seen[e] = true;
      loop.push_back(e);
      assert(next[e] >= 0);
    }
    loops.push_back(std::move(loop));
  }
  result.polygons = static_cast<int>(loops.size());

  // Per polygon: the best option overall and the best without the centre, in
  // case two polygons of one cube both want the single centre vertex.
  std::vector<Candidate> best(loops.size()), best_no_centre(loops.size());
  for (size_t l = 0; l < loops.size(); ++l) {
    const std::vector<int>& loop = loops[l];
    if (loop.size() == 3) {
      Candidate c;
      c.triangles = {{uint8_t(loop[0]), uint8_t(loop[1]), uint8_t(loop[2])}};
      score(c);
      best[l] = best_no_centre[l] = c;
      continue;
    }
    bool has_no_centre = false;
    for (auto& tris : Triangulations(loop).all()) {
      Candidate c;
      c.triangles = std::move(tris);
      score(c);
      if (!has_no_centre || better(c, best_no_centre[l])) best_no_centre[l] = c;
      has_no_centre = true;
    }
    Candidate fan;
    fan.uses_centre = true;
    for (size_t i = 0; i < loop.size(); ++i)
      fan.triangles.push_back(
          {uint8_t(kCubeCentre), uint8_t(loop[i]), uint8_t(loop[(i + 1) % loop.size()])});
    score(fan);
    const bool diagonals_do = has_no_centre && best_no_centre[l].feasible;
    result.needs_centre = result.needs_centre || !diagonals_do;
    const bool take_fan = policy == TriangulationPolicy::kFewestVertices
                              ? !diagonals_do && (!has_no_centre || better(fan, best_no_centre[l]))
                              : !has_no_centre || better(fan, best_no_centre[l]);
    best[l] = take_fan ? fan : best_no_centre[l];
  }
  // The centre goes to the polygon that loses most without it.
  int keep = -1;
  for (size_t l = 0; l < loops.size(); ++l) {
    if (!best[l].uses_centre) continue;
    if (keep < 0 || better(best_no_centre[keep], best_no_centre[l])) keep = static_cast<int>(l);
  }
  for (size_t l = 0; l < loops.size(); ++l) {
    const Candidate& c = (best[l].uses_centre && int(l) != keep) ? best_no_centre[l] : best[l];
    result.triangles.insert(result.triangles.end(), c.triangles.begin(), c.triangles.end());
    result.centre_fans += c.uses_centre;
    result.in_bound = result.in_bound && c.feasible;
    result.min_angle_deg = std::min(result.min_angle_deg, c.min_deg);
    result.max_angle_deg = std::max(result.max_angle_deg, c.max_deg);
    result.min_dihedral_deg = std::min(result.min_dihedral_deg, c.min_dihedral_deg);
  }
  return result;
}

}  // namespace

std::array<int, 2> cube_edge_corners(int edge) {
  assert(edge >= 0 && edge < 12);
  const int axis = edge / 4, u = edge & 1, v = (edge >> 1) & 1;
  const auto o = other_axes(axis);
  const int base = (u << o[0]) | (v << o[1]);
  return {base, base | (1 << axis)};
}

Vec3 midpoint_cube_vertex(int code) {
  assert(code >= 0 && code <= kCubeCentre);
  if (code == kCubeCentre) return Vec3(0.5, 0.5, 0.5);
  const auto c = cube_edge_corners(code);
  return 0.5 * (corner_position(c[0]) + corner_position(c[1]));
}

MidpointCaseTable build_midpoint_case_table(AmbiguousFaceRule rule, TriangulationPolicy policy) {
  MidpointCaseTable table;
  table.rule = rule;
  table.policy = policy;
  for (int config = 0; config < 256; ++config) {
    MidpointCase& c = table.cases[config] = build_case(config, rule, policy);
    if (c.triangles.empty()) continue;
    table.min_angle_deg = std::min(table.min_angle_deg, c.min_angle_deg);
    table.max_angle_deg = std::max(table.max_angle_deg, c.max_angle_deg);
    table.min_dihedral_deg = std::min(table.min_dihedral_deg, c.min_dihedral_deg);
    table.configurations_with_centre += c.centre_fans > 0;
    table.configurations_needing_centre += c.needs_centre;
  }
  return table;
}

const MidpointCaseTable& midpoint_case_table(AmbiguousFaceRule rule, TriangulationPolicy policy) {
  using R = AmbiguousFaceRule;
  using P = TriangulationPolicy;
  static const std::array<MidpointCaseTable, 4> tables = {
      build_midpoint_case_table(R::kSeparateInside, P::kBestMinAngle),
      build_midpoint_case_table(R::kSeparateInside, P::kFewestVertices),
      build_midpoint_case_table(R::kJoinInside, P::kBestMinAngle),
      build_midpoint_case_table(R::kJoinInside, P::kFewestVertices)};
  return tables[2 * (rule == R::kJoinInside) + (policy == P::kFewestVertices)];
}

TriangleMesh extract_midpoint_surface(const VoxelGrid& grid, const MidpointCubesOptions& options,
                                      MidpointCubesReport* report) {
  assert(grid.inside.size() == size_t(grid.dims[0]) * grid.dims[1] * grid.dims[2]);
  MidpointCubesReport local;
  MidpointCubesReport& rep = report ? *report : local;
  rep = {};
  TriangleMesh mesh;
  if (grid.count_inside() == 0) return mesh;

  const MidpointCaseTable& table = midpoint_case_table(options.ambiguous_faces, options.policy);
  const auto [nx, ny, nz] = grid.dims;
  // Global edge key from its lower sample (shifted by one for the outside
  // layer at -1) and its axis: the four cubes around an edge find one vertex.
  const uint64_t sx = uint64_t(nx) + 2, sy = uint64_t(ny) + 2;
  auto edge_key = [&](int i, int j, int k, int axis) {
    return 3 * (uint64_t(i + 1) + sx * (uint64_t(j + 1) + sy * uint64_t(k + 1))) + axis;
  };
  std::unordered_map<uint64_t, uint32_t> midpoint;
  // A surface through n samples crosses on the order of n^(2/3) grid edges.
  const double surface_estimate = std::pow(double(nx) * ny * nz, 2.0 / 3.0);
  midpoint.reserve(size_t(4 * surface_estimate));
  bool any_case = false;
  std::array<bool, 256> used{};

  for (int k = -1; k < nz; ++k) {
    for (int j = -1; j < ny; ++j) {
      for (int i = -1; i < nx; ++i) {
        int config = 0;
        for (int c = 0; c < 8; ++c)
          config |= int(grid.is_inside(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))) << c;
        ++rep.cubes;
        if (config == 0 || config == 255) continue;
        ++rep.surface_cubes;
        used[config] = true;
        any_case = true;
        const MidpointCase& cs = table.cases[config];
        std::array<uint32_t, 13> vid;
        vid.fill(UINT32_MAX);
        auto vertex = [&](int code) {
          if (vid[code] != UINT32_MAX) return vid[code];
          if (code == kCubeCentre) {
            mesh.positions.push_back(grid.origin + grid.h * Vec3(i + 0.5, j + 0.5, k + 0.5));
            ++rep.centre_vertices;
            return vid[code] = uint32_t(mesh.positions.size() - 1);
          }
          const int c0 = cube_edge_corners(code)[0];
          const int gi = i + (c0 & 1), gj = j + ((c0 >> 1) & 1), gk = k + ((c0 >> 2) & 1);
          const int axis = code / 4;
          auto [it, is_new] =
              midpoint.try_emplace(edge_key(gi, gj, gk, axis), uint32_t(mesh.positions.size()));
          if (is_new) {
            Vec3 p(gi, gj, gk);
            p[axis] += 0.5;
            mesh.positions.push_back(grid.origin + grid.h * p);
          }
          return vid[code] = it->second;
        };
        for (const auto& t : cs.triangles)
          mesh.triangles.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2])});
      }
      if (options.max_faces > 0 && mesh.triangles.size() > options.max_faces) {
        rep.truncated = true;
        rep.faces = mesh.triangles.size();
        return {};
      }
    }
  }
  rep.vertices = mesh.positions.size();
  rep.faces = mesh.triangles.size();
  if (any_case) {
    rep.min_angle_deg = 180;
    for (int c = 0; c < 256; ++c) {
      if (!used[c]) continue;
      rep.min_angle_deg = std::min(rep.min_angle_deg, table.cases[c].min_angle_deg);
      rep.max_angle_deg = std::max(rep.max_angle_deg, table.cases[c].max_angle_deg);
      if (!table.cases[c].in_bound)
        rep.warnings.push_back("case " + std::to_string(c) + " of the table is outside [30°, 90°]");
    }
  }
  return mesh;
}

std::ostream& operator<<(std::ostream& os, const MidpointCubesReport& r) {
  os << "midpoint cubes: " << r.cubes << " cubes, " << r.surface_cubes << " on the surface, "
     << r.vertices << " vertices (" << r.centre_vertices << " at centres), " << r.faces
     << " faces, table angles [" << r.min_angle_deg << "°, " << r.max_angle_deg << "°]";
  for (const auto& w : r.warnings) os << "; warning: " << w;
  return os;
}

}  // namespace nonobtuse
