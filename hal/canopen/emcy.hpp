// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Emergency messages (CiA 301): 0x080 + node, error code (2 bytes LE), error register (0x1001), 5 vendor
// bytes. RT-safe: noexcept, no allocation.

#include <array>
#include <cstdint>
#include <optional>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/cob_id.hpp"

namespace stewart::canopen {

/// Error codes stewartd produces or reacts to by name (CiA 301 / CiA 402).
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;         ///< error reset / no error
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kHeartbeat = 0x8130;       ///< life guard or heartbeat error
inline constexpr std::uint16_t kBusOffRecovered = 0x8140;
inline constexpr std::uint16_t kRpdoTimeout = 0x8250;
inline constexpr std::uint16_t kFollowingError = 0x8611;  ///< CiA 402 position control: following error
}  // namespace emcy_code

struct Emcy {
  NodeId node = 0;
  std::uint16_t code = 0;     ///< error code
  std::uint8_t register_ = 0; ///< error register (object 0x1001)
  std::array<std::uint8_t, 5> vendor{};
};

can::CanFrame encode_emcy(const Emcy& emcy) noexcept;
/// nullopt unless id 0x081..0x0FF and dlc 8.
std::optional<Emcy> decode_emcy(const can::CanFrame& frame) noexcept;

/// Short name of the error-code class (upper byte(s)), e.g. "following error", "heartbeat", "current".
/// Never null. RT-safe.
const char* emcy_code_name(std::uint16_t code) noexcept;

}  // namespace stewart::canopen
