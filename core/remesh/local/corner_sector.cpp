#include "remesh/local/corner_sector.h"

#include <cmath>
#include <numbers>

namespace nonobtuse::local {

using OpenMesh::HalfedgeHandle;

namespace {

double corner_deg(const TriMesh& mesh, HalfedgeHandle g) {
  const Vec3& p = mesh.point(mesh.from_vertex_handle(g));
  const Vec3 a = mesh.point(mesh.to_vertex_handle(g)) - p;
  const Vec3 b = mesh.point(mesh.from_vertex_handle(mesh.prev_halfedge_handle(g))) - p;
  return angle_between(a, b) * 180 / std::numbers::pi;
}

Vec3 normal(const TriMesh& mesh, HalfedgeHandle g) {
  const Vec3& p = mesh.point(mesh.from_vertex_handle(g));
  return (mesh.point(mesh.to_vertex_handle(g)) - p) %
         (mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(g))) - p);
}

// Whether the edge of g, an inner halfedge, ends the sector: a boundary, or
// a fold sharper than the feature angle (cos_feature its cosine).
bool ends_sector(const TriMesh& mesh, HalfedgeHandle g, double cos_feature) {
  const HalfedgeHandle o = mesh.opposite_halfedge_handle(g);
  if (mesh.is_boundary(o)) return true;
  const Vec3 n = normal(mesh, g), m = normal(mesh, o);
  return (n | m) < cos_feature * n.norm() * m.norm();
}

}  // namespace

double sector_angle_deg(const TriMesh& mesh, HalfedgeHandle h, double feature_angle_deg) {
  const double cos_feature =
      feature_angle_deg >= 180 ? -2 : std::cos(feature_angle_deg * std::numbers::pi / 180);
  double sum = corner_deg(mesh, h);
  // One way across h's edge, the other across the edge before it; each step
  // to the neighbour's halfedge out of the same vertex.
  HalfedgeHandle g = h;
  while (!ends_sector(mesh, g, cos_feature)) {
    g = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(g));
    if (g == h) return 360;
    sum += corner_deg(mesh, g);
  }
  g = h;
  while (!ends_sector(mesh, mesh.prev_halfedge_handle(g), cos_feature)) {
    g = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(g));
    sum += corner_deg(mesh, g);
  }
  return sum;
}

}  // namespace nonobtuse::local
