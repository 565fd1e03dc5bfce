// Carrying vertex attributes from an input primitive onto its remeshed output, for every method:
// the one shared pass between remeshing and encoding (DESIGN.md's data flow).
//
// Each output corner takes the value at the closest point of the input restricted to one *chart*
// (a maximal set of input triangles connected across edges whose two ends keep their attribute
// vertex on both sides, i.e. not across a UV seam, hard normal edge or colour jump). The chart of
// an output face is the one its three corners lie closest to, among the charts nearest its
// centroid and its corners, so a face that straddles a seam takes one chart's values, and every
// chart's values stay continuous. Output vertices are split where their corners' values differ,
// so seams stay seams; isotropic and local keep the seams as curves (RemeshOptions::seams), so
// their faces do not straddle one.
// - kInterpolate channels (UVs, colours, float data) interpolate barycentrically;
// - NORMAL interpolates and is renormalised;
// - JOINTS_n/WEIGHTS_n: the weights of the closest triangle's corners, scaled by the barycentric
//   coordinates, merged per joint over all sets, the 4 x sets largest kept and renormalised;
// - integer ids (kNearest) come from the closest triangle's nearest corner.
// A closest point at an input corner (barycentric weight exactly 1) copies that corner's values
// bit for bit, so an unchanged mesh (`--method none`) gets the input's values exactly.
#pragma once

#include "mesh/triangle_mesh.h"
#include "mesh/vertex_attributes.h"
#include "parallel/parallel_for.h"

namespace nonobtuse {

struct AttributeTransferReport {
  size_t input_charts = 0;
  size_t output_vertices = 0;  // attribute vertices written (welded vertices split at seams)
  // Output faces with a corner off their chart: closer to another chart's triangles by more than
  // 1e-3 of the face's longest edge, i.e. across a seam rather than on it.
  size_t seam_straddling_faces = 0;
  double ms = 0;
};

// \pre `attributes` belongs to `input` (corners per input triangle); `input` and `output` in the
// same space. Returns the output's attributes (empty when `attributes` is, or `output` has no
// triangle).
VertexAttributes transfer_attributes(const TriangleMesh& input, const VertexAttributes& attributes,
                                     const TriangleMesh& output,
                                     AttributeTransferReport* report = nullptr,
                                     Parallelism parallelism = {});

// The chart of every input triangle (0-based, dense), see above.
std::vector<uint32_t> attribute_charts(const VertexAttributes& attributes, size_t* chart_count);

}  // namespace nonobtuse
