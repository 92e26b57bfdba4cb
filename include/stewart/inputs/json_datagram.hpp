// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The JSON datagram format: one stream sample per datagram, with the fields of the socket's `stream`
// request ({"t": <s>, "pose": [x, y, z, roll, pitch, yaw]}; "cmd": "stream" may be given), checked by
// the same parser as the socket (daemon/protocol.hpp). The pose is absolute, in the base frame.
//
// Not allocation-free (JSON parsing allocates): runs on the UDP receiver thread, never on the loop.

#include <cstdint>
#include <span>

#include "stewart/inputs/input_sample.hpp"

namespace stewart::inputs {

/// kAbsolutePose with has_time, or kBadJson / kNotFinite / kOutOfRange. Never throws.
DecodeResult decode_json_datagram(std::span<const std::uint8_t> packet) noexcept;

}  // namespace stewart::inputs
