// How the local method scores a repair and places its vertex (internal to
// local_remeshing.cpp): the fan of faces a repair would build around one
// vertex, its score by angle margin, and a pattern search for the position
// where the fan's worst margin is best (seed 002's feasible region, searched
// instead of solved), on the input surface or along the vertex's curve.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/triangle_mesh.h"
#include "remesh/constrained_mesh.h"
#include "remesh/feature_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace nonobtuse::local {

// A repair must raise the worst margin (or the total deficit) of its patch by
// at least this (radians, ~6e-4°): finite progress per accepted repair.
inline constexpr double kProgress = 1e-5;

// Margin of triangle (a, b, c) against [lo, hi] (radians): the smaller of
// (smallest angle - lo) and (hi - largest angle); < 0 means outside.
inline double angle_margin(const Vec3& a, const Vec3& b, const Vec3& c, double lo, double hi) {
  const Vec3 ab = b - a, ac = c - a, bc = c - b;
  const double cross = (ab % ac).norm();  // the same at every corner: 2 * area
  const double A = std::atan2(cross, ab | ac);
  const double B = std::atan2(cross, -(ab | bc));
  const double C = std::numbers::pi - A - B;
  return std::min(std::min({A, B, C}) - lo, hi - std::max({A, B, C}));
}

// Worst margin of a patch, and the sum of its faces' negative margins: the
// second orders patches with the same worst face (e.g. the worst is stuck at
// a boundary corner, and a repair fixes another face).
struct Score {
  double worst = std::numeric_limits<double>::infinity();
  double deficit = 0;  // <= 0
  bool valid = true;
  int worst_face = 0;  // index in the fan, where Star::evaluate finds it

  void add(double margin) {
    worst = std::min(worst, margin);
    if (margin < 0) deficit += margin;
  }
};

// Whether a is better than b by a finite step, and not worse in its worst face.
inline bool better(const Score& a, const Score& b) {
  if (!a.valid) return false;
  if (!b.valid) return true;
  if (a.worst > b.worst + kProgress) return true;
  if (a.worst < b.worst - 1e-12) return false;
  return a.deficit > b.deficit + kProgress;
}

// A face of the fan a repair would build around one vertex p: (p, b, c).
struct StarFace {
  Vec3 b, c;
  Vec3 ref;        // unit normal the new face must agree with (the face it replaces)
  Vec3 outer;      // normal of the face across (b, c), if it must not fold onto it
  bool has_outer;  // false across a curve or the boundary, or if already folded
  double lo;       // θmin + m for this face (lower near the boundary once relaxed)
};

// Where a placed vertex may go: anywhere on the surface, along one curve, or nowhere.
struct Site {
  VertexKind kind = VertexKind::kFree;
  int32_t curve = kNoCurve;
  Vec3 normal{0, 0, 1};   // for the tangent plane of a free vertex
  Vec3 tangent{1, 0, 0};  // along the curve of a curve vertex
};

// The fan of one repair, as StarFaces, and where to put its centre. The
// repairer fills it (clear, add) for each repair it weighs; every query
// below is about that fan. References the mesh (for the faces a repair
// replaces), the input surface and its curves, which must outlive it.
class Star {
 public:
  // `length`: the target edge length L; `hi`: θmax - m, radians.
  Star(const TriMesh& mesh, const AabbTree& surface, const CurveProjector& curves, double length,
       double hi)
      : mesh_(mesh), surface_(surface), curves_(curves), length_(length), hi_(hi) {}

  void clear() { faces_.clear(); }
  void add(const StarFace& f) { faces_.push_back(f); }

  // Score of the fan around p; invalid if a face turns over, folds onto its
  // outer neighbour, or (max_edge2 > 0) has a fan edge longer than allowed.
  Score evaluate(const Vec3& p, double max_edge2 = 0) const;

  // q on `site`: its closest point on the input surface (free), on the site's
  // curve (curve), or `fallback` (corner). `fallback` is a point on the
  // surface near q, which bounds the search.
  Vec3 project(const Site& site, const Vec3& q, const Vec3& fallback) const;

  // Pattern search for the best centre of the fan, from `x` (already on its
  // site, with score `at_x`); returns the best point and its score in `best`.
  Vec3 place(const Site& site, Vec3 x, const Score& at_x, Score& best, double max_edge2 = 0) const;

  // The better of x (whose score is `score`) and the fan's centroid as a
  // start; `score` becomes the start's.
  Vec3 start_point(const Site& site, const Vec3& x, double max_edge2, Score& score) const;

  // Whether the fan around p stays close to the input: every face centroid
  // within 0.25 L, or no further than the worst of `old_faces` (the faces of
  // the mesh the repair replaces).
  bool close_to_input(const Vec3& p, const std::vector<OpenMesh::FaceHandle>& old_faces) const;

  // Whether the fan around p still passes within 0.1 L of `old`, a point of
  // the input the repair moves or removes (a vertex's old place).
  bool covers(const Vec3& p, const Vec3& old) const;

 private:
  // Inline, defined in star_placement.cpp (the pattern search's hot loop).
  inline double fan_margin(const Vec3& p, const StarFace& f, double max_edge2) const;
  inline Score evaluate_against(const Vec3& p, const Score& rival, double max_edge2) const;

  const TriMesh& mesh_;
  const AabbTree& surface_;
  const CurveProjector& curves_;
  const double length_, hi_;
  std::vector<StarFace> faces_;
};

}  // namespace nonobtuse::local
