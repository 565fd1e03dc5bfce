// The edge of the service: turning a request's options and body into core
// options and a decoded mesh, or into an ApiError. Everything a client sends
// passes through here first (and the fuzzer drives it directly).
#pragma once

#include "api_error.h"
#include "io/mesh_document.h"
#include "jobs/job.h"

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse::server {

// Options named as in proto/schemas/job_options.schema.json, from query
// parameters (string values) or from a JSON object. Throws ApiError 400
// invalid_options naming the field; callback_url is only syntax-checked here.
JobSpec parse_job_options(const std::multimap<std::string, std::string>& params);
JobSpec parse_job_options_json(std::string_view json_text);
// Query parameters of GET .../result: format, draco, draco_bits.
WriteOptions parse_result_options(const std::multimap<std::string, std::string>& params,
                                  const WriteOptions& stored);

// The mesh format of an upload from its media type (parameters ignored), a
// part's file name, and otherwise its first bytes. Only glb, gltf and drc are
// accepted. Throws ApiError 415 (unsupported_media_type, unknown_format).
MeshFormat upload_format(std::string_view content_type, std::string_view filename,
                         std::string_view bytes);

struct UploadLimits {
  uint64_t max_triangles = 10'000'000;  // declared triangles; checked before decoding
  uint64_t max_buffer_bytes = 256ull << 20;
};

// Decodes an upload (never reads local files). InputError becomes ApiError:
// too_large -> 413, unknown_format -> 415, the other codes -> 422.
MeshDocument decode_upload(std::string_view bytes, MeshFormat format, const UploadLimits& limits);

}  // namespace nonobtuse::server
