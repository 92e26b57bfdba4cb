// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// SocketCAN error frames (linux/can/error.h layout): the frames a CAN controller reports when its
// fault-confinement state changes. SocketCanBus decodes them into its bus state and counters; the
// virtual bus produces the same frames on injected state changes, so both backends look alike.

#include <cstdint>

#include "hal/can/can_bus.hpp"
#include "hal/can/can_frame.hpp"

namespace stewart::can {

/// What one error frame says. RT-safe value type.
struct ErrorFrameInfo {
  bool state_changed = false;           ///< `state` is meaningful
  BusState state = BusState::kUnknown;  ///< new controller state announced by the frame
  bool has_counters = false;            ///< `tec` / `rec` are meaningful (CAN_ERR_CNT)
  std::uint16_t tec = 0;
  std::uint16_t rec = 0;
  bool rx_overflow = false;  ///< controller lost received frames
  bool tx_timeout = false;
  bool no_ack = false;       ///< nobody acknowledged a transmission (alone on the bus)
  bool bus_error = false;    ///< protocol violation (bit, stuff, form error)
};

/// Decodes an error frame (frame.error must be true; otherwise returns an empty info). RT-safe.
ErrorFrameInfo decode_error_frame(const CanFrame& frame) noexcept;

/// Builds the error frame a controller emits on entering `state` (kErrorActive = recovered / restarted),
/// carrying the counters. RT-safe.
CanFrame make_state_error_frame(BusState state, std::uint16_t tec, std::uint16_t rec) noexcept;

}  // namespace stewart::can
