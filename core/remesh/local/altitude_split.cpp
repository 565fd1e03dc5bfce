// altitude_split of altitude_split.h.
#include "remesh/local/altitude_split.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

namespace nonobtuse::local {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr size_t kNone = std::numeric_limits<size_t>::max();
// Degrees: how far inside max_deg the angles at a foot are aimed, on the
// positions as computed and as stored, so that either reading is inside.
constexpr double kSlackDeg = 1e-3;
// Where the two faces of an interior edge are this close to flat (the sum of
// their unit directions away from the edge, ~2 sin(fold / 2)), no push of
// the foot helps both: ~3° of fold.
constexpr double kMinFold = 0.05;
// The push is tried from the least that brings the foot's angles inside
// (first order), growing by kGrowth until they are, up to kMaxPush of the
// edge's length.
constexpr double kGrowth = 1.25;
constexpr double kMaxPush = 0.05;
// Fractions of the slide that balances the foot's two angles, tried in turn.
constexpr std::array<double, 5> kSlides = {1, 0.75, 0.5, 0.25, 0};

double angle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 a = q - p, b = r - p;
  return std::atan2((a % b).norm(), a | b);
}

std::array<double, 3> angles(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {angle(a, b, c), angle(b, c, a), angle(c, a, b)};
}

// The largest angle of (a, b, c) in degrees, the worse of its positions as
// computed and as stored.
double largest_deg(const PositionStorage& storage, const Vec3& a, const Vec3& b, const Vec3& c) {
  const std::array<double, 3> x = angles(a, b, c);
  const std::array<double, 3> y = angles(storage.round(a), storage.round(b), storage.round(c));
  return std::max({x[0], x[1], x[2], y[0], y[1], y[2]}) / kDegToRad;
}

// Whether (a, b, c) has area and faces the way `normal` does.
bool faces_along(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& normal) {
  return !is_degenerate(a, b, c) && (((b - a) % (c - a)) | normal) > 0;
}

Vec3 face_normal(const TriangleMesh& m, const Triangle& t) {
  const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
  return (b - a) % (c - a);
}

}  // namespace

TriangleMesh altitude_split(const TriangleMesh& part, double max_deg,
                            const PositionStorage& storage, size_t max_splits,
                            AltitudeSplitReport* report) {
  AltitudeSplitReport local;
  AltitudeSplitReport& r = report ? *report : local;
  r = {};
  TriangleMesh m = part;
  std::vector<uint8_t> stuck(m.triangles.size(), 0);
  auto largest = [&](const Triangle& t) {
    return largest_deg(storage, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
  };
  while (r.splits < max_splits) {
    size_t worst = kNone;
    double worst_deg = max_deg;
    for (size_t f = 0; f < m.triangles.size(); ++f) {
      if (stuck[f]) continue;
      const double d = largest(m.triangles[f]);
      if (d > worst_deg) worst = f, worst_deg = d;
    }
    if (worst == kNone) break;

    // The face as (c, a, b), c its largest corner (as computed).
    const Triangle t = m.triangles[worst];
    const std::array<double, 3> x = angles(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
    const int k = static_cast<int>(std::max_element(x.begin(), x.end()) - x.begin());
    const uint32_t c = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
    // The face across a-b, as (e, b, a).
    size_t across = kNone;
    uint32_t e = 0;
    for (size_t g = 0; g < m.triangles.size() && across == kNone; ++g) {
      const Triangle& u = m.triangles[g];
      for (int i = 0; i < 3; ++i) {
        if (u[i] == b && u[(i + 1) % 3] == a) across = g, e = u[(i + 2) % 3];
      }
    }

    const Vec3 A = m.positions[a], B = m.positions[b], C = m.positions[c];
    const Vec3 ab = B - A;
    const double len2 = ab.sqrnorm();
    const Vec3 foot = A + (((C - A) | ab) / len2) * ab;
    const Vec3 from_c = (foot - C).normalized();  // in c's plane, away from c
    Vec3 away = from_c;
    Vec3 normal_across(0, 0, 0);
    if (across != kNone) {
      const Vec3 E = m.positions[e];
      const Vec3 foot_e = A + (((E - A) | ab) / len2) * ab;
      away += (foot_e - E).normalized();
      normal_across = face_normal(m, m.triangles[across]);
    }
    std::optional<Vec3> split;
    if (away.norm() >= kMinFold) {
      away.normalize();
      // First order, for a push t in c's plane, the two angles at the foot sum
      // to 180° - t / |AD| - t / |DB|. Slid along the edge so that D-C halves
      // their sum, each is inside once t >= 2 m |AD| |DB| / |AB| (the corners
      // at A and B open by less than 2 m), but the corner at C on the long
      // side opens by t / 2 (1 / |DB| - 1 / |AD|), over 90° where the corner
      // at A is within a few m; unslid, t >= m max(|AD|, |DB|). So the least
      // push is searched, for each push from the slid foot back to the unslid.
      const double da = (foot - A).norm(), db = (B - foot).norm();
      const double need = (90 - max_deg + 2 * kSlackDeg) * kDegToRad;
      const double in_plane = away | from_c;
      const Vec3 normal = face_normal(m, t);
      const Vec3 along = ab / std::sqrt(len2);
      // The slide where the angles A-D-C and C-D-B are equal (A-D-C falls as
      // D goes towards B).
      auto balanced = [&](double push) {
        double lo = -da, hi = db;
        for (int i = 0; i < 80; ++i) {
          const double x = 0.5 * (lo + hi);
          const Vec3 D = foot + x * along + push * away;
          (angle(D, A, C) > angle(D, C, B) ? lo : hi) = x;
        }
        return 0.5 * (lo + hi);
      };
      auto inside = [&](const Vec3& D) {
        if (!faces_along(C, A, D, normal) || !faces_along(C, D, B, normal)) return false;
        if (across != kNone) {
          const Vec3 E = m.positions[e];
          if (!faces_along(E, B, D, normal_across) || !faces_along(E, D, A, normal_across))
            return false;
        }
        return largest_deg(storage, C, A, D) <= max_deg - kSlackDeg &&
               largest_deg(storage, C, D, B) <= max_deg - kSlackDeg;
      };
      // The pushes tried: from the least the slid foot needs, growing, and the
      // least the unslid one needs (first order) among them.
      std::vector<double> pushes;
      const double most = kMaxPush * std::sqrt(len2);
      const double least = 2 * std::tan(need) * da * db / (da + db) / in_plane;
      // (least is 0 where the foot is at A or B in double precision: then only
      // the unslid push is tried.)
      for (double push = least; push > 0 && push <= most; push *= kGrowth) pushes.push_back(push);
      const double unslid = std::tan(need) * std::max(da, db) / in_plane;
      if (unslid <= most)
        pushes.insert(std::upper_bound(pushes.begin(), pushes.end(), unslid), unslid);
      for (double push : pushes) {
        if (split) break;
        const double slide = balanced(push);
        for (double k : kSlides) {
          const Vec3 D = foot + (k * slide) * along + push * away;
          if (inside(D)) {
            split = D;
            break;
          }
        }
      }
    }
    if (!split) {
      stuck[worst] = 1;
      ++r.unsplittable;
      continue;
    }
    const uint32_t d = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back(*split);
    m.triangles[worst] = {c, a, d};
    m.triangles.push_back({c, d, b});
    stuck.push_back(0);
    if (across != kNone) {
      m.triangles[across] = {e, b, d};
      m.triangles.push_back({e, d, a});
      stuck[across] = 0;
      stuck.push_back(0);
    }
    ++r.splits;
  }
  return m;
}

}  // namespace nonobtuse::local
