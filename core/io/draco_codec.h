// Draco mesh decoding (raw .drc files and KHR_draco_mesh_compression
// primitives) and encoding of output primitives.
#pragma once

#include "mesh/triangle_mesh.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

struct DracoDecoded {
  TriangleMesh mesh;               // positions (not welded) and faces
  std::vector<Vec3> normals;       // per point, empty when the data has none
  std::vector<std::string> other;  // names of further attributes present (dropped)
};

// Decodes a Draco bitstream holding a triangle mesh. `position_id` selects the
// position attribute by unique id (glTF's KHR_draco_mesh_compression map); -1
// takes the first POSITION attribute. Throws InputError naming `where` on
// corrupt data, point clouds, missing positions or non-finite values.
DracoDecoded decode_draco(std::string_view bytes, const std::string& where, int position_id = -1);

struct DracoEncoded {
  std::string bytes;
  int position_id = -1;  // unique ids of the attributes in the bitstream
  int normal_id = -1;
  std::vector<int> extra_ids;  // per DracoExtraAttribute
};

// A further per-vertex attribute, stored losslessly: packed elements of a glTF componentType.
struct DracoExtraAttribute {
  enum class Kind { kTexcoord, kColor, kGeneric } kind = Kind::kGeneric;
  int components = 0;
  uint32_t component_type = 5126;  // glTF's: 5120..5123 or 5126
  std::string_view bytes;          // one element per vertex
};

// Encodes positions (quantised to `position_bits`, 0 = lossless float) and, if
// given, per-vertex normals (quantised to 10 bits) and `extra` attributes with the edgebreaker
// coder. Unreferenced vertices are not kept, and Draco may reorder vertices and faces:
// decode the bytes again to learn what a reader will see.
DracoEncoded encode_draco(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                          int position_bits, const std::vector<DracoExtraAttribute>& extra = {});

}  // namespace nonobtuse
