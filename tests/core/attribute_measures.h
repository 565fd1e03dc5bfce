// How the attribute tests measure a transfer (issue 16): at each output triangle's centroid, the
// output's interpolated value against the input's at the closest surface point, summarised by its
// 95th percentile. Shared by the glTF (test_attribute_transfer.cpp) and OBJ
// (test_obj_attributes.cpp) tests so that their numbers compare.
#pragma once

#include "geometry/aabb_tree.h"
#include "io/mesh_document.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace nonobtuse::test {

// Value of `channel` at barycentric `b` of attribute triangle `c`.
inline std::vector<double> value_at(const AttributeChannel& channel, const Triangle& c,
                                    const Vec3& b) {
  const size_t n = static_cast<size_t>(channel.components);
  std::vector<double> v(n, 0.0);
  for (int k = 0; k < 3; ++k)
    for (size_t i = 0; i < n; ++i) v[i] += b[k] * channel.values[c[k] * n + i];
  return v;
}

inline double p95(std::vector<double> errors) {
  if (errors.empty()) return 0;
  std::sort(errors.begin(), errors.end());
  return errors[std::min(errors.size() - 1, static_cast<size_t>(0.95 * errors.size()))];
}

// Per output triangle: the error of `name` at its centroid, by `distance`.
template <class Distance>
std::vector<double> centroid_errors(const MeshUnit& in, const MeshUnit& out,
                                    const std::string& name, Distance distance) {
  const AttributeChannel* ci = in.vertex_attributes.find(name);
  const AttributeChannel* co = out.vertex_attributes.find(name);
  EXPECT_TRUE(ci && co) << name;
  if (!ci || !co) return {};
  const AabbTree tree(in.mesh);
  std::vector<double> errors;
  for (size_t f = 0; f < out.mesh.triangles.size(); ++f) {
    const Triangle& t = out.mesh.triangles[f];
    const Vec3 centroid =
        (out.mesh.positions[t[0]] + out.mesh.positions[t[1]] + out.mesh.positions[t[2]]) / 3.0;
    const ClosestPoint cp = tree.closest_point(centroid);
    const std::vector<double> expected =
        value_at(*ci, in.vertex_attributes.corners[cp.triangle], cp.barycentric);
    const std::vector<double> got =
        value_at(*co, out.vertex_attributes.corners[f], Vec3(1, 1, 1) / 3.0);
    errors.push_back(distance(expected, got));
  }
  return errors;
}

inline double euclidean(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

inline double max_abs(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

inline double angle_deg(const std::vector<double>& a, const std::vector<double>& b) {
  const Vec3 u = Vec3(a[0], a[1], a[2]).normalized(), v = Vec3(b[0], b[1], b[2]).normalized();
  return std::acos(std::clamp(u | v, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace nonobtuse::test
