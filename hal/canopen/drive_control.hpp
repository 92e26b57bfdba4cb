// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The master's side of the CiA 402 power state machine for one drive: turns the request (enable,
// disable, quick stop, fault reset) and the drive's statusword into the next controlword, watches every
// enable transition with a time-out, and latches failures with their reason until a fault reset.
// Pure logic (no bus): every method is RT-safe (noexcept, no allocation, no lock) and runs on the
// thread that runs the master's cycle.

#include <chrono>
#include <cstdint>

#include "hal/actuator_hal.hpp"
#include "hal/canopen/cia402.hpp"
#include "hal/canopen/failure.hpp"

namespace stewart::canopen {

class DriveControl {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  enum class Goal : std::uint8_t { kDisabled, kEnabled, kQuickStop };

  /// `transition_timeout`: longest wait for each CiA 402 transition of the enable sequence.
  DriveControl() noexcept = default;
  DriveControl(NodeId node, std::chrono::milliseconds transition_timeout) noexcept
      : node_(node), timeout_(transition_timeout) {}

  void request_enable() noexcept { set_goal(Goal::kEnabled); }
  void request_disable() noexcept { set_goal(Goal::kDisabled); }
  void request_quick_stop() noexcept { set_goal(Goal::kQuickStop); }
  /// Starts a fault reset: bit 7 low while the drive is in fault reaction and for one cycle, then high
  /// (a rising edge, repeated every kEdgeRetry) until the drive leaves fault, then disabled. The
  /// latched failure stays until the drive has left fault; after the transition time-out it stays.
  /// A master-side cause that persists (heartbeat still lost, bus still off) is latched again by the
  /// master on its next check.
  void request_fault_reset(TimePoint now) noexcept;

  /// Feeds the statusword of the latest TPDO.
  void on_statusword(std::uint16_t statusword, TimePoint now) noexcept;
  /// Latches a failure found by the master (EMCY, heartbeat, TPDO missing, bus-off ...). The first
  /// failure is kept: it is the cause, later ones are consequences.
  void fail(const Failure& failure) noexcept;

  /// Sets the detail (the drive's error code) of a latched failure that has none yet.
  void annotate_failure(std::uint32_t detail) noexcept {
    if (failure_ && failure_.detail == 0) failure_.detail = detail;
  }

  /// The controlword to send this cycle; checks the enable time-out.
  std::uint16_t next_controlword(TimePoint now) noexcept;

  Goal goal() const noexcept { return goal_; }
  cia402::State drive_state() const noexcept { return state_; }
  std::uint16_t statusword() const noexcept { return statusword_; }
  bool has_statusword() const noexcept { return has_statusword_; }
  const Failure& failure() const noexcept { return failure_; }
  bool resetting() const noexcept { return reset_phase_ != ResetPhase::kIdle; }
  /// The state in the HAL's terms (kOffline is decided by the master, which knows the heartbeat).
  hal::DriveState hal_state() const noexcept;

  /// Forgets the drive's state (after NMT reset / boot): goal disabled, no statusword, no failure.
  void reset() noexcept;

 private:
  enum class ResetPhase : std::uint8_t { kIdle, kLow, kHigh };
  static constexpr std::chrono::milliseconds kEdgeRetry{20};
  void set_goal(Goal goal) noexcept { goal_ = goal; }
  Failure drive_fault_failure() const noexcept;

  NodeId node_ = 0;
  std::chrono::milliseconds timeout_{500};
  Goal goal_ = Goal::kDisabled;
  cia402::State state_ = cia402::State::kUnknown;
  std::uint16_t statusword_ = 0;
  bool has_statusword_ = false;
  Failure failure_{};
  ResetPhase reset_phase_ = ResetPhase::kIdle;
  TimePoint reset_started_{};
  TimePoint edge_started_{};
  bool waiting_ = false;                                ///< the enable sequence is timing a transition
  cia402::State waiting_in_ = cia402::State::kUnknown;  ///< state it waits to leave
  TimePoint waiting_since_{};
};

}  // namespace stewart::canopen
