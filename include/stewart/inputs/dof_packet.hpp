// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// stewartd's own binary input format, the DOF packet (docs/inputs.md "DOF packet"): 36 bytes,
// big-endian (network order):
//
//   offset  size  field
//   0       4     magic "STWD" (0x53 0x54 0x57 0x44)
//   4       1     version, 1
//   5       3     reserved, 0
//   8       4     sequence counter, uint32, +1 per packet, wraps (serial number arithmetic)
//   12      24    six float32: roll, pitch, yaw [rad], surge, sway, heave [m], offsets from neutral
//
// decode / encode: noexcept, no allocation (usable on any thread).

#include <cstddef>
#include <cstdint>
#include <span>

#include "stewart/inputs/input_sample.hpp"

namespace stewart::inputs {

inline constexpr std::size_t kDofPacketBytes = 36;
inline constexpr std::uint8_t kDofVersion = 1;

/// Decodes one DOF packet (kAxes with has_sequence).
DecodeResult decode_dof_packet(std::span<const std::uint8_t> packet) noexcept;

/// Writes one DOF packet into `out` (at least kDofPacketBytes). Returns the bytes written (36), or 0
/// when `out` is too small.
std::size_t encode_dof_packet(std::uint32_t sequence, const AxisValues& values,
                              std::span<std::uint8_t> out) noexcept;

}  // namespace stewart::inputs
