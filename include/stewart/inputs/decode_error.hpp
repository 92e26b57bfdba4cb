// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Why an input packet was refused. The daemon counts packets by these reasons (status
// inputs.udp.malformed), so each reason says what a sender engineer has to fix.

#include <cstddef>
#include <cstdint>

namespace stewart::inputs {

enum class DecodeError : std::uint8_t {
  kNone,
  kTooShort,      ///< fewer bytes than the format needs
  kTooLong,       ///< more bytes than the format has (binary formats have one exact length)
  kBadHeader,     ///< the header bytes differ from the configured ones
  kBadTrailer,    ///< the trailer bytes differ from the configured ones
  kBadMagic,      ///< DOF packet: not "STWD"
  kBadVersion,    ///< DOF packet: a version this daemon does not read
  kBadReserved,   ///< DOF packet: reserved bytes not zero
  kBadNumber,     ///< text form: an axis value is not a decimal number
  kBadSeparator,  ///< text form: missing separator, axis prefix or terminator
  kNotFinite,     ///< NaN or infinity
  kOutOfRange,    ///< a value outside its raw range (float32 / text) or the protocol limits (JSON)
  kBadJson,       ///< JSON datagram: not valid JSON, not an object, or not a stream sample
  kCount,         ///< number of reasons (array size), not a reason
};
inline constexpr std::size_t kDecodeErrorCount = static_cast<std::size_t>(DecodeError::kCount);

/// Stable lower-case name ("too_short"), used as the key in `status`. Any thread, no allocation.
const char* to_string(DecodeError error) noexcept;

}  // namespace stewart::inputs
