#include "pipeline/view_space.h"

#include <cmath>

namespace nonobtuse {

namespace {

// Glancing at float32: glTF matrices and quaternions come from float data, whose rounding
// (~6e-8 relative) keeps LᵀL within ~2e-7 of s²I; 1e-6 leaves room and moves angles by at
// most ~3e-5°, far below what float32 positions do to them anyway.
constexpr double kSimilarityTolerance = 1e-6;

// A linear part that flattens the mesh (|det| this small against its scale) draws no surface
// whose angles could be kept.
constexpr double kFlatDeterminant = 1e-12;

bool is_flat(const Eigen::Matrix3d& l) {
  const double scale = l.norm();
  return !(std::abs(l.determinant()) > kFlatDeterminant * scale * scale * scale);
}

}  // namespace

const char* to_string(UnitSpace space) {
  return space == UnitSpace::kWorld ? "world" : "own";
}

bool is_similarity(const Eigen::Matrix3d& linear) {
  const Eigen::Matrix3d g = linear.transpose() * linear;
  const double s2 = g.trace() / 3;
  if (!(s2 > 0)) return false;
  return (g - s2 * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kSimilarityTolerance * s2;
}

ViewSpace choose_view_space(const std::vector<Eigen::Affine3d>& instances) {
  ViewSpace out;
  out.instances = instances.size();
  // Groups of instances whose linear parts differ by a similarity; group 0 is the own space.
  std::vector<Eigen::Matrix3d> representative{Eigen::Matrix3d::Identity()};
  std::vector<size_t> members{0};
  size_t flat = 0;
  for (const Eigen::Affine3d& a : instances) {
    const Eigen::Matrix3d l = a.linear();
    if (is_flat(l)) {
      ++flat;
      continue;
    }
    size_t g = 0;
    while (g < representative.size() && !is_similarity(l * representative[g].inverse())) ++g;
    if (g == representative.size()) {
      representative.push_back(l);
      members.push_back(0);
    }
    ++members[g];
  }
  size_t best = 0;  // ties go to the own space, then to the first group drawn
  for (size_t g = 1; g < members.size(); ++g)
    if (members[g] > members[best]) best = g;
  out.served = members[best];
  if (best > 0) {
    Eigen::Matrix3d l = representative[best];
    // A mirror applied after L (a row, not a column: before L it would mirror the triangles L
    // then distorts) keeps the viewer's angles and makes the winding face out again.
    if (l.determinant() < 0) l.row(0) = -l.row(0);
    l /= std::cbrt(l.determinant());
    out.space = UnitSpace::kWorld;
    out.to_world.linear() = l;
  }
  const size_t unserved = instances.size() - out.served - flat;
  if (unserved > 0) {
    out.warning = "drawn by " + std::to_string(instances.size()) +
                  " nodes whose transforms differ by more than a similarity: remeshed for " +
                  std::to_string(out.served) + " of them; angles under the other " +
                  std::to_string(unserved) + " are not bounded";
  }
  if (flat > 0) {
    out.warning += std::string(out.warning.empty() ? "" : "; ") + std::to_string(flat) +
                   " nodes draw it flattened (a singular transform)";
  }
  return out;
}

}  // namespace nonobtuse
