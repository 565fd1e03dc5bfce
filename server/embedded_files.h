// Files of proto/ compiled into the server (see embed_files.cmake), so the
// served contract is the one the binary was built and tested against.
#pragma once

#include <string_view>

namespace nonobtuse::server {

// "openapi.yaml" or "schemas/NAME.schema.json"; null when there is no such file.
const std::string_view* embedded_file(std::string_view name);

}  // namespace nonobtuse::server
