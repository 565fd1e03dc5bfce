// Per-vertex attributes (glTF's TEXCOORD_n, COLOR_n, NORMAL, JOINTS_n/WEIGHTS_n, `_`-prefixed
// application data) kept beside a welded TriangleMesh. The remeshers see only the welded mesh;
// the attributes live on "attribute vertices", several of which may share one welded position
// (a seam: UV charts, hard normal edges, colour jumps), and each triangle corner names its own.
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace nonobtuse {

// How a value at a surface point follows from the values at its triangle's corners.
enum class AttributeRule {
  kInterpolate,  // barycentric (UVs, colours, generic float data)
  kNormal,       // barycentric, then renormalised
  kJoints,       // JOINTS_n: merged with WEIGHTS_n of the same set, never interpolated
  kWeights,      // WEIGHTS_n: see kJoints
  kNearest,      // ids (_FEATURE_ID_n, non-normalised integer `_` attributes): the nearest corner's
};

struct AttributeChannel {
  std::string name;                // glTF semantic, e.g. "TEXCOORD_1"
  int components = 0;              // 1..4
  uint32_t component_type = 5126;  // glTF componentType of the input (ids and joints keep it)
  bool normalized = false;
  std::vector<double> values;  // `components` per attribute vertex
};

AttributeRule rule_of(const AttributeChannel& channel);

struct VertexAttributes {
  std::vector<AttributeChannel> channels;
  // Attribute vertex -> vertex of the welded mesh (of an OBJ, which keeps the file's vertices,
  // the first one at that position: io/corner_attributes.h).
  std::vector<uint32_t> position_of;
  std::vector<Triangle> corners;  // per welded triangle: the attribute vertex of each corner

  bool empty() const { return channels.empty(); }
  size_t size() const { return position_of.size(); }
  const AttributeChannel* find(const std::string& name) const;
};

// Attributes of `raw` (one value tuple per raw vertex in `channels`) for `welded`, the same
// triangles with equal positions merged (mesh/weld.h). Raw vertices that share a welded position
// and every value are merged too, so that what is left apart at one position is a real seam.
// \pre welded.triangles.size() == raw.triangles.size(), every channel has raw.positions.size()
// tuples.
VertexAttributes make_vertex_attributes(const TriangleMesh& raw, const TriangleMesh& welded,
                                        std::vector<AttributeChannel> channels);

// Merges attribute vertices of one position whose values are equal (bitwise, or each component
// within `tolerance`), renumbering corners and dropping attribute vertices no corner uses.
void merge_equal_attribute_vertices(VertexAttributes& attributes, size_t welded_vertices,
                                    double tolerance = 0);

// The edges of `welded` along which the attributes jump (UV seams, hard normal edges, colour
// discontinuities): two faces on the edge carry values at one of its ends that differ by more than
// rounding (normals by more than 1°, any other component by more than 1e-6). Each edge once, in
// the order of the triangles. \pre `attributes` belongs to `welded`.
std::vector<Segment> seam_segments(const VertexAttributes& attributes, const TriangleMesh& welded);

}  // namespace nonobtuse
