// glTF 2.0 reading, behind read_mesh_file/bytes (internal to core/io: call those).
//
// Read: a .glb (container version 2: a JSON chunk first, then an optional BIN chunk; unknown
// chunks skipped) or a .gltf (JSON with base64 data URIs, or relative buffer files next to it
// when ReadOptions::allow_external_files). Each TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN
// primitive becomes one unit: POSITION and indices, or its KHR_draco_mesh_compression bitstream;
// strips and fans become triangles with their winding; the unit is welded by mesh/weld.h's rule.
// POINTS and LINES primitives, images, animations and skins are checked and kept for the writer,
// as is the whole JSON document; images that are files next to a .gltf are read so that the
// writer can embed them. TEXCOORD_n, COLOR_n, NORMAL, JOINTS_n, WEIGHTS_n and `_` attributes of
// plain primitives are kept per vertex (MeshUnit::vertex_attributes, with the seams the file
// stores), and so are the POSITION and NORMAL deltas of morph targets (gltf_morph_targets.h; of
// Draco primitives too, whose target accessors follow the decoded order); TANGENT (of the
// primitive or its targets) and the further attributes of Draco primitives are dropped with a
// warning. Every offset and count is checked before it is used.
// - Accessors: any layout (strides, offsets), any component type, normalized or not (so
//   KHR_mesh_quantization's integer positions read as their integer or normalized values); an
//   accessor without bufferView reads as zeros; sparse substitutions are applied. Every
//   accessor's elements and sparse substitutions, used or not, must lie inside their views.
//   Empty data that glTF's minimums forbid but exporters write is accepted: an accessor of
//   count 0, a buffer of byteLength 0 without uri. A triangle primitive that holds no triangle
//   is kept for the writer as it is, like points and lines.
// - EXT_meshopt_compression / KHR_meshopt_compression: every compressed buffer view is decoded
//   (attribute, triangle and index codecs, octahedral, quaternion and exponential filters) into a
//   buffer of its own when the file is read, so the document then holds plain views and no longer
//   lists the extension; fallback buffers need no data.
// - Required extensions: the geometry encodings above, and those that change no geometry, which
//   pass through to the output untouched (all KHR_materials_*, KHR_texture_transform,
//   KHR_texture_basisu, EXT_texture_webp, EXT_texture_avif, MSFT_texture_dds, KHR_lights_punctual,
//   EXT_lights_image_based, KHR_materials_variants, KHR_xmp_json_ld, KHR_animation_pointer, ...;
//   the list, with why each is safe, is is_readable_extension in gltf_read.cpp). Extensions that
//   are used but not required always pass through.
//
// Refused, with an InputError whose message starts with the name and says which object and field
// is at fault:
// - kBadMagic: a GLB without the "glTF" magic;
// - kTruncated: a GLB header, chunk or buffer that ends early, no JSON chunk;
// - kMalformed: broken JSON (also numbers beyond double range, nesting deeper than 64 levels),
//   a first chunk that is no JSON, no asset.version, fields of the wrong type, invalid accessor
//   types, strides or modes, indices of no unsigned integer type or not a multiple of 3 for
//   TRIANGLES, no POSITION, bad base64, a meshopt view that breaks the extension's layout rules
//   or does not decode, a view that points at a fallback buffer without being compressed;
// - kUnsupported: another GLB container version, glTF 1.x, a required extension not listed
//   above (the message names it), a meshopt bitstream version or filter (COLOR) that
//   meshoptimizer 0.18 does not decode, data URIs without base64, external files where they are
//   not allowed or outside the file's directory;
// - kMalformed also: a node tree that is no forest (a node with two parents or that is its own
//   ancestor), node matrices or TRS fields of the wrong size (gltf_scene.h, which gives each
//   unit the world matrices of the nodes that draw it);
// - kOutOfRange: a reference to an object that does not exist, a view outside its buffer, an
//   accessor or its sparse substitutions outside their views, an index at or beyond the vertex
//   count;
// - kNonFinite: a NaN or Inf position;
// - kTooLarge: buffers over ReadOptions::max_buffer_bytes (decoded meshopt views count too),
//   triangles over max_triangles, an accessor without bufferView that declares more elements
//   than the buffers hold bytes;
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
