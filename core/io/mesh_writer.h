// Writing remeshed units back out: glTF (.glb/.gltf, optionally with
// KHR_draco_mesh_compression) around the source document, or the simple
// formats (.obj/.ply/.off/.stl, see their headers) for the combined mesh.
//
// Writing is two steps, so that a caller can look at the stored geometry
// before it commits to the file and then change the file's JSON cheaply:
// - encode_output stores the geometry of every unit (float32 buffers or a
//   Draco bitstream, recomputed vertex normals) and decodes it again, which is
//   the expensive part and depends only on the outputs and the encoding;
// - assemble_output builds the file around it: the glTF JSON with the
//   source's scenes, nodes, materials, names and extras, the binary buffer,
//   and a report in asset.extras. Nothing is encoded again.
// write_mesh does both.
#pragma once

#include "io/mesh_document.h"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

struct WriteOptions {
  MeshFormat format = MeshFormat::kGlb;  // glb, gltf, obj, ply, off or stl
  bool draco = false;                    // glTF only: KHR_draco_mesh_compression primitives
  int draco_position_bits = 16;          // position quantisation, 1..30 bits
  std::string report_json =
      {};  // write_mesh, glTF only: stored as asset.extras.nonobtuse_report when non-empty
};

class EncodedGeometry;  // the stored bytes of every unit (opaque)

// The outputs' geometry as stored for one WriteOptions, before a file is assembled around it.
struct EncodedOutput {
  WriteOptions options;               // what it was encoded for (report_json is not used)
  std::vector<std::string> warnings;  // what the format cannot keep
  // The geometry a reader of the file gets back, all units combined: differs from the outputs
  // only where Draco quantised positions (or float32 rounded them: glTF, STL).
  TriangleMesh decoded;
  std::vector<size_t> unit_first_vertex;  // where each unit's vertices start in `decoded`
  // Largest vertex move from float32 storage; -1 with Draco, which reorders
  // and merges vertices (measure the surface distance instead).
  double max_position_shift = 0;
  std::shared_ptr<const EncodedGeometry> geometry;
};

struct WriteResult {
  std::string bytes;
  std::vector<std::string> warnings;  // EncodedOutput's
  TriangleMesh decoded;               // EncodedOutput's
  double max_position_shift = 0;      // EncodedOutput's
};

// Encodes `outputs[i]` in place of `source.units[i]`, through the inverse of the unit's
// `to_world` where it has one (`decoded` then comes back in that space too). `attributes[i]`,
// when given and not empty, holds the unit's carried attributes (pipeline/attribute_transfer.h):
// glTF output then splits the vertices at its seams and stores every channel, and NORMAL when it
// has one; other vertex normals are recomputed. Attributes that remeshing cannot carry over are
// dropped (named in the warnings, as are skins whose joints go). Throws std::invalid_argument
// when outputs.size() != source.units.size() or a non-empty `attributes` differs in size, for
// Draco bits outside 1..30 or a format that cannot be written (unknown, drc).
EncodedOutput encode_output(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                            const WriteOptions& options,
                            const std::vector<VertexAttributes>& attributes = {});

// The file's bytes around `encoded`, which must come from encode_output with
// the same `source`. glTF output keeps the source's scenes, nodes, materials,
// names and extras, and stores `report_json` (a JSON text, empty: none) as
// asset.extras.nonobtuse_report; the simple formats have no place for it.
std::string assemble_output(const MeshDocument& source, const EncodedOutput& encoded,
                            std::string_view report_json = {});

// encode_output, then assemble_output with options.report_json.
WriteResult write_mesh(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                       const WriteOptions& options = {},
                       const std::vector<VertexAttributes>& attributes = {});

}  // namespace nonobtuse
