// Internal to core/io: the glTF side of encode_output / assemble_output.
//
// encode_gltf stores each unit as a TRIANGLES primitive with POSITION, NORMAL,
// the attributes carried over (gltf_attributes.h), its morph targets (gltf_morph_targets.h) and
// indices (float32 and uint16/uint32 buffers, or one Draco bitstream per primitive under
// KHR_draco_mesh_compression; a primitive with morph targets is always plain, with a warning) and
// notes which skins and morph weights go with the replaced primitives. assemble_gltf rebuilds the
// document around those primitives: old accessors and buffer views that only the replaced geometry
// used are dropped, everything still referenced (images, animations, skins, point and line
// primitives) is copied into one new buffer and renumbered, so the output is self-contained and
// passes the Khronos validator. Images a .gltf kept in files next to it are embedded (no relative
// uri dangles), and extensions of a replaced primitive that name attributes it no longer has are
// dropped with a warning.
#pragma once

#include "io/gltf_attributes.h"
#include "io/mesh_writer.h"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

// One unit as stored. Accessors lack their bufferView, which assembly assigns.
struct GltfPrimitive {
  nlohmann::json position, normal, indices;  // accessors
  bool is_draco = false;
  std::string position_bytes, normal_bytes, index_bytes;  // plain buffers (not with Draco)
  std::string draco;  // the KHR_draco_mesh_compression bitstream
  int draco_position_id = -1, draco_normal_id = -1;
  std::vector<EncodedChannel> channels;              // carried attributes other than NORMAL
  std::vector<std::vector<EncodedChannel>> targets;  // morph targets (plain primitives only)
};

struct GltfEncoding {
  std::vector<GltfPrimitive> primitives;  // one per unit
  // Per glTF mesh: whether its nodes lose their skin (no primitive keeps JOINTS_0 after a
  // primitive with JOINTS_0/WEIGHTS_0 was replaced) or their morph weights (no targets left).
  std::vector<char> drop_skin, drop_weights;
};

// Fills `encoding` and `out`'s decoded mesh, position shift and warnings.
// \pre outputs.size() == source.units.size(), valid Draco bits.
// `attributes` is empty or has one entry per output (empty: recomputed normals only).
void encode_gltf(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                 const std::vector<VertexAttributes>& attributes, const WriteOptions& options,
                 GltfEncoding& encoding, EncodedOutput& out);

// The .glb or .gltf (buffer as a data URI) bytes, per `format`.
std::string assemble_gltf(const MeshDocument& source, const GltfEncoding& encoding,
                          MeshFormat format, std::string_view report_json);

}  // namespace nonobtuse
