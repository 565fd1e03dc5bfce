// Internal to core/io: the glTF side of carrying vertex attributes (mesh/vertex_attributes.h)
// through a remesh, and the document fixes that come with it, so that gltf_read.cpp and
// gltf_write.cpp only call in here.
#pragma once

#include "io/gltf_source.h"
#include "mesh/vertex_attributes.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

// Attributes the reader keeps per vertex: TEXCOORD_n, COLOR_n, NORMAL, JOINTS_n, WEIGHTS_n and
// application attributes (`_` prefix). TANGENT is not among them (it is dropped: glTF viewers
// compute MikkTSpace tangents when it is absent).
bool is_carried_attribute(std::string_view name);

// One attribute of an output primitive, as stored.
struct EncodedChannel {
  std::string name;
  nlohmann::json accessor;  // without bufferView
  std::string bytes;        // tightly packed elements (plain primitives)
  int draco_id = -1;        // unique id in the Draco bitstream (Draco primitives)
};

// The welded output with its vertices split at seams: vertex a of the result is attribute vertex a.
TriangleMesh split_at_seams(const TriangleMesh& welded, const VertexAttributes& attributes);
// Per attribute vertex: the transferred NORMAL when there is one, else the welded mesh's smooth
// normals (what the writer stores for units without attributes).
std::vector<Vec3> split_normals(const VertexAttributes& attributes,
                                const std::vector<Vec3>& smooth);
// Every channel but NORMAL and the morph deltas as accessor + bytes. Joints and integer ids keep
// their input type when its elements fill whole 4-byte words (glTF's vertex alignment); the rest is
// float32.
std::vector<EncodedChannel> encode_channels(const VertexAttributes& attributes);

// Reads the bytes of every image whose uri is a relative file next to the .gltf (not for uploads:
// ReadOptions::allow_external_files), so that the writer can embed them. Unreadable files are
// left to the uri (and named in `warnings`).
void load_external_images(GltfSource& source, const std::filesystem::path& dir,
                          bool allow_external_files, std::vector<std::string>& warnings);

// Embeds the loaded external images: a buffer view (from `add_view`) in a .glb, a data URI in a
// .gltf, so that no relative uri dangles wherever the output is written.
void embed_external_images(nlohmann::json& doc, const GltfSource& source, bool glb,
                           const std::function<size_t(std::string_view)>& add_view);

// Extensions of a replaced primitive that name attributes it no longer has (EXT_mesh_features
// feature ids, EXT_structural_metadata property attributes) are removed; returns their names.
std::vector<std::string> drop_dangling_attribute_extensions(const nlohmann::json& doc,
                                                            nlohmann::json& primitive);

// Visits the buffer views that root-level extensions reference (EXT_structural_metadata's
// property tables), so that assembly keeps and renumbers them with the rest.
void for_each_extension_buffer_view_ref(nlohmann::json& doc,
                                        const std::function<void(nlohmann::json&)>& visit);

}  // namespace nonobtuse
