#include "io/corner_attributes.h"

#include "mesh/weld.h"

#include <algorithm>
#include <cmath>

namespace nonobtuse {

namespace {

constexpr uint32_t kNone = CornerAttributes::kNone;

// The unit vector along `n`, or nothing when `n` has no direction. Scaled by its largest
// component first, so that neither tiny nor huge components over- or underflow.
bool unit_normal(const Vec3& n, Vec3& unit) {
  const double m = std::max({std::abs(n[0]), std::abs(n[1]), std::abs(n[2])});
  if (!(m > 0) || !std::isfinite(m)) return false;
  unit = n / m;
  unit /= unit.norm();
  return true;
}

// How many corners `refs` leaves without a value (no reference, or `usable` says no).
template <class Usable>
size_t corners_without(const std::vector<uint32_t>& refs, const Usable& usable) {
  return std::count_if(refs.begin(), refs.end(),
                       [&](uint32_t r) { return r == kNone || !usable(r); });
}

std::string share(size_t missing, size_t corners) {
  return std::to_string(missing) + " of " + std::to_string(corners) + " triangle corners";
}

}  // namespace

VertexAttributes to_vertex_attributes(const TriangleMesh& mesh, const CornerAttributes& corners,
                                      const std::string& name, std::vector<std::string>& warnings) {
  const size_t corner_count = 3 * mesh.triangles.size();
  bool uv = !corners.corner_texcoords.empty();
  bool normals = !corners.corner_normals.empty();
  bool colours = !corners.corner_colours.empty();
  std::vector<Vec3> unit(corners.normals.size());
  std::vector<char> has_unit(corners.normals.size());
  for (size_t i = 0; i < unit.size(); ++i) has_unit[i] = unit_normal(corners.normals[i], unit[i]);
  if (uv) {
    const size_t missing = corners_without(corners.corner_texcoords, [](uint32_t) { return true; });
    if (missing > 0) {
      uv = false;
      warnings.push_back(name + ": " + share(missing, corner_count) +
                         " have no texture coordinate (vt), so none are carried over "
                         "(the output has no TEXCOORD_0)");
    }
  }
  if (normals) {
    const size_t missing =
        corners_without(corners.corner_normals, [&](uint32_t r) { return has_unit[r] != 0; });
    if (missing > 0) {
      normals = false;
      warnings.push_back(name + ": " + share(missing, corner_count) +
                         " have no normal (vn) or one of zero length, so none are carried over "
                         "(the output's NORMAL is computed from its faces)");
    }
  }
  if (colours) {
    const size_t missing = corners_without(corners.corner_colours, [](uint32_t) { return true; });
    if (missing > 0) {
      colours = false;
      warnings.push_back(name + ": " + share(missing, corner_count) +
                         " have no colour, so none are carried over (the output has no COLOR_0)");
    }
  }
  VertexAttributes out;
  if (!uv && !normals && !colours) return out;
  if (uv && std::any_of(corners.corner_texcoords.begin(), corners.corner_texcoords.end(),
                        [&](uint32_t r) { return corners.texcoords[r][2] != 0; })) {
    warnings.push_back(name +
                       ": texture coordinates with a w component: w is dropped (glTF's "
                       "TEXCOORD_0 has u and v only)");
  }

  // An OBJ may repeat a vertex on both sides of a seam (or for every face): attribute vertices
  // belong to the first vertex at their position, so that charts join where values agree and one
  // position never looks like two.
  const TriangleMesh welded = weld_by_position(mesh);
  std::vector<uint32_t> representative(welded.positions.size(), kNone);
  // One attribute vertex per distinct (position, texcoord, normal) reference, found through a list
  // per position: most have one or two, and a map over all corners would cost more.
  std::vector<uint32_t> first(welded.positions.size(), kNone), next;
  std::vector<uint32_t> texcoord_of, normal_of, colour_of;
  out.corners.resize(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t w = welded.triangles[t][k];
      if (representative[w] == kNone) representative[w] = mesh.triangles[t][k];
      const uint32_t v = representative[w];
      const uint32_t tc = uv ? corners.corner_texcoords[3 * t + k] : kNone;
      const uint32_t n = normals ? corners.corner_normals[3 * t + k] : kNone;
      const uint32_t c = colours ? corners.corner_colours[3 * t + k] : kNone;
      uint32_t a = first[w];
      while (a != kNone && (texcoord_of[a] != tc || normal_of[a] != n || colour_of[a] != c))
        a = next[a];
      if (a == kNone) {
        a = static_cast<uint32_t>(out.position_of.size());
        out.position_of.push_back(v);
        texcoord_of.push_back(tc);
        normal_of.push_back(n);
        colour_of.push_back(c);
        next.push_back(first[w]);
        first[w] = a;
      }
      out.corners[t][k] = a;
    }
  }
  // In the order the glTF reader lists a primitive's (by name).
  if (colours) {
    const int n = corners.colour_components;
    AttributeChannel c{"COLOR_0", n, 5126, false, {}};
    c.values.reserve(static_cast<size_t>(n) * out.size());
    for (uint32_t r : colour_of)
      c.values.insert(c.values.end(), corners.colours[r].begin(), corners.colours[r].begin() + n);
    out.channels.push_back(std::move(c));
  }
  if (normals) {
    AttributeChannel c{"NORMAL", 3, 5126, false, {}};
    c.values.reserve(3 * out.size());
    for (uint32_t r : normal_of)
      c.values.insert(c.values.end(), {unit[r][0], unit[r][1], unit[r][2]});
    out.channels.push_back(std::move(c));
  }
  if (uv) {
    AttributeChannel c{"TEXCOORD_0", 2, 5126, false, {}};
    c.values.reserve(2 * out.size());
    for (uint32_t r : texcoord_of) {
      c.values.push_back(corners.texcoords[r][0]);
      c.values.push_back(1 - corners.texcoords[r][1]);
    }
    out.channels.push_back(std::move(c));
  }
  // Different references to equal values (a file that repeats a `vt` line) are no seam.
  merge_equal_attribute_vertices(out, mesh.positions.size());
  return out;
}

}  // namespace nonobtuse
