// Internal to core/io: the bitstreams of EXT_meshopt_compression and KHR_meshopt_compression
// (meshoptimizer's vertex, index and index-sequence codecs and its post-decode filters), decoded
// with Debian's libmeshoptimizer 0.18. gltf_read.cpp reads and checks the extension's JSON and
// calls this for each compressed buffer view.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace nonobtuse {

enum class MeshoptMode { kAttributes, kTriangles, kIndices };
enum class MeshoptFilter { kNone, kOctahedral, kQuaternion, kExponential };

// The view's decoded bytes: `count` elements of `stride` bytes.
// \pre the layout rules of the extension hold (gltf_read.cpp checks them): kAttributes with a
//      stride that is a multiple of 4 up to 256; kTriangles/kIndices with stride 2 or 4 and no
//      filter; kTriangles with a count that is a multiple of 3; kOctahedral with stride 4 or 8,
//      kQuaternion with 8, kExponential with a multiple of 4.
// Throws InputError (message starting with `where`): kUnsupported for a bitstream version this
// decoder does not know (named in the message), kMalformed for a stream the decoder rejects.
std::string decode_meshopt(std::string_view compressed, uint64_t count, uint64_t stride,
                           MeshoptMode mode, MeshoptFilter filter, const std::string& where);

}  // namespace nonobtuse
