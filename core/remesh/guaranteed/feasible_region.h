// The linearised, convex feasible region of a vertex (seed 002): half-spaces
// that keep every triangle of its one-ring inside [θmin, 90°] wherever the
// vertex moves within them. The deform-to-fit QP moves vertices inside it.
#pragma once

#include "mesh/triangle_mesh.h"
#include "remesh/guaranteed/qp3.h"

#include <limits>
#include <vector>

namespace nonobtuse {

struct FeasibleRegionOptions {
  double min_angle_deg = 30;  // θmin, degrees, in [0, 60); 0 = no lower bound; default 30
  bool closed_ring = true;    // false: a boundary vertex, no triangle (ring.back(), ring.front())
  // Only half-spaces whose planes come within this distance of v are needed
  // (a QP step that cannot go farther, see feasible_step): a ring edge all
  // of whose planes lie beyond it contributes none; default all.
  double reach = std::numeric_limits<double>::infinity();
};

// For vertex v and its one-ring ring[0..k-1] (in order; triangles
// (v, ring[i], ring[i+1])), per ring edge e = (p, q), following seed 002
// for the 90° bound and with the same tangent-plane construction for θmin:
//  - U, V: the planes orthogonal to e through p and through q (the angles at
//    p and q stay <= 90°);
//  - R: the tangent plane of the sphere with diameter e at the point where
//    the segment from e's midpoint to v meets it (the angle at v stays <= 90°);
//  - the tangent plane of the cone of half-angle θmin around e at p (and at
//    q), along the cone's generator on v's side (the angles at p and q stay
//    >= θmin);
//  - the angle at v stays >= θmin if the angles at p and q stay below
//    β_p + β_q = 180° - θmin, the current slack split evenly (β <= 90°);
//    each "angle <= β" cone is replaced by the 4-sided pyramid inscribed in it
//    with an edge on v's side.
// Every half-space contains v when the ring's triangles are in bound (v on
// their boundary where an angle is exactly at a bound), so the region is never
// empty, and every point of it gives in-bound triangles: the region is a
// convex subset of the true (non-convex) feasible set. Normals are unit.
// Triangles already outside the bound contribute no constraint for the angle
// they violate (the region cannot contain v then). \pre ring.size() >= 2, no
// ring vertex at v.
std::vector<HalfSpace> feasible_region(const Vec3& v, const std::vector<Vec3>& ring,
                                       const FeasibleRegionOptions& options = {});
// Same, into `out` (cleared first): the fit builds one region per move and
// reuses the buffer.
void feasible_region(const Vec3& v, const std::vector<Vec3>& ring,
                     const FeasibleRegionOptions& options, std::vector<HalfSpace>& out);

// The step d minimising 0.5 d^T H d + g^T d with v + d inside v's feasible
// region (relative to v, which is better conditioned far from the origin).
// The region contains v by construction; rounding that leaves v a hair
// outside one of its planes is absorbed, so the QP starts feasible at d = 0.
Eigen::Vector3d feasible_step(const Vec3& v, const std::vector<Vec3>& ring,
                              const Eigen::Matrix3d& H, const Eigen::Vector3d& g,
                              const FeasibleRegionOptions& options = {});

}  // namespace nonobtuse
