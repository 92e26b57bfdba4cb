// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// One classic CAN frame (11-bit or 29-bit id, 0..8 data bytes). Plain value type, RT-safe.

#include <array>
#include <cstdint>

namespace stewart::can {

struct CanFrame {
  std::uint32_t id = 0;       ///< 11-bit (<= 0x7FF) unless `extended`
  std::uint8_t dlc = 0;       ///< data length 0..8
  bool extended = false;      ///< 29-bit identifier
  bool rtr = false;           ///< remote transmission request
  bool error = false;         ///< error frame (SocketCAN CAN_ERR_FLAG); `id` holds the error class bits
  std::array<std::uint8_t, 8> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

}  // namespace stewart::can
