// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CAN bus interface every layer above talks to: one endpoint on a bus. Implementations:
// SocketCanBus (raw socket on can0 / vcan0) and the in-process VirtualBus endpoints (tests, and the
// simulated drives when no vcan exists). send/receive are the cycle calls: noexcept, no allocation,
// results as an error code.

#include <chrono>
#include <cstdint>
#include <system_error>

#include "hal/can/can_frame.hpp"

namespace stewart::can {

/// ISO 11898 fault confinement state of this node's controller.
enum class BusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kUnknown };

const char* to_string(BusState state) noexcept;

struct BusCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_errors = 0;  ///< sends that failed (buffer full, bus-off, injected drop)
  std::uint64_t rx_errors = 0;  ///< error frames or receive failures seen
  std::uint16_t tec = 0;        ///< transmit error counter, where the backend knows it
  std::uint16_t rec = 0;        ///< receive error counter, where the backend knows it
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Queues one frame for transmission. RT-safe: never blocks for longer than the backend's
  /// send buffer allows, never allocates. Errors: std::errc::no_buffer_space, network_down (bus-off), ...
  virtual std::error_code send(const CanFrame& frame) noexcept = 0;

  /// Waits until a frame arrives or `deadline` (steady clock) passes. RT-safe when the deadline is
  /// now or in the past (poll). Returns std::errc::timed_out when nothing arrived in time.
  virtual std::error_code receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept = 0;

  virtual BusState state() const noexcept = 0;
  virtual BusCounters counters() const noexcept = 0;
  /// Human-readable name ("vcan0", "virtual:3").
  virtual const char* name() const noexcept = 0;
};

}  // namespace stewart::can
