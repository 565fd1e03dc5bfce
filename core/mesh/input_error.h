// Typed errors for bad user data. Every decoder in core/io throws InputError
// (never crashes, never returns a silently wrong mesh); the CLI maps it to exit
// code 3 and the server to a 4xx with the stable code string.
#pragma once

#include <stdexcept>
#include <string>

namespace nonobtuse {

enum class InputErrorCode {
  kUnreadable,         // file cannot be opened or read
  kUnknownFormat,      // extension / magic not recognised
  kTruncated,          // data ends before a declared size
  kBadMagic,           // wrong file signature
  kMalformed,          // syntax error (JSON, OBJ line, PLY header, ...)
  kOutOfRange,         // offsets, sizes or indices outside their container
  kUnsupported,        // valid file using something we do not handle
  kNonFinite,          // NaN or Inf coordinate
  kEmpty,              // no triangles at all (e.g. only points or lines)
  kDracoDecodeFailed,  // Draco bitstream rejected by the decoder
  kTooLarge,           // declared sizes above the configured limits
};

// Stable machine-readable name, e.g. "out_of_range"; used in JSON errors.
const char* to_string(InputErrorCode code);

class InputError : public std::runtime_error {
 public:
  InputError(InputErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  InputErrorCode code() const { return code_; }

 private:
  InputErrorCode code_;
};

}  // namespace nonobtuse
