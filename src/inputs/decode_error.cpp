// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/decode_error.hpp"

namespace stewart::inputs {

const char* to_string(DecodeError error) noexcept {
  switch (error) {
    case DecodeError::kNone:
      return "none";
    case DecodeError::kTooShort:
      return "too_short";
    case DecodeError::kTooLong:
      return "too_long";
    case DecodeError::kBadHeader:
      return "bad_header";
    case DecodeError::kBadTrailer:
      return "bad_trailer";
    case DecodeError::kBadMagic:
      return "bad_magic";
    case DecodeError::kBadVersion:
      return "bad_version";
    case DecodeError::kBadReserved:
      return "bad_reserved";
    case DecodeError::kBadNumber:
      return "bad_number";
    case DecodeError::kBadSeparator:
      return "bad_separator";
    case DecodeError::kNotFinite:
      return "not_finite";
    case DecodeError::kOutOfRange:
      return "out_of_range";
    case DecodeError::kBadJson:
      return "bad_json";
    case DecodeError::kCount:
      break;
  }
  return "unknown";
}

}  // namespace stewart::inputs
