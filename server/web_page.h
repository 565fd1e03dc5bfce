// The browser page at / (web/, built and embedded at build time): its files
// with their media types and cache headers. Not part of the /v1 contract; the
// page itself only talks to the server through /v1.
#pragma once

#include <httplib.h>

namespace nonobtuse::server {

void install_web_page(httplib::Server& http);

}  // namespace nonobtuse::server
