// The space each unit is remeshed in, so that the angle bound holds as a viewer sees it.
//
// A glTF mesh is drawn through the world matrices of the nodes that reference it. Similarities
// (rotation, mirror, uniform scale, translation) keep every angle, so a unit drawn only through
// them is remeshed once in its own space and the bound holds in every instance. A non-uniform
// scale or a shear changes angles: the unit is then remeshed in the space of its instances'
// linear part (divided by the cube root of its determinant, so that sizes stay near the file's
// units) and written back through the inverse. Instances whose linear parts differ by more than
// a similarity cannot all be served by one mesh: the largest such group is, with a warning.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace nonobtuse {

enum class UnitSpace { kOwn, kWorld };

// "own" or "world", as in the report.
const char* to_string(UnitSpace space);

// Whether `linear` maps every angle to itself: LᵀL = s²I up to float32 rounding of its entries.
bool is_similarity(const Eigen::Matrix3d& linear);

struct ViewSpace {
  UnitSpace space = UnitSpace::kOwn;
  Eigen::Affine3d to_world = Eigen::Affine3d::Identity();  // own -> remeshing space; det > 0
  size_t instances = 0;                                    // nodes that draw the unit
  size_t served = 0;                                       // of them, those the bound holds in
  std::string warning;                                     // empty unless some are not served
};

// From the world matrices of the nodes that draw a unit (none: its own space).
ViewSpace choose_view_space(const std::vector<Eigen::Affine3d>& instances);

}  // namespace nonobtuse
