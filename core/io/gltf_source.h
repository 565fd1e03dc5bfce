// Internal to core/io: the parsed glTF JSON and its loaded buffers, shared by
// the reader (which fills it) and the writer (which rebuilds around it).
#pragma once

#include "io/mesh_document.h"

#include <nlohmann/json.hpp>

#include <cctype>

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

// A relative URI's %XX escapes decoded (what a file name in a .gltf's "uri" means on disk);
// both the buffer and the image readers resolve their files through it.
inline std::string percent_decoded(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

}  // namespace nonobtuse
