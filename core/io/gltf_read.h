// glTF 2.0 reading, behind read_mesh_file/bytes (internal to core/io: call those).
//
// Read: a .glb (container version 2: a JSON chunk first, then an optional BIN chunk; unknown
// chunks skipped) or a .gltf (JSON with base64 data URIs, or relative buffer files next to it
// when ReadOptions::allow_external_files). Each TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN
// primitive becomes one unit: POSITION (any accessor layout: strides, offsets, sparse,
// normalized integers) and indices, or its KHR_draco_mesh_compression bitstream; strips and fans
// become triangles with their winding; the unit is welded by mesh/weld.h's rule. POINTS and
// LINES primitives, images, animations and skins are checked and kept for the writer, as is the
// whole JSON document. Attributes other than POSITION and NORMAL, and morph targets, are dropped
// with a warning. Every offset and count is checked before it is used.
//
// Refused, with an InputError whose message starts with the name and says which object and field
// is at fault:
// - kBadMagic: a GLB without the "glTF" magic;
// - kTruncated: a GLB header, chunk or buffer that ends early, no JSON chunk;
// - kMalformed: broken JSON (also numbers beyond double range, nesting deeper than 64 levels),
//   a first chunk that is no JSON, no asset.version, fields of the wrong type, invalid accessor
//   types, strides or modes, indices of no unsigned integer type or not a multiple of 3 for
//   TRIANGLES, no POSITION, bad base64;
// - kUnsupported: another GLB container version, glTF 1.x, a required extension other than
//   KHR_draco_mesh_compression, KHR_mesh_quantization, KHR_materials_unlit and
//   KHR_texture_transform, data URIs without base64, external files where they are not allowed
//   or outside the file's directory;
// - kMalformed also: a node tree that is no forest (a node with two parents or that is its own
//   ancestor), node matrices or TRS fields of the wrong size (gltf_scene.h, which gives each
//   unit the world matrices of the nodes that draw it);
// - kOutOfRange: a reference to an object that does not exist, a view outside its buffer, an
//   accessor outside its view, an index at or beyond the vertex count;
// - kNonFinite: a NaN or Inf position;
// - kTooLarge: buffers over ReadOptions::max_buffer_bytes, triangles over max_triangles;
// - kEmpty: no triangle primitive; kUnreadable: an external buffer file that cannot be opened;
// - kDracoDecodeFailed and the rest of draco_codec.h's codes for Draco primitives.
#pragma once

#include "io/mesh_document.h"

#include <filesystem>
#include <string_view>

namespace nonobtuse {

// `dir` resolves relative buffer URIs (empty: external files are refused).
MeshDocument read_glb(std::string_view bytes, const std::string& name, const ReadOptions& options,
                      const std::filesystem::path& dir);
MeshDocument read_gltf_json(std::string_view bytes, const std::string& name,
                            const ReadOptions& options, const std::filesystem::path& dir);

}  // namespace nonobtuse
