// libFuzzer target for the upload path: media type / magic sniffing, then the
// core decoders (glb, gltf, drc) with the server's limits. Any crash, hang,
// sanitizer report or exception other than ApiError is a finding.
//
// Build with clang: cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
//   -DNONOBTUSE_BUILD_FUZZERS=ON; run: build-fuzz/bin/fuzz_upload CORPUS_DIR
#include "upload.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nonobtuse;
  using namespace nonobtuse::server;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    // The first byte picks how the upload is labelled, as clients label it in different ways.
    static const char* const kTypes[] = {"", "application/octet-stream", "model/gltf-binary",
                                         "model/gltf+json", "application/x-draco"};
    const std::string_view type = size ? kTypes[data[0] % 5] : "";
    const MeshFormat format = upload_format(type, "", bytes);
    decode_upload(bytes, format, {.max_triangles = 1'000'000, .max_buffer_bytes = 64ull << 20});
  } catch (const ApiError&) {
  }
  try {
    parse_job_options_json(bytes);
  } catch (const ApiError&) {
  }
  return 0;
}
