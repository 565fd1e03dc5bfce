// Internal to core/io: the parsed glTF JSON and its loaded buffers, shared by
// the reader (which fills it) and the writer (which rebuilds around it).
#pragma once

#include "io/mesh_document.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace nonobtuse {

class GltfSource {
 public:
  nlohmann::json json;
  std::vector<std::string> buffers;  // bytes of buffers[i], fully loaded and size-checked
  // Bytes of images[i] when its uri is a file next to the .gltf (the writer embeds them), else
  // empty; may be shorter than the images list.
  std::vector<std::string> images;
};

}  // namespace nonobtuse
