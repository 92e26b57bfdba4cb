// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/json_datagram.hpp"

#include <string_view>

#include "daemon/protocol.hpp"

namespace stewart::inputs {

DecodeResult decode_json_datagram(std::span<const std::uint8_t> packet) noexcept {
  using daemon::protocol::ErrorCode;
  DecodeResult result;
  try {
    const std::string_view text(reinterpret_cast<const char*>(packet.data()), packet.size());
    const auto parsed = daemon::protocol::parse_stream_datagram(text);
    if (!parsed.request) {
      result.error = parsed.error.code == ErrorCode::kNotFinite    ? DecodeError::kNotFinite
                     : parsed.error.code == ErrorCode::kOutOfRange ? DecodeError::kOutOfRange
                                                                   : DecodeError::kBadJson;
      return result;
    }
    result.sample.kind = InputSample::Kind::kAbsolutePose;
    result.sample.has_time = true;
    result.sample.time = parsed.request->t;
    for (std::size_t i = 0; i < kAxes; ++i)
      result.sample.values[i] = parsed.request->pose[static_cast<int>(i)];
  } catch (...) {  // std::bad_alloc: the packet is lost, the receiver goes on
    result = DecodeResult{};
    result.error = DecodeError::kBadJson;
  }
  return result;
}

}  // namespace stewart::inputs
