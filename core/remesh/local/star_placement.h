// How the local method scores a repair and places its vertex (internal to
// local_remeshing.cpp): the fan of faces a repair would build around one
// vertex, its score by angle margin, and a pattern search for the position
// where the fan's worst margin is best (seed 002's feasible region, searched
// instead of solved), on the input surface or along the vertex's curve.
#pragma once

#include "geometry/aabb_tree.h"
#include "mesh/openmesh_convert.h"
#include "mesh/position_storage.h"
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

// Largest distance, in target lengths, of a rewritten face's centroid from the
// input, unless the faces it replaces were further already: keeps the repairs
// from cutting tips and thin parts (the Hausdorff bound).
inline constexpr double kMaxFaceError = 0.25;

// Margins of triangle (a, b, c) against [lo, hi] (radians), each < 0 when
// that side of the bound is broken: `lo` = smallest angle - lo, `hi` = hi -
// largest angle. Kept apart because θmax comes first (see better()).
struct Margins {
  double lo, hi;
  double both() const { return std::min(lo, hi); }
};

inline Margins angle_margins(const Vec3& a, const Vec3& b, const Vec3& c, double lo, double hi) {
  const Vec3 ab = b - a, ac = c - a, bc = c - b;
  const double cross = (ab % ac).norm();  // the same at every corner: 2 * area
  const double A = std::atan2(cross, ab | ac);
  const double B = std::atan2(cross, -(ab | bc));
  const double C = std::numbers::pi - A - B;
  return {std::min({A, B, C}) - lo, hi - std::max({A, B, C})};
}

// angle_margins of (a, b, c) whose sign holds for the file (`storage`): on
// a, b, c themselves where storing cannot turn an angle across a side of the
// bound, i.e. it turns angles by less than `margin` (radians, θmin + margin =
// lo: faces of ordinary size) or the face is further from that side than
// storing can turn it; otherwise (a face ~1e-4 of its coordinates, for
// float32, near a side) on the positions as stored, so what is scored there
// is what is written. Rounding only where it decides keeps every other
// face's score, and the repairs' path, as without storage.
inline Margins stored_margins(const PositionStorage& storage, double margin, const Vec3& a,
                              const Vec3& b, const Vec3& c, double lo, double hi) {
  const Margins m = angle_margins(a, b, c, lo, hi);
  if (storage.is_exact()) return m;
  const double turn = storage.max_turn(a, b, c);
  if (turn < margin || (std::abs(m.lo) > turn && std::abs(m.hi) > turn)) return m;
  return angle_margins(storage.round(a), storage.round(b), storage.round(c), lo, hi);
}

// The smaller of the two margins; < 0 means outside [lo, hi].
inline double angle_margin(const Vec3& a, const Vec3& b, const Vec3& c, double lo, double hi) {
  return angle_margins(a, b, c, lo, hi).both();
}

// A patch's score: its worst margin and the sum of its faces' negative
// margins (which orders patches with the same worst face, e.g. the worst is
// stuck at a boundary corner and a repair fixes another face), and the same
// two over the θmax side alone: how far and how much its faces are over θmax.
struct Score {
  double worst = std::numeric_limits<double>::infinity();
  double deficit = 0;     // <= 0
  double hi_worst = 0;    // <= 0: the most negative θmax margin, 0 if none is over
  double hi_deficit = 0;  // <= 0: the sum of the negative θmax margins
  bool valid = true;
  int worst_face = 0;  // index in the fan, where Star::evaluate finds it

  void add(const Margins& m) {
    const double w = m.both();
    worst = std::min(worst, w);
    if (w < 0) deficit += w;
    if (m.hi < 0) {
      hi_worst = std::min(hi_worst, m.hi);
      hi_deficit += m.hi;
    }
  }
};

// Whether a is better than b by a finite step. θmax first (issue 21): a patch
// whose faces are further, or more, over θmax is never better, whatever it
// does for θmin; otherwise the worst margin decides, then how much less over
// θmax, then the deficit. So no accepted repair raises an angle above θmax -
// m, nor trades θmin for θmax: where θmin is out of reach, the driver lowers
// the θmin it asks of the repairs, step by step, until no face is left over
// θmax (local_remeshing.cpp), which keeps the smallest angle as high as the
// step that needed it.
inline bool better(const Score& a, const Score& b) {
  if (!a.valid) return false;
  if (!b.valid) return true;
  if (a.hi_worst < b.hi_worst - 1e-12 || a.hi_deficit < b.hi_deficit - 1e-12) return false;
  if (a.worst > b.worst + kProgress) return true;
  if (a.worst < b.worst - 1e-12) return false;
  if (a.hi_deficit > b.hi_deficit + kProgress) return true;
  return a.deficit > b.deficit + kProgress;
}

// Whether a is no further and no more over θmax than b: what even a repair
// made whatever it costs (a forced split) must keep.
inline bool no_further_over_max(const Score& a, const Score& b) {
  return a.valid && a.hi_worst >= b.hi_worst - 1e-12 && a.hi_deficit >= b.hi_deficit - 1e-12;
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
  // `length`: the target edge length L; `hi`: θmax - m and `margin` m,
  // radians; `storage`: how positions are stored (stored_margins).
  Star(const TriMesh& mesh, const AabbTree& surface, const CurveProjector& curves, double length,
       double hi, double margin, const PositionStorage& storage)
      : mesh_(mesh),
        surface_(surface),
        curves_(curves),
        storage_(storage),
        length_(length),
        hi_(hi),
        margin_(margin) {}

  // Margins of (a, b, c) against [lo, θmax - m], as stored (stored_margins).
  Margins margins(const Vec3& a, const Vec3& b, const Vec3& c, double lo) const {
    return stored_margins(storage_, margin_, a, b, c, lo, hi_);
  }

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
  inline Margins fan_margins(const Vec3& p, const StarFace& f, double max_edge2) const;
  inline Score evaluate_against(const Vec3& p, const Score& rival, double max_edge2) const;

  const TriMesh& mesh_;
  const AabbTree& surface_;
  const CurveProjector& curves_;
  const PositionStorage storage_;
  const double length_, hi_, margin_;
  std::vector<StarFace> faces_;
};

}  // namespace nonobtuse::local
