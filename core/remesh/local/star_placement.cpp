// The scoring and the pattern search of star_placement.h: what each function
// does is in the header; here, why the search looks the way it does.
#include "remesh/local/star_placement.h"

#include <array>

namespace nonobtuse::local {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Largest distance, in target lengths, from a moved or removed vertex's old
// place to the faces that replace its star (isotropic_remeshing's move limit).
constexpr double kMaxMoveError = 0.1;
// Pattern search: evaluations per placement, and the smallest step relative
// to the first; beyond these the margin gained is below float32 noise.
constexpr int kMaxEvaluations = 72;
constexpr double kMinStepRatio = 1.0 / 256;

inline double sqr(double x) {
  return x * x;
}

inline Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a) % (c - a);
}

inline Vec3 unit(const Vec3& v) {
  const double n = v.norm();
  return n > 0 ? v / n : v;
}

// Star::project, here so that the pattern search's calls are inlined.
inline Vec3 on_site(const Site& site, const Vec3& q, const Vec3& fallback, const AabbTree& surface_,
                    const CurveProjector& curves_, double length_) {
  switch (site.kind) {
    case VertexKind::kCorner:
      return fallback;
    case VertexKind::kCurve:
      return curves_.closest_point(site.curve, q);
    case VertexKind::kFree:
      break;
  }
  // The search bound only prunes: any bound above the true distance gives
  // the same point, and a query that finds nothing falls back to a wider
  // one. `fallback` is usually a point on the surface next to q (the
  // pattern search's current point), so |q - fallback| almost always
  // bounds the distance, and prunes far more of the tree than 2 L.
  const double near = (q - fallback).norm() + 1e-6 * length_;
  ClosestPoint cp = surface_.closest_point(q, sqr(near));
  if (!(cp.sqr_distance < kInf) && near < 2 * length_) {
    cp = surface_.closest_point(q, sqr(2 * length_));
  }
  if (!(cp.sqr_distance < kInf)) cp = surface_.closest_point(q);
  return cp.point;
}

}  // namespace

// Margins of fan face f around p, or a NaN `lo` if it turns over, folds onto
// its outer neighbour, or (max_edge2 > 0) has a fan edge longer than allowed.
inline Margins Star::fan_margins(const Vec3& p, const StarFace& f, double max_edge2) const {
  const Vec3 n = face_normal(p, f.b, f.c);
  if ((n | f.ref) <= 0 || (f.has_outer && (n | f.outer) <= 0)) return {kNaN, kNaN};
  if (max_edge2 > 0 && (f.b - p).sqrnorm() > max_edge2) return {kNaN, kNaN};
  return margins(p, f.b, f.c, f.lo);
}

// Score of the fan around p; invalid if a face is (see fan_margins).
Score Star::evaluate(const Vec3& p, double max_edge2) const {
  Score s;
  for (size_t i = 0; i < faces_.size(); ++i) {
    const Margins m = fan_margins(p, faces_[i], max_edge2);
    if (std::isnan(m.lo)) {
      s.valid = false;
      return s;
    }
    if (m.both() < s.worst) s.worst_face = static_cast<int>(i);
    s.add(m);
  }
  return s;
}

// evaluate(p), or an invalid score if p cannot be better() than `rival`.
// Most of a pattern search's candidates are worse than its current point,
// nearly always in the face that is worst there: that face's margin alone
// tells, and saves the other faces' angles (atan2 is most of the cost of
// a placement after the projection). The rest are summed in fan order, so
// the score is bit for bit evaluate()'s.
inline Score Star::evaluate_against(const Vec3& p, const Score& rival, double max_edge2) const {
  if (!rival.valid || faces_.empty()) return evaluate(p, max_edge2);
  // better() refuses a θmax margin below the rival's worst one, and a worst
  // margin below the rival's, whatever the rest.
  const double hi_cutoff = rival.hi_worst - 1e-12;
  const double cutoff = rival.worst - 1e-12;
  auto refused = [&](const Margins& m) {
    return std::isnan(m.lo) || m.hi < hi_cutoff || m.both() < cutoff;
  };
  const size_t first = static_cast<size_t>(rival.worst_face);
  const Margins m_first = fan_margins(p, faces_[first], max_edge2);
  Score s;
  if (refused(m_first)) {
    s.valid = false;
    return s;
  }
  for (size_t i = 0; i < faces_.size(); ++i) {
    const Margins m = i == first ? m_first : fan_margins(p, faces_[i], max_edge2);
    if (refused(m)) {
      s.valid = false;
      return s;
    }
    if (m.both() < s.worst) s.worst_face = static_cast<int>(i);
    s.add(m);
  }
  return s;
}

Vec3 Star::project(const Site& site, const Vec3& q, const Vec3& fallback) const {
  return on_site(site, q, fallback, surface_, curves_, length_);
}

// Pattern search for the best centre of faces_, from `x` (already on its
// site, with score `at_x`); returns the best point and its score.
Vec3 Star::place(const Site& site, Vec3 x, const Score& at_x, Score& best, double max_edge2) const {
  best = at_x;
  if (site.kind == VertexKind::kCorner || faces_.empty()) return x;
  double radius = 0;
  for (const StarFace& f : faces_) radius += (f.b - x).norm();
  radius /= static_cast<double>(faces_.size());
  // Free vertices search 8 directions of the tangent plane, turned by the
  // golden angle at each step: a fixed compass stalls on the ridges of a
  // max-min objective, where the improving directions form a narrow cone.
  Vec3 t1(0, 0, 0), t2(0, 0, 0);
  if (site.kind == VertexKind::kFree) {
    const Vec3 n = site.normal;
    t1 = unit(std::abs(n[0]) < 0.6 ? Vec3(1, 0, 0) % n : Vec3(0, 1, 0) % n);
    t2 = n % t1;
  }
  std::array<Vec3, 8> dirs;
  int ndirs = 0;
  double turn = 0;
  auto make_dirs = [&] {
    ndirs = 0;
    if (site.kind == VertexKind::kCurve) {
      dirs[ndirs++] = site.tangent;
      dirs[ndirs++] = -site.tangent;
      return;
    }
    for (int i = 0; i < 8; ++i) {
      const double phi = turn + i * (kPi / 4);
      dirs[ndirs++] = std::cos(phi) * t1 + std::sin(phi) * t2;
    }
    turn += 2.399963229728653;  // the golden angle
  };
  double step = 0.25 * radius;
  const double min_step = step * kMinStepRatio;
  int evaluations = 1;
  while (step > min_step && evaluations < kMaxEvaluations) {
    make_dirs();
    Vec3 best_q = x;
    Score best_s = best;
    for (int i = 0; i < ndirs; ++i) {
      const Vec3 q = on_site(site, x + step * dirs[i], x, surface_, curves_, length_);
      const Score s = evaluate_against(q, best_s, max_edge2);
      ++evaluations;
      if (better(s, best_s)) {
        best_s = s;
        best_q = q;
      }
    }
    if (better(best_s, best)) {
      best = best_s;
      x = best_q;
    } else {
      step *= 0.5;
    }
  }
  return x;
}

// The better of x (whose score is `score`) and the fan's centroid as a
// start; `score` becomes the start's.
Vec3 Star::start_point(const Site& site, const Vec3& x, double max_edge2, Score& score) const {
  if (site.kind != VertexKind::kFree || faces_.empty()) return x;
  Vec3 centroid(0, 0, 0);
  for (const StarFace& f : faces_) centroid += f.b + f.c;
  centroid /= 2.0 * static_cast<double>(faces_.size());
  const Vec3 q = project(site, centroid, x);
  const Score at_q = evaluate(q, max_edge2);
  if (!better(at_q, score)) return x;
  score = at_q;
  return q;
}

// Whether the fan around p stays close to the input: every face centroid
// within kMaxFaceError L, or no further than the worst of `old_faces`.
bool Star::close_to_input(const Vec3& p, const std::vector<FaceHandle>& old_faces) const {
  const double limit2 = sqr(kMaxFaceError * length_);
  double worst = 0;
  for (const StarFace& f : faces_) {
    const Vec3 m = (p + f.b + f.c) / 3.0;
    // Within the limit is all that matters, unless a face is beyond it:
    // the bounded search prunes most of the tree, and finds the same
    // distance whenever it is below the bound.
    double d2 = surface_.closest_point(m, limit2).sqr_distance;
    if (!(d2 < kInf)) d2 = surface_.closest_point(m).sqr_distance;
    worst = std::max(worst, d2);
  }
  if (worst <= limit2) return true;
  double before = 0;
  for (FaceHandle f : old_faces) {
    const HalfedgeHandle h = mesh_.halfedge_handle(f);
    const Vec3 m =
        (mesh_.point(mesh_.from_vertex_handle(h)) + mesh_.point(mesh_.to_vertex_handle(h)) +
         mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)))) /
        3.0;
    before = std::max(before, surface_.closest_point(m).sqr_distance);
  }
  return worst <= before;
}

// Whether the fan around p still passes within kMaxMoveError L of `old`, a
// point of the input the repair moves or removes (a vertex's old place):
// the face check above is one-sided, and a tip whose vertex slides down
// stays far from the output although every new face is close to the input.
bool Star::covers(const Vec3& p, const Vec3& old) const {
  const double limit2 = sqr(kMaxMoveError * length_);
  for (const StarFace& f : faces_) {
    if ((closest_point_on_triangle(old, p, f.b, f.c) - old).sqrnorm() <= limit2) return true;
  }
  return false;
}

}  // namespace nonobtuse::local
