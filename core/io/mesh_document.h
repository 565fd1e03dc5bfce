// What core/io reads: one or more remeshing units (the triangle primitives of
// a glTF file, or the single mesh of an OBJ/PLY/OFF/STL/DRC file) and, for
// glTF, the document around them so that the writer can keep scenes, nodes,
// materials, names and extras.
#pragma once

#include "mesh/triangle_mesh.h"
#include "mesh/vertex_attributes.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace nonobtuse {

enum class MeshFormat { kUnknown, kGlb, kGltf, kDraco, kObj, kPly, kOff, kStl };

const char* to_string(MeshFormat format);
// From a file name's extension (case-insensitive); kUnknown otherwise.
MeshFormat format_from_path(const std::string& path);
// From the first bytes (magic numbers, JSON, text headers); kUnknown otherwise.
MeshFormat sniff_format(std::string_view bytes);

struct MeshUnit {
  std::string name;    // e.g. "mesh 0 'Bunny' primitive 0"
  int gltf_mesh = -1;  // glTF mesh and primitive index, -1 for other formats
  int gltf_primitive = -1;
  TriangleMesh mesh;          // welded by position, in the primitive's local space
  size_t input_vertices = 0;  // vertex count before welding
  // World matrices of the scene nodes that draw this unit's glTF mesh (skinned nodes left out);
  // empty for the other formats and for a mesh no scene draws.
  std::vector<Eigen::Affine3d> instances;
  // Set when `mesh` was moved out of the primitive's own space (pipeline/view_space.h): the
  // writers store positions through its inverse, so the file keeps its node tree unchanged.
  std::optional<Eigen::Affine3d> to_world;
  // A glTF primitive's TEXCOORD_n, COLOR_n, NORMAL, JOINTS_n/WEIGHTS_n and `_` attributes, or an
  // OBJ's `vt`/`vn` as TEXCOORD_0/NORMAL (corner_attributes.h), per corner of `mesh.triangles`
  // (see vertex_attributes.h); empty when it has none of them.
  VertexAttributes vertex_attributes;
};

class GltfSource;  // the parsed glTF document and its buffers (opaque)

struct MeshDocument {
  MeshFormat format = MeshFormat::kUnknown;
  std::vector<MeshUnit> units;
  std::vector<std::string> warnings;       // e.g. attributes that will not be carried over
  std::shared_ptr<const GltfSource> gltf;  // null unless format is glb/gltf

  // All units as one mesh (vertex indices offset), for whole-file reports.
  TriangleMesh combined() const;
  size_t triangle_count() const;
};

struct ReadOptions {
  // Resolve a .gltf's relative buffer URIs against the file's directory. Off
  // for uploads: a document from the network must not read local files.
  bool allow_external_files = true;
  uint64_t max_triangles = 50'000'000;  // refuse larger inputs before decoding them
  uint64_t max_buffer_bytes = 2ull << 30;
};

// What each format reads and refuses (and with which InputErrorCode) is in its header:
// gltf_read.h (glb, gltf), draco_codec.h (drc), obj_format.h, off_format.h, ply_format.h,
// stl_format.h. Every unit of a glTF or drc file, and every STL, is welded by mesh/weld.h's rule;
// OBJ, PLY and OFF keep their vertices as the file lists them.

// Reads a mesh file. Format from the extension, else sniffed. Throws InputError.
MeshDocument read_mesh_file(const std::string& path, const ReadOptions& options = {});
// Reads bytes (e.g. an upload). `format` kUnknown = sniff; `name` names it in errors.
MeshDocument read_mesh_bytes(std::string_view bytes, const std::string& name,
                             MeshFormat format = MeshFormat::kUnknown,
                             const ReadOptions& options = {});

}  // namespace nonobtuse
