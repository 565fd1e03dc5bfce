#include "mesh/input_error.h"

namespace nonobtuse {

const char* to_string(InputErrorCode code) {
  switch (code) {
    case InputErrorCode::kUnreadable:
      return "unreadable";
    case InputErrorCode::kUnknownFormat:
      return "unknown_format";
    case InputErrorCode::kTruncated:
      return "truncated";
    case InputErrorCode::kBadMagic:
      return "bad_magic";
    case InputErrorCode::kMalformed:
      return "malformed";
    case InputErrorCode::kOutOfRange:
      return "out_of_range";
    case InputErrorCode::kUnsupported:
      return "unsupported";
    case InputErrorCode::kNonFinite:
      return "non_finite";
    case InputErrorCode::kEmpty:
      return "empty";
    case InputErrorCode::kDracoDecodeFailed:
      return "draco_decode_failed";
    case InputErrorCode::kTooLarge:
      return "too_large";
  }
  return "unknown";
}

}  // namespace nonobtuse
