// The browser page at / (web/, built and embedded at build time): its files
// with their media types and cache headers. Not part of the /v1 contract; the
// page itself only talks to the server through /v1.
#pragma once

#include <httplib.h>

#include <string_view>

namespace nonobtuse::server {

void install_web_page(httplib::Server& http);

// Media type of a page file by its extension (application/octet-stream if unknown).
std::string_view web_media_type(std::string_view name);

}  // namespace nonobtuse::server
