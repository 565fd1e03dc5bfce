#include "remesh/guaranteed/apex_insertion.h"

#include "geometry/aabb_tree.h"
#include "remesh/guaranteed/boundary_fit.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace nonobtuse {
namespace {

using FaceHandle = OpenMesh::FaceHandle;
using HalfedgeHandle = OpenMesh::HalfedgeHandle;

struct Miss {
  double sqr_distance = 0;
  Vec3 target{0, 0, 0};
};

// A triangle that replaces `old_normal`'s face: in bound (shrunk by the
// margin) and leaning by at most the limit.
bool new_triangle_ok(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& old_normal,
                     double cos_turn, const RingCheckOptions& bound) {
  const Vec3 n = (b - a) % (c - a);
  if (!((n | old_normal) > cos_turn * n.norm() * old_normal.norm())) return false;
  return fan_in_bound(a, {b, c}, false, bound);
}

// An insertion: the triangles it makes, as (new vertex, p, q) in the
// orientation of the face each replaces, with that face's normal.
struct Fan {
  std::vector<std::array<Vec3, 2>> edges;
  std::vector<Vec3> normals;
  bool ok(const Vec3& x, double cos_turn, const RingCheckOptions& bound) const {
    for (size_t i = 0; i < edges.size(); ++i) {
      if (!new_triangle_ok(x, edges[i][0], edges[i][1], normals[i], cos_turn, bound)) return false;
    }
    return true;
  }
};

Vec3 face_normal(const TriMesh& mesh, FaceHandle f) {
  const HalfedgeHandle h = mesh.halfedge_handle(f);
  const Vec3 a = mesh.point(mesh.from_vertex_handle(h));
  const Vec3 b = mesh.point(mesh.to_vertex_handle(h));
  const Vec3 c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
  return (b - a) % (c - a);
}

// The fan of a 1-to-3 split of f.
Fan face_fan(const TriMesh& mesh, FaceHandle f) {
  Fan fan;
  const Vec3 n = face_normal(mesh, f);
  for (auto h : mesh.fh_range(f)) {
    fan.edges.push_back(
        {mesh.point(mesh.from_vertex_handle(h)), mesh.point(mesh.to_vertex_handle(h))});
    fan.normals.push_back(n);
  }
  return fan;
}

// The fan of a 2-to-4 split of h's edge: each of its two faces becomes the
// two triangles from the new vertex to its other edges.
Fan edge_fan(const TriMesh& mesh, HalfedgeHandle h) {
  Fan fan;
  for (HalfedgeHandle side : {h, mesh.opposite_halfedge_handle(h)}) {
    const FaceHandle f = mesh.face_handle(side);
    const Vec3 n = face_normal(mesh, f);
    const HalfedgeHandle next = mesh.next_halfedge_handle(side);
    const HalfedgeHandle prev = mesh.next_halfedge_handle(next);
    for (HalfedgeHandle e : {next, prev}) {
      fan.edges.push_back(
          {mesh.point(mesh.from_vertex_handle(e)), mesh.point(mesh.to_vertex_handle(e))});
      fan.normals.push_back(n);
    }
  }
  return fan;
}

// The fraction of the way from `base` to `target` nearest 1 (in steps, within
// the options' range) at which the fan is in bound, as a float32 point;
// false if none.
bool place(const Fan& fan, const Vec3& base, const Vec3& target, const ApexOptions& o,
           double cos_turn, Vec3* x, double* fraction) {
  // 1 first, then alternately below and beyond.
  constexpr int kSteps = 8;
  const double step = (1 - o.min_fraction) / kSteps;
  for (int s = 0; s <= 2 * kSteps; ++s) {
    const double t = s % 2 == 1 ? 1 - step * ((s + 1) / 2) : 1 + step * (s / 2);
    if (t > o.max_fraction || t < o.min_fraction) continue;
    const Vec3 p = round_to_float(base + t * (target - base));
    if (fan.ok(p, cos_turn, o.bound)) {
      *x = p;
      *fraction = t;
      return true;
    }
  }
  return false;
}

// A face across a slit or a pocket narrower than a cell has its closest
// input point beside it, on a lip, where no vertex raised off the face can
// go; the input below it (the slit's floor) can be reached by a dent. When
// the closest point lies within 30° of the face's plane, the target is the
// first point along the normal, either way, within a tenth of the miss of
// the input (steps of a tenth of the miss, up to 3 misses away), if any.
constexpr double kSideways = 0.5;  // sin 30°

Vec3 input_along_normal(const AabbTree& tree, const Vec3& centroid, const Vec3& normal,
                        double sqr_miss, const Vec3& fallback) {
  const double step = 0.1 * std::sqrt(sqr_miss);
  for (int k = 1; k <= 30; ++k) {
    for (double side : {-1.0, 1.0}) {
      const ClosestPoint cp = tree.closest_point(centroid + side * k * step * normal);
      if (cp.sqr_distance < 0.01 * sqr_miss) return cp.point;
    }
  }
  return fallback;
}

constexpr size_t kSearchGrain = 1024;

}  // namespace

std::vector<ClosestPoint> missed_input_points(const AabbTree& tree, const TriangleMesh& input,
                                              double min_distance, Parallelism parallelism) {
  std::vector<ClosestPoint> missed(input.positions.size());
  const std::vector<uint8_t> used = referenced_vertices(input);
  const double min2 = min_distance * min_distance;
  parallel_chunks(input.positions.size(), kSearchGrain, parallelism,
                  [&](size_t, size_t begin, size_t end) {
                    for (size_t i = begin; i < end; ++i) {
                      // Nearly all points are near: the bounded test is far cheaper.
                      if (!used[i] || tree.any_within(input.positions[i], min2)) continue;
                      const ClosestPoint cp = tree.closest_point(input.positions[i]);
                      if (cp.sqr_distance > min2) missed[i] = cp;
                    }
                  });
  return missed;
}

std::vector<uint32_t> insert_apexes(TriMesh& mesh, const TriangleMesh& input,
                                    const AabbTree& input_tree, const ApexOptions& o,
                                    ApexReport* report, std::vector<Vec3>* targets) {
  ApexReport r;
  std::vector<uint32_t> inserted;
  if (targets) targets->clear();
  if (mesh.n_faces() == 0 || input.empty() || !(o.min_distance > 0)) {
    if (report) *report = r;
    return inserted;
  }
  // The mesh as triangles, with the face each came from.
  std::vector<FaceHandle> faces;
  const TriangleMesh out = from_openmesh_keeping_indices(mesh, &faces);
  const AabbTree tree(out, o.parallelism);
  const double min2 = o.min_distance * o.min_distance;
  std::vector<Miss> miss(faces.size());
  // Tips of the input the mesh cuts off.
  const std::vector<ClosestPoint> missed =
      missed_input_points(tree, input, o.min_distance, o.parallelism);
  for (size_t i = 0; i < input.positions.size(); ++i) {
    const ClosestPoint& cp = missed[i];
    if (!std::isfinite(cp.sqr_distance)) continue;
    if (o.skip_boundary_misses && on_mesh_boundary(mesh, out, cp)) continue;
    if (cp.sqr_distance > miss[cp.triangle].sqr_distance)
      miss[cp.triangle] = {cp.sqr_distance, input.positions[i]};
  }
  // Faces across air.
  std::vector<Miss> across(out.triangles.size());
  parallel_chunks(
      out.triangles.size(), kSearchGrain, o.parallelism, [&](size_t, size_t begin, size_t end) {
        for (size_t f = begin; f < end; ++f) {
          const Triangle& t = out.triangles[f];
          const Vec3 centroid =
              (out.positions[t[0]] + out.positions[t[1]] + out.positions[t[2]]) / 3.0;
          if (input_tree.any_within(centroid, min2)) continue;
          const ClosestPoint cp = input_tree.closest_point(centroid);
          Vec3 target = cp.point;
          const Vec3 normal = ((out.positions[t[1]] - out.positions[t[0]]) %
                               (out.positions[t[2]] - out.positions[t[0]]))
                                  .normalized();
          if (std::abs((cp.point - centroid) | normal) < kSideways * std::sqrt(cp.sqr_distance))
            target = input_along_normal(input_tree, centroid, normal, cp.sqr_distance, target);
          if (cp.sqr_distance > min2) across[f] = {cp.sqr_distance, target};
        }
      });
  for (size_t f = 0; f < out.triangles.size(); ++f)
    if (across[f].sqr_distance > miss[f].sqr_distance) miss[f] = across[f];
  std::vector<uint32_t> order;
  for (uint32_t f = 0; f < miss.size(); ++f) {
    if (miss[f].sqr_distance > 0) order.push_back(f);
  }
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return miss[a].sqr_distance > miss[b].sqr_distance; });
  r.misses = order.size();
  const double cos_turn = std::cos(o.max_normal_turn_deg * M_PI / 180);
  // Faces split or next to a split this round: their misses were measured
  // against a surface that is gone.
  std::vector<uint8_t> changed(mesh.n_faces(), 0);
  auto mark = [&](OpenMesh::VertexHandle v) {
    for (auto f : mesh.vf_range(v)) {
      if (size_t(f.idx()) >= changed.size()) changed.resize(size_t(f.idx()) + 1, 0);
      changed[size_t(f.idx())] = 1;
      for (auto g : mesh.ff_range(f)) {
        if (size_t(g.idx()) >= changed.size()) changed.resize(size_t(g.idx()) + 1, 0);
        changed[size_t(g.idx())] = 1;
      }
    }
  };
  for (uint32_t i : order) {
    const FaceHandle f = faces[i];
    if (changed[size_t(f.idx())]) continue;
    const Vec3& target = miss[i].target;
    const Triangle& t = out.triangles[i];
    const Vec3 &a = out.positions[t[0]], &b = out.positions[t[1]], &c = out.positions[t[2]];
    // From the point of the face nearest the target: a face split there, or
    // an edge split from the edge's point nearest it.
    Vec3 best_x;
    double best_fraction = -1;
    HalfedgeHandle best_edge;  // invalid: a face split
    {
      const Vec3 on_face = closest_point_on_triangle(target, a, b, c);
      double fraction = 0;
      Vec3 x;
      if (place(face_fan(mesh, f), on_face, target, o, cos_turn, &x, &fraction)) {
        best_x = x;
        best_fraction = fraction;
      }
    }
    for (auto h : mesh.fh_range(f)) {
      if (mesh.is_boundary(mesh.edge_handle(h))) continue;
      const Vec3 p = mesh.point(mesh.from_vertex_handle(h)),
                 q = mesh.point(mesh.to_vertex_handle(h));
      const double u = std::clamp(((target - p) | (q - p)) / (q - p).sqrnorm(), 0.2, 0.8);
      double fraction = 0;
      Vec3 x;
      if (place(edge_fan(mesh, h), p + u * (q - p), target, o, cos_turn, &x, &fraction) &&
          (x - target).sqrnorm() < (best_fraction < 0 ? INFINITY : (best_x - target).sqrnorm())) {
        best_x = x;
        best_fraction = fraction;
        best_edge = h;
      }
    }
    if (best_fraction < 0) {
      ++r.infeasible;
      continue;
    }
    OpenMesh::VertexHandle v;
    if (best_edge.is_valid()) {
      v = mesh.split(mesh.edge_handle(best_edge), best_x);
      ++r.edge_splits;
    } else {
      v = mesh.split(f, best_x);
      ++r.face_splits;
    }
    inserted.push_back(uint32_t(v.idx()));
    if (targets) targets->push_back(target);
    mark(v);
  }
  if (report) *report = r;
  return inserted;
}

}  // namespace nonobtuse
