#include "web_page.h"

#include "embedded_files.h"

#include <array>
#include <string>
#include <string_view>
#include <utility>

namespace nonobtuse::server {

namespace {

// The Draco decoder runs as WebAssembly in a worker that DRACOLoader builds
// from a blob: URL. GLTFLoader fetches a file's images (and a .gltf's
// buffers) from the blob: URLs it makes of a GLB's buffer views and from
// data: URIs: connect-src takes those two local schemes, which only reach
// bytes the page already holds. Everything else comes from this origin.
constexpr const char* kPagePolicy =
    "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src blob:; "
    "img-src 'self' data: blob:; connect-src 'self' blob: data:; style-src 'self'; "
    "object-src 'none'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

// By extension; what web/build.mjs writes, and octet-stream for anything else.
std::string_view web_media_type(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 9> kTypes = {{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".wasm", "application/wasm"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".txt", "text/plain; charset=utf-8"},
      {".map", "application/json"},
  }};
  for (const auto& [ext, type] : kTypes) {
    if (name.ends_with(ext)) return type;
  }
  return "application/octet-stream";
}

void serve(const httplib::Request& req, httplib::Response& res, std::string_view name) {
  // A lookup in the compiled-in table, never a file system path: "..", "%2e"
  // and the like simply name no file.
  const EmbeddedFile* file = embedded_web_file(name);
  if (!file) {
    res.status = 404;  // the error handler gives it the API's error shape
    return;
  }
  std::string etag(1, '"');  // appended, not operator+: g++ 12 misreads that as -Wrestrict
  etag.append(file->sha256.substr(0, 32)).push_back('"');
  // assets/ names carry a content hash (web/build.mjs): they never change, so
  // browsers keep them; index.html names the current ones and is revalidated.
  const bool immutable = name.starts_with("assets/");
  res.set_header("Cache-Control", immutable ? "public, max-age=31536000, immutable" : "no-cache");
  res.set_header("ETag", etag);
  res.set_header("X-Content-Type-Options", "nosniff");
  if (name == "index.html") {
    res.set_header("Content-Security-Policy", kPagePolicy);
    res.set_header("Referrer-Policy", "no-referrer");
  }
  if (req.get_header_value("If-None-Match") == etag) {
    res.status = 304;
    return;
  }
  res.status = 200;
  res.set_content(std::string(file->bytes), std::string(web_media_type(name)));
}

}  // namespace

void install_web_page(httplib::Server& http) {
  http.Get("/", [](const httplib::Request& req, httplib::Response& res) {
    serve(req, res, "index.html");
  });
  http.Get(R"(/(assets/[^?#]+))", [](const httplib::Request& req, httplib::Response& res) {
    serve(req, res, std::string(req.matches[1]));
  });
}

}  // namespace nonobtuse::server
