// Internal to core/io: the glTF entry points behind read_mesh_file/bytes.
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
