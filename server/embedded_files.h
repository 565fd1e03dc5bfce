// Files compiled into the server (see embed_files.cmake): proto/'s contract, so
// the served contract is the one the binary was built and tested against, and
// the built web page, so the binary (and the Docker image) serves it alone.
#pragma once

#include <string_view>

namespace nonobtuse::server {

struct EmbeddedFile {
  std::string_view bytes;
  std::string_view sha256;  // hex, of bytes: the page's ETag
};

// "openapi.yaml" or "schemas/NAME.schema.json"; null when there is no such file.
const EmbeddedFile* embedded_file(std::string_view name);

// A file of the built web page ("index.html", "assets/..."); null when there is none.
const EmbeddedFile* embedded_web_file(std::string_view name);

}  // namespace nonobtuse::server
