// The least-squares fit of transferred attribute values (pipeline/attribute_transfer.h).
//
// Values sampled at the output's vertices interpolate the input exactly there and worst inside
// each face: on a curved surface, or where the output face spans input edges at which the
// piecewise-linear map bends, the error has one sign over the whole face (a UV map remeshed at
// its own resolution was 0.67 texel off at the Duck's face centroids, 95th percentile). The L2
// projection of the input's field onto the output's linear elements spreads that error over the
// face instead: on a quadratic field the error at a face's centre halves, at the price of the
// same amount at its corners.
#pragma once

#include "mesh/triangle_mesh.h"
#include "mesh/vertex_attributes.h"

#include <vector>

namespace nonobtuse {

// Input values at the midpoints of every output face's edges, per fitted channel: for face f and
// its edge k (corners k, k+1), values[(3 * f + k) * components + i].
struct EdgeMidpointSamples {
  size_t channel = 0;  // index into VertexAttributes::channels
  std::vector<double> values;
};

// Replaces the values of each sampled channel of `attributes` (on `output`) by the L2 projection
// of the field the samples give: the mass matrix of the output's linear elements (exact under the
// edge-midpoint rule) against the samples, solved by conjugate gradients from the sampled values.
// Each side of a seam is its own attribute vertex and fits its own side: keeping the value sampled
// on the seam instead left the faces along seams 3.2 texels off (spot.obj, 95th percentile)
// against 2.2 fitted, the chord of the seam curve being no better at the seam than inside.
// Fitted values stay within the range each component had in `range_of` (the input's values of
// that channel); an attribute vertex whose faces have no area keeps its value.
// \pre `attributes` belongs to `output`.
void fit_attributes(const TriangleMesh& output, const std::vector<EdgeMidpointSamples>& samples,
                    const VertexAttributes& range_of, VertexAttributes& attributes);

}  // namespace nonobtuse
