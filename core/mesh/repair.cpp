// Repair by re-gluing: every face starts as its own three corners, and two
// corners become one vertex only where their faces are glued along a
// manifold edge. That one rule splits bow-tie vertices into their fans, cuts
// the extra faces of a non-manifold edge off into their own sheets, and
// leaves a clean mesh exactly as it was (each vertex's corners are all joined
// through its fan).
//
// Why zero-area faces are spliced, not dropped: on a closed scan a zero-area
// face is a T-junction (its middle vertex lies on the edge across), and
// dropping it would open a slit there that every later stage keeps as a
// boundary. Splitting the face across at that vertex closes the surface
// exactly as the file shows it.
//
// Why a component takes the orientation most of its area has: it is the
// fewest flips, and it respects a file that is deliberately inside out.
#include "mesh/repair.h"

#include "mesh/weld.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <ostream>
#include <sstream>
#include <utility>

namespace nonobtuse {

bool RepairReport::changed() const {
  return welded_vertices + degenerate_faces + duplicate_faces + zero_area_faces +
             non_manifold_edges + non_manifold_vertices + vertices_added + flipped_faces +
             cut_edges + unreferenced_vertices >
         0;
}

RepairReport& RepairReport::operator+=(const RepairReport& o) {
  welded_vertices += o.welded_vertices;
  degenerate_faces += o.degenerate_faces;
  duplicate_faces += o.duplicate_faces;
  zero_area_faces += o.zero_area_faces;
  non_manifold_edges += o.non_manifold_edges;
  non_manifold_vertices += o.non_manifold_vertices;
  vertices_added += o.vertices_added;
  flipped_faces += o.flipped_faces;
  cut_edges += o.cut_edges;
  unreferenced_vertices += o.unreferenced_vertices;
  return *this;
}

namespace {

constexpr uint32_t kNone = UINT32_MAX;

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the root is the first corner
  }

 private:
  std::vector<uint32_t> parent_;
};

// One side of an undirected edge: face f traverses it from corner `corner`
// to the next, forwards when the smaller vertex comes first.
struct Side {
  uint32_t lo, hi;
  uint32_t face;
  uint8_t corner;
  bool forward;
};

bool by_edge(const Side& a, const Side& b) {
  if (a.lo != b.lo) return a.lo < b.lo;
  if (a.hi != b.hi) return a.hi < b.hi;
  return a.face < b.face || (a.face == b.face && a.corner < b.corner);
}

// Sorted by_edge in linear time: counted out by the smaller vertex, then
// each vertex's few sides (half its valence on average) by insertion. A
// comparison sort of every side was most of the time on a clean mesh.
void sort_sides(std::vector<Side>& sides, size_t vertices) {
  std::vector<uint32_t> first(vertices + 1, 0);
  for (const Side& s : sides) ++first[s.lo + 1];
  for (size_t v = 0; v < vertices; ++v) first[v + 1] += first[v];
  std::vector<Side> out(sides.size());
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (const Side& s : sides) out[fill[s.lo]++] = s;  // stable: keeps face order
  for (size_t v = 0; v < vertices; ++v) {
    for (uint32_t k = first[v] + 1; k < first[v + 1]; ++k) {
      const Side x = out[k];
      uint32_t j = k;
      for (; j > first[v] && by_edge(x, out[j - 1]); --j) out[j] = out[j - 1];
      out[j] = x;
    }
  }
  sides = std::move(out);
}

std::vector<Side> sides_of(const std::vector<Triangle>& faces, const std::vector<uint8_t>& live,
                           size_t vertices) {
  std::vector<Side> sides;
  sides.reserve(3 * faces.size());
  for (uint32_t f = 0; f < faces.size(); ++f) {
    if (!live[f]) continue;
    for (uint8_t i = 0; i < 3; ++i) {
      const uint32_t a = faces[f][i], b = faces[f][(i + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), f, i, a < b});
    }
  }
  sort_sides(sides, vertices);
  return sides;
}

Vec3 unit_normal(const TriangleMesh& m, const Triangle& t) {
  const Vec3 n = (m.positions[t[1]] - m.positions[t[0]]) % (m.positions[t[2]] - m.positions[t[0]]);
  const double len = n.norm();
  return len > 0 ? n / len : n;
}

double area2(const TriangleMesh& m, const Triangle& t) {
  return ((m.positions[t[1]] - m.positions[t[0]]) % (m.positions[t[2]] - m.positions[t[0]])).norm();
}

// Faces repeating an index have no valid edges: dropped before the sides
// are listed.
void drop_repeated_indices(const std::vector<Triangle>& faces, std::vector<uint8_t>& live,
                           RepairReport& r) {
  for (uint32_t f = 0; f < faces.size(); ++f) {
    const Triangle& t = faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      live[f] = 0;
      ++r.degenerate_faces;
    }
  }
}

// Faces with the same three vertices share every edge, with the same
// vertex opposite it: found among the sides of one edge (a handful), the
// first face by index stays. Their sides leave `sides`, which stays sorted.
void drop_duplicates(const std::vector<Triangle>& faces, std::vector<Side>& sides,
                     std::vector<uint8_t>& live, RepairReport& r) {
  auto opposite = [&](const Side& s) { return faces[s.face][(s.corner + 2) % 3]; };
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    for (size_t a = i; a + 1 < j; ++a) {
      for (size_t b = a + 1; b < j; ++b) {  // by face index within an edge: a's face is earlier
        if (!live[sides[b].face] || opposite(sides[a]) != opposite(sides[b])) continue;
        if (!live[sides[a].face]) continue;
        live[sides[b].face] = 0;
        ++r.duplicate_faces;
      }
    }
    i = j;
  }
  if (r.duplicate_faces == 0) return;
  std::erase_if(sides, [&](const Side& s) { return !live[s.face]; });
}

// Zero-area faces spliced into the face across their longest edge (see the
// top of the file), or dropped where that is not one well-shaped face.
// Returns whether it changed any face (the sides are then out of date).
bool splice_zero_area_faces(const TriangleMesh& m, std::vector<Triangle>& faces,
                            std::vector<uint8_t>& live, const std::vector<Side>& sides,
                            RepairReport& r) {
  std::vector<uint32_t> zero;
  for (uint32_t f = 0; f < faces.size(); ++f) {
    const Triangle& t = faces[f];
    if (live[f] && is_degenerate(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]))
      zero.push_back(f);
  }
  if (zero.empty()) return false;
  // The faces on an edge, as `sides` lists them: a face spliced since is
  // no longer what its sides say, and is left alone (see `spliced`).
  auto faces_on = [&](uint32_t a, uint32_t b) {
    const Side key{std::min(a, b), std::max(a, b), 0, 0, false};
    auto it = std::lower_bound(sides.begin(), sides.end(), key, by_edge);
    std::vector<uint32_t> out;
    for (; it != sides.end() && it->lo == key.lo && it->hi == key.hi; ++it)
      if (live[it->face]) out.push_back(it->face);
    return out;
  };
  std::vector<Triangle> added;  // appended after the loop, so `sides` stays sorted
  std::vector<uint8_t> spliced(faces.size(), 0);
  for (uint32_t f : zero) {
    const Triangle t = faces[f];
    // The longest edge joins the two extremes of the (nearly) collinear corners.
    int k = 0;
    double longest = -1;
    for (int i = 0; i < 3; ++i) {
      const double l = (m.positions[t[(i + 1) % 3]] - m.positions[t[i]]).sqrnorm();
      if (l > longest) longest = l, k = i;
    }
    const uint32_t a = t[k], b = t[(k + 1) % 3], w = t[(k + 2) % 3];
    live[f] = 0;
    ++r.zero_area_faces;
    const std::vector<uint32_t> across = faces_on(a, b);
    // A boundary or non-manifold edge, or a face already spliced (the edge
    // table no longer describes it): dropped.
    if (across.size() != 1 || spliced[across[0]]) continue;
    const uint32_t g = across[0];
    Triangle h = faces[g];
    // Turn h so that its corner off the edge comes last (g holds a and b:
    // it was found on their edge).
    for (int turn = 0; turn < 2 && (h[2] == a || h[2] == b); ++turn)
      std::rotate(h.begin(), h.begin() + 1, h.end());
    const Triangle first{h[0], w, h[2]}, second{w, h[1], h[2]};
    const auto& P = m.positions;
    if (w == h[2] || is_degenerate(P[first[0]], P[first[1]], P[first[2]]) ||
        is_degenerate(P[second[0]], P[second[1]], P[second[2]])) {
      continue;  // w is not inside that edge after all: dropped
    }
    // g keeps its edges to h[2]; its edge (a, b) goes away with f.
    faces[g] = first;
    spliced[g] = 1;
    added.push_back(second);
  }
  for (const Triangle& t : added) {
    faces.push_back(t);
    live.push_back(1);
  }
  return true;
}

struct Glue {
  uint32_t lo, hi;  // the edge
  uint32_t f1, f2;
  bool same_direction;  // both traverse the edge the same way: one must turn
  bool cut = false;
};

// The pairs of faces to glue: every two-face edge, and on an edge with more
// faces the pair that continues best.
std::vector<Glue> choose_glues(const TriangleMesh& m, const std::vector<Triangle>& faces,
                               const std::vector<Side>& sides, RepairReport& r) {
  std::vector<Glue> glues;
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    const size_t n = j - i;
    if (n == 2) {
      glues.push_back({sides[i].lo, sides[i].hi, sides[i].face, sides[i + 1].face,
                       sides[i].forward == sides[i + 1].forward});
    } else if (n > 2) {
      ++r.non_manifold_edges;
      // Opposite directions first (no flip needed), then the flattest pair
      // once oriented alike.
      size_t best_a = i, best_b = i + 1;
      std::pair<bool, double> best{false, -2};
      for (size_t a = i; a < j; ++a) {
        const Vec3 na = unit_normal(m, faces[sides[a].face]);
        for (size_t b = a + 1; b < j; ++b) {
          const bool opposite = sides[a].forward != sides[b].forward;
          const double d = (na | unit_normal(m, faces[sides[b].face])) * (opposite ? 1 : -1);
          if (std::make_pair(opposite, d) > best) best = {opposite, d}, best_a = a, best_b = b;
        }
      }
      glues.push_back({sides[i].lo, sides[i].hi, sides[best_a].face, sides[best_b].face,
                       sides[best_a].forward == sides[best_b].forward});
    }
    i = j;
  }
  return glues;
}

// The glues of each face, in compressed rows: glues[first[f]] .. glues[first[f + 1] - 1].
struct GluesOfFaces {
  std::vector<uint32_t> first, glues;
};

GluesOfFaces glues_of_faces(size_t faces, const std::vector<Glue>& glues) {
  GluesOfFaces g{std::vector<uint32_t>(faces + 1, 0), std::vector<uint32_t>(2 * glues.size())};
  for (const Glue& e : glues) ++g.first[e.f1 + 1], ++g.first[e.f2 + 1];
  for (size_t f = 0; f < faces; ++f) g.first[f + 1] += g.first[f];
  std::vector<uint32_t> fill(g.first.begin(), g.first.end() - 1);
  for (uint32_t k = 0; k < glues.size(); ++k)
    g.glues[fill[glues[k].f1]++] = g.glues[fill[glues[k].f2]++] = k;
  return g;
}

// Per face, whether it turns: consistent across every glue of a component,
// and the component as most of its area already is. Glues that cannot agree
// are cut.
std::vector<uint8_t> orient(const TriangleMesh& m, const std::vector<Triangle>& faces,
                            const std::vector<uint8_t>& live, std::vector<Glue>& glues,
                            RepairReport& r) {
  const size_t nf = faces.size();
  const GluesOfFaces around = glues_of_faces(nf, glues);
  const std::vector<uint32_t>&first = around.first, &adj = around.glues;

  std::vector<uint8_t> flip(nf, 0), seen(nf, 0);
  std::vector<uint32_t> component, stack;
  for (uint32_t seed = 0; seed < nf; ++seed) {
    if (!live[seed] || seen[seed]) continue;
    component.clear();
    stack.assign(1, seed);
    seen[seed] = 1;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      component.push_back(f);
      for (uint32_t k = first[f]; k < first[f + 1]; ++k) {
        Glue& g = glues[adj[k]];
        if (g.cut) continue;
        const uint32_t o = g.f1 == f ? g.f2 : g.f1;
        const uint8_t want = flip[f] ^ uint8_t(g.same_direction);
        if (!seen[o]) {
          seen[o] = 1;
          flip[o] = want;
          stack.push_back(o);
        } else if (flip[o] != want) {
          g.cut = true;
          ++r.cut_edges;
        }
      }
    }
    double kept = 0, turned = 0;
    for (uint32_t f : component) (flip[f] ? turned : kept) += area2(m, faces[f]);
    if (turned > kept)
      for (uint32_t f : component) flip[f] ^= 1;
  }
  return flip;
}

// Vertices whose faces form several fans even joined through every shared
// edge: the bow-ties a reader of the file sees.
size_t count_bow_ties(const std::vector<Triangle>& faces, const std::vector<Side>& sides,
                      size_t positions) {
  UnionFind fans(3 * faces.size());
  for (size_t i = 0; i + 1 < sides.size(); ++i) {
    const Side &s = sides[i], &t = sides[i + 1];
    if (s.lo != t.lo || s.hi != t.hi) continue;
    for (uint32_t v : {s.lo, s.hi}) {
      const uint32_t cs =
          3 * s.face + (faces[s.face][s.corner] == v ? s.corner : (s.corner + 1) % 3);
      const uint32_t ct =
          3 * t.face + (faces[t.face][t.corner] == v ? t.corner : (t.corner + 1) % 3);
      fans.join(cs, ct);
    }
  }
  std::vector<uint32_t> root_of(positions, kNone);
  std::vector<uint8_t> counted(positions, 0);
  size_t bow_ties = 0;
  for (const Side& s : sides) {  // every live corner starts one side
    const uint32_t v = faces[s.face][s.corner], c = 3 * s.face + s.corner;
    const uint32_t root = fans.find(c);
    if (root_of[v] == kNone) {
      root_of[v] = root;
    } else if (root_of[v] != root && !counted[v]) {
      counted[v] = 1;
      ++bow_ties;
    }
  }
  return bow_ties;
}

// Corners joined through the glues not cut: one root corner per new vertex.
// Where that still puts two faces on one edge the same way round, or a third
// face on it (their fans meet around the vertex the other way: a Möbius
// band's last edge, a cut-off fin whose sheet touches the body again), the
// extra face's other glue at that vertex is cut too, until every edge is
// manifold. Each round cuts at least one glue, so it ends.
UnionFind join_corners(const std::vector<Triangle>& faces, const std::vector<uint8_t>& live,
                       const std::vector<uint8_t>& flip, std::vector<Glue>& glues,
                       RepairReport& r) {
  const GluesOfFaces around = glues_of_faces(faces.size(), glues);
  auto corner_at = [&](uint32_t f, uint32_t v) {
    const Triangle& t = faces[f];
    return 3 * f + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
  };
  // Cuts f's uncut glue on edge (v, w) of the original vertices; false if none.
  auto cut = [&](uint32_t f, uint32_t v, uint32_t w) {
    const uint32_t lo = std::min(v, w), hi = std::max(v, w);
    for (uint32_t k = around.first[f]; k < around.first[f + 1]; ++k) {
      Glue& g = glues[around.glues[k]];
      if (g.cut || g.lo != lo || g.hi != hi) continue;
      g.cut = true;
      ++r.cut_edges;
      return true;
    }
    return false;
  };
  // With every edge at most two faces and nothing cut, the glues alone
  // decide: each two-face edge is glued and oriented alike, so no edge can
  // end up with a third face or a wrong-way pair, and the check is skipped
  // (it is a second sort of every side, on clean meshes the whole cost).
  const bool may_go_wrong = r.non_manifold_edges > 0 || r.cut_edges > 0;
  for (;;) {
    UnionFind corners(3 * faces.size());
    for (const Glue& g : glues) {
      if (g.cut) continue;
      for (uint32_t v : {g.lo, g.hi}) corners.join(corner_at(g.f1, v), corner_at(g.f2, v));
    }
    if (!may_go_wrong) return corners;
    std::vector<Side> sides;  // on the new vertices (root corners), as oriented
    for (uint32_t f = 0; f < faces.size(); ++f) {
      if (!live[f]) continue;
      for (uint8_t i = 0; i < 3; ++i) {
        const uint32_t a = corners.find(3 * f + i), b = corners.find(3 * f + (i + 1) % 3);
        sides.push_back({std::min(a, b), std::max(a, b), f, i, (a < b) != bool(flip[f])});
      }
    }
    sort_sides(sides, 3 * faces.size());
    bool any = false;
    for (size_t i = 0; i < sides.size();) {
      size_t j = i;
      while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
      if (j - i == 2 && sides[i].forward != sides[i + 1].forward) {
        i = j;
        continue;
      }
      // Keep the first pair that runs opposite ways; cut the others loose.
      size_t keep_a = j, keep_b = j;
      for (size_t a = i; a < j && keep_a == j; ++a)
        for (size_t b = a + 1; b < j; ++b)
          if (sides[a].forward != sides[b].forward) {
            keep_a = a, keep_b = b;
            break;
          }
      for (size_t k = i; k < j; ++k) {
        if (j - i == 1 || k == keep_a || k == keep_b) continue;
        const Triangle& t = faces[sides[k].face];
        const uint8_t c = sides[k].corner;
        const uint32_t v = t[c], w = t[(c + 1) % 3], x = t[(c + 2) % 3];
        // Its glue on this edge, else its other edge at v, else at w: each
        // separates its corners there from the others'.
        if (cut(sides[k].face, v, w) || cut(sides[k].face, v, x) || cut(sides[k].face, w, x))
          any = true;
      }
      i = j;
    }
    if (!any) return corners;
  }
}

// Copies of one old vertex (a split bow-tie, a cut-off fin's ends) would
// still share their position, and every reader that welds by position
// (ours, and most tools that check a mesh) would join them again. As
// MeshLab's vertex split does, each copy after the first moves a little
// towards the centroid of its own fan: 1e-4 of the way, or more where float32
// would round that back onto the old point.
void separate_copies(const std::vector<std::pair<uint32_t, uint32_t>>& roots, TriangleMesh& out) {
  std::vector<Vec3> centroid(out.positions.size(), Vec3(0, 0, 0));
  std::vector<uint32_t> count(out.positions.size(), 0);
  for (const Triangle& t : out.triangles) {
    for (int i = 0; i < 3; ++i) {
      centroid[t[i]] += out.positions[t[(i + 1) % 3]] + out.positions[t[(i + 2) % 3]];
      count[t[i]] += 2;
    }
  }
  auto as_float = [](const Vec3& p) {
    return std::array<float, 3>{float(p[0]), float(p[1]), float(p[2])};
  };
  for (size_t id = 1; id < roots.size(); ++id) {
    if (roots[id].first != roots[id - 1].first || count[id] == 0) continue;
    const Vec3 p = out.positions[id], towards = centroid[id] / double(count[id]) - p;
    for (double share = 1e-4; share < 0.5; share *= 4) {
      out.positions[id] = p + share * towards;
      if (as_float(out.positions[id]) != as_float(p)) break;
    }
  }
}

}  // namespace

TriangleMesh repair_mesh(const TriangleMesh& input, RepairReport* report) {
  RepairReport local;
  RepairReport& r = report ? *report : local;
  r = {};
  // Welded first: the faces are then judged on the surface a viewer sees.
  TriangleMesh welded_copy;
  const TriangleMesh* source = &input;
  {
    TriangleMesh welded = weld_by_position(input);
    r.welded_vertices = input.positions.size() - welded.positions.size();
    if (r.welded_vertices > 0) {
      welded_copy = std::move(welded);
      source = &welded_copy;
    }
  }
  const TriangleMesh& mesh = *source;
  std::vector<Triangle> faces = mesh.triangles;
  std::vector<uint8_t> live(faces.size(), 1);
  drop_repeated_indices(faces, live, r);
  std::vector<Side> sides = sides_of(faces, live, mesh.positions.size());
  drop_duplicates(faces, sides, live, r);
  if (splice_zero_area_faces(mesh, faces, live, sides, r))
    sides = sides_of(faces, live, mesh.positions.size());
  std::vector<Glue> glues = choose_glues(mesh, faces, sides, r);
  const std::vector<uint8_t> flip = orient(mesh, faces, live, glues, r);

  UnionFind corners = join_corners(faces, live, flip, glues, r);
  // New vertices in the order of the old ones, fans of one old vertex in the
  // order of their first corner.
  std::vector<std::pair<uint32_t, uint32_t>> roots;  // (old vertex, root corner)
  std::vector<uint8_t> used(mesh.positions.size(), 0);
  for (uint32_t f = 0; f < faces.size(); ++f) {
    if (!live[f]) continue;
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t c = 3 * f + i;
      used[faces[f][i]] = 1;
      if (corners.find(c) == c) roots.emplace_back(faces[f][i], c);
    }
  }
  const size_t referenced = size_t(std::count(used.begin(), used.end(), 1));
  if (r.non_manifold_edges == 0 && r.cut_edges == 0) {
    // Every shared edge is glued: the fans through all of them are the
    // corner classes: a vertex with a second class is a bow-tie.
    std::vector<uint8_t> seen(mesh.positions.size(), 0), split(mesh.positions.size(), 0);
    for (const auto& [v, root] : roots) {
      if (seen[v] && !split[v]) ++r.non_manifold_vertices, split[v] = 1;
      seen[v] = 1;
    }
  } else {
    r.non_manifold_vertices = count_bow_ties(faces, sides, mesh.positions.size());
  }
  r.unreferenced_vertices = mesh.positions.size() - referenced;
  r.vertices_added = roots.size() - referenced;
  r.flipped_faces = size_t(std::count(flip.begin(), flip.end(), 1));
  if (!r.changed()) return input;

  std::sort(roots.begin(), roots.end());
  std::vector<uint32_t> id_of_root(3 * faces.size(), kNone);
  TriangleMesh out;
  out.positions.reserve(roots.size());
  for (const auto& [v, root] : roots) {
    id_of_root[root] = uint32_t(out.positions.size());
    out.positions.push_back(mesh.positions[v]);
  }
  out.triangles.reserve(faces.size());
  for (uint32_t f = 0; f < faces.size(); ++f) {
    if (!live[f]) continue;
    Triangle t;
    for (uint32_t i = 0; i < 3; ++i) t[i] = id_of_root[corners.find(3 * f + i)];
    if (flip[f]) std::swap(t[1], t[2]);
    out.triangles.push_back(t);
  }
  separate_copies(roots, out);
  return out;
}

void append_warnings(const RepairReport& r, std::vector<std::string>& warnings) {
  if (!r.changed()) return;
  std::ostringstream w;
  w << "repaired:";
  const char* sep = " ";
  auto item = [&](size_t n, const char* what) {
    if (n == 0) return;
    w << sep << n << ' ' << what;
    sep = ", ";
  };
  item(r.welded_vertices, "vertices at the same position merged");
  item(r.degenerate_faces, "faces repeating a vertex dropped");
  item(r.duplicate_faces, "duplicate faces dropped");
  item(r.zero_area_faces, "zero-area faces removed");
  item(r.non_manifold_edges, "edges with more than two faces cut");
  item(r.non_manifold_vertices, "non-manifold vertices split");
  item(r.vertices_added, "vertices added by splits and cuts");
  item(r.flipped_faces, "faces reoriented");
  item(r.cut_edges, "edges cut where no orientation or fan agreed");
  item(r.unreferenced_vertices, "unreferenced vertices dropped");
  warnings.push_back(w.str());
}

std::ostream& operator<<(std::ostream& os, const RepairReport& r) {
  return os << "repair: " << r.welded_vertices << " welded vertices, " << r.degenerate_faces
            << " degenerate, " << r.duplicate_faces << " duplicate, " << r.zero_area_faces
            << " zero-area faces; " << r.non_manifold_edges << " non-manifold edges, "
            << r.non_manifold_vertices << " non-manifold vertices, " << r.vertices_added
            << " vertices added, " << r.flipped_faces << " flipped, " << r.cut_edges
            << " edges cut, " << r.unreferenced_vertices << " unreferenced";
}

}  // namespace nonobtuse
