// Writing remeshed units back out: glTF (.glb/.gltf, optionally with
// KHR_draco_mesh_compression) around the source document, or the simple
// formats (.obj/.ply/.off/.stl) for the combined mesh.
#pragma once

#include "io/mesh_document.h"

#include <string>
#include <vector>

namespace nonobtuse {

struct WriteOptions {
  MeshFormat format = MeshFormat::kGlb;  // glb, gltf, obj, ply, off or stl
  bool draco = false;                    // glTF only: KHR_draco_mesh_compression primitives
  int draco_position_bits = 16;          // position quantisation, 1..30 bits
  std::string report_json =
      {};  // glTF only: stored as asset.extras.nonobtuse_report when non-empty
};

struct WriteResult {
  std::string bytes;
  std::vector<std::string> warnings;  // what the format could not keep
  // The geometry a reader of `bytes` gets back, all units combined: differs from
  // the input only where Draco quantised positions (or STL rounded to float).
  TriangleMesh decoded;
  // Largest vertex move from float32 storage; -1 with Draco, which reorders
  // and merges vertices (measure the surface distance instead).
  double max_position_shift = 0;
};

// Writes `outputs[i]` in place of `source.units[i]`. glTF output keeps the
// source's scenes, nodes, materials, names and extras; vertex normals are
// recomputed; attributes that remeshing cannot carry over are dropped and
// listed in the warnings. \pre outputs.size() == source.units.size().
WriteResult write_mesh(const MeshDocument& source, const std::vector<TriangleMesh>& outputs,
                       const WriteOptions& options = {});

}  // namespace nonobtuse
