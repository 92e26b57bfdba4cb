// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/dof_packet.hpp"

#include <cmath>

#include "byte_codec.hpp"

namespace stewart::inputs {
namespace {
constexpr std::uint8_t kMagic[4] = {'S', 'T', 'W', 'D'};
constexpr std::size_t kValuesAt = 12;
// Packet order of the six floats -> Axis.
constexpr Axis kOrder[kAxes] = {Axis::kRoll,  Axis::kPitch, Axis::kYaw,
                                Axis::kSurge, Axis::kSway,  Axis::kHeave};
}  // namespace

DecodeResult decode_dof_packet(std::span<const std::uint8_t> packet) noexcept {
  DecodeResult result;
  if (packet.size() < kDofPacketBytes) {
    // A short packet with the wrong magic is more likely another format than a truncated DOF packet.
    bool magic = packet.size() >= 4;
    for (std::size_t i = 0; magic && i < 4; ++i) magic = packet[i] == kMagic[i];
    result.error = magic || packet.size() < 4 ? DecodeError::kTooShort : DecodeError::kBadMagic;
    return result;
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (packet[i] != kMagic[i]) {
      result.error = DecodeError::kBadMagic;
      return result;
    }
  }
  if (packet[4] != kDofVersion) {
    result.error = DecodeError::kBadVersion;
    return result;
  }
  if (packet[5] != 0 || packet[6] != 0 || packet[7] != 0) {
    result.error = DecodeError::kBadReserved;
    return result;
  }
  if (packet.size() > kDofPacketBytes) {
    result.error = DecodeError::kTooLong;
    return result;
  }
  result.sample.kind = InputSample::Kind::kAxisValues;
  result.sample.has_sequence = true;
  result.sample.sequence = detail::read_unsigned(packet.data() + 8, 4, true);
  for (std::size_t i = 0; i < kAxes; ++i) {
    const float v = detail::read_float32(packet.data() + kValuesAt + 4 * i, true);
    if (!std::isfinite(v)) {
      result.error = DecodeError::kNotFinite;
      return result;
    }
    result.sample.values[static_cast<std::size_t>(kOrder[i])] = v;
  }
  return result;
}

std::size_t encode_dof_packet(std::uint32_t sequence, const AxisValues& values,
                              std::span<std::uint8_t> out) noexcept {
  if (out.size() < kDofPacketBytes) return 0;
  for (std::size_t i = 0; i < 4; ++i) out[i] = kMagic[i];
  out[4] = kDofVersion;
  out[5] = out[6] = out[7] = 0;
  detail::write_unsigned(out.data() + 8, sequence, 4, true);
  for (std::size_t i = 0; i < kAxes; ++i) {
    detail::write_float32(out.data() + kValuesAt + 4 * i,
                          static_cast<float>(values[static_cast<std::size_t>(kOrder[i])]), true);
  }
  return kDofPacketBytes;
}

}  // namespace stewart::inputs
