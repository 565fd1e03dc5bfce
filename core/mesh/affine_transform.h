// Moving a mesh between the space its file stores it in and the space a viewer sees it in
// (pipeline/view_space.h), in double precision.
#pragma once

#include "mesh/triangle_mesh.h"

#include <Eigen/Geometry>

#include <cstddef>

namespace nonobtuse {

// Positions [begin, end) of `positions` mapped by `a`.
void transform_positions(std::vector<Vec3>& positions, size_t begin, size_t end,
                         const Eigen::Affine3d& a);

// `mesh` with every position mapped by `a`; the triangles as they are (the callers keep `a`'s
// determinant positive, so the winding still faces out).
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3d& a);

}  // namespace nonobtuse
