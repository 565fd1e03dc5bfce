// A constructive triangulation of a small part, from its own faces (internal
// to local_remeshing.cpp): each face over θmax split at the foot of its
// largest corner's altitude.
//
// Why: a repair cuts tiny sheets off a dirty mesh at its non-manifold edges
// (the beetle: 1-4 faces, single slivers of 177.7° or 136.4°). Remeshed at
// their own length, a quarter of the square root of their area, such slivers
// came back as hundreds of faces, half of them below θmin, after seconds of
// fallback. A triangle whose largest corner C is obtuse, split at the foot D
// of C's altitude, gives two right triangles whose angles are the input's two
// acute corners A and B (forced where they are below θmin and boundary
// corners of the part sharper than θmin, as a lone triangle's are), 90° at D,
// and 90° - A, 90° - B at C, which meet θmin when A, B <= 90° - θmin.
//
// Nothing is moved off the input but D: the bound counts 90° itself as over
// (the working bound stops at θmax - m), and the two angles at a point of a
// straight edge sum to 180°, so D is pushed off the edge, away from C (and
// from the opposite corner of the face across the edge, where there is one),
// and slid along it so that D-C halves the angle between D-A and D-B: then a
// push of about 2 m |AD| |DB| / |AB| brings both angles at D inside the
// bound, and the corners at A and B open by less than 2 m. The least push
// that does, as stored, is searched (the beetle's built parts are within
// 4.1e-6 of the input, on a 1.01 diagonal). An interior edge needs its
// neighbour split from D too; pushed off both faces' planes, D is only inside
// the bound where the two faces fold (on flat ground a valence-4 vertex has
// 360° to share); the neighbour's new faces are split in turn where they are
// over (a cascade, bounded). A face whose short side float32 turns by more
// than the push leaves room for (75° and 0.05° a few units from the origin)
// is left. What is left over or unmet is for the caller to weigh against the
// remeshed part.
#pragma once

#include "mesh/position_storage.h"
#include "mesh/triangle_mesh.h"

#include <cstddef>

namespace nonobtuse::local {

struct AltitudeSplitReport {
  size_t splits = 0;        // faces split (a neighbour's split counted apart)
  size_t unsplittable = 0;  // faces over the bound that no push of their foot brought inside
};

// `part` with each face whose largest angle is over `max_deg` (degrees, the
// working θmax - m) split at its altitude's foot as above, at most
// `max_splits` times, the worst face first; angles are judged both on the
// positions as computed and as `storage` stores them. The part's own vertices
// stay where they are and keep their indices (new ones are appended); the
// orientation is kept. \pre part is an oriented 2-manifold (each edge in at
// most two faces, which use it in opposite directions), no degenerate faces.
TriangleMesh altitude_split(const TriangleMesh& part, double max_deg,
                            const PositionStorage& storage, size_t max_splits,
                            AltitudeSplitReport* report = nullptr);

}  // namespace nonobtuse::local
