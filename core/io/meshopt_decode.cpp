// meshoptimizer's codecs (Kapoulkine, EXT_meshopt_compression, Appendix A and B), through the
// library: the decoders are written to be safe on untrusted input (they never read or write out
// of bounds), but may leave garbage in the output, which the glTF reader checks like any other
// data (indices against the vertex count, positions for finiteness).
#include "io/meshopt_decode.h"

#include "mesh/input_error.h"

#include <meshoptimizer.h>

namespace nonobtuse {

namespace {

// The first byte of each stream: 0xa0 | version for attributes, 0xe0 | version for triangles,
// 0xd0 | version for index sequences. 0.18 decodes attribute version 0 and index versions 0
// and 1; KHR_meshopt_compression also allows attribute version 1 (meshoptimizer 0.23 and later).
struct Codec {
  unsigned char magic;
  int max_version;
  const char* name;
};

Codec codec_of(MeshoptMode mode) {
  switch (mode) {
    case MeshoptMode::kAttributes:
      return {0xa0, 0, "attribute"};
    case MeshoptMode::kTriangles:
      return {0xe0, 1, "triangle"};
    case MeshoptMode::kIndices:
      return {0xd0, 1, "index sequence"};
  }
  return {0, 0, ""};
}

}  // namespace

std::string decode_meshopt(std::string_view compressed, uint64_t count, uint64_t stride,
                           MeshoptMode mode, MeshoptFilter filter, const std::string& where) {
  const Codec codec = codec_of(mode);
  const auto* data = reinterpret_cast<const unsigned char*>(compressed.data());
  if (!compressed.empty() && (data[0] & 0xf0) == codec.magic &&
      (data[0] & 0x0f) > codec.max_version) {
    throw InputError(InputErrorCode::kUnsupported,
                     where + ": meshopt " + codec.name + " codec version " +
                         std::to_string(data[0] & 0x0f) + " is not supported (up to " +
                         std::to_string(codec.max_version) + ")");
  }
  std::string out(count * stride, '\0');
  int rc = 0;
  switch (mode) {
    case MeshoptMode::kAttributes:
      rc = meshopt_decodeVertexBuffer(out.data(), count, stride, data, compressed.size());
      break;
    case MeshoptMode::kTriangles:
      rc = meshopt_decodeIndexBuffer(out.data(), count, stride, data, compressed.size());
      break;
    case MeshoptMode::kIndices:
      rc = meshopt_decodeIndexSequence(out.data(), count, stride, data, compressed.size());
      break;
  }
  if (rc != 0) {
    throw InputError(InputErrorCode::kMalformed,
                     where + ": the meshopt " + codec.name + " stream (" +
                         std::to_string(compressed.size()) + " bytes, " + std::to_string(count) +
                         " elements of " + std::to_string(stride) +
                         " bytes) does not decode (error " + std::to_string(rc) + ")");
  }
  switch (filter) {
    case MeshoptFilter::kNone:
      break;
    case MeshoptFilter::kOctahedral:
      meshopt_decodeFilterOct(out.data(), count, stride);
      break;
    case MeshoptFilter::kQuaternion:
      meshopt_decodeFilterQuat(out.data(), count, stride);
      break;
    case MeshoptFilter::kExponential:
      meshopt_decodeFilterExp(out.data(), count, stride);
      break;
  }
  return out;
}

}  // namespace nonobtuse
