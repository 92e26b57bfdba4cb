// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The loop's state as the rest of the daemon sees it: one trivially copyable snapshot published through
// a seqlock every cycle (status, watchdog, server-side checks), and the loop-timing figures.

#include <array>
#include <cstdint>

#include "hal/actuator_hal.hpp"
#include "stewart/planner/planner.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart::daemon {

/// Six values (a pose, or one per leg) in the form the snapshot and the recorder rows use: they are
/// copied byte-wise, which needs a trivially copyable type (an Eigen vector is not one). The JSON
/// library serialises it as an array directly.
using Array6 = std::array<double, 6>;
static_assert(kLegs == 6);

inline Array6 to_array(const Vec6& v) noexcept {
  Array6 a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = v[static_cast<Eigen::Index>(i)];
  return a;
}

/// Power state of the six drives as the controller drives them.
enum class PowerState : std::uint8_t {
  kDisabled,   ///< drives disabled; commands hold the actual position
  kEnabling,   ///< CiA 402 enable sequence in progress
  kEnabled,    ///< drives follow the planner
  kDisabling,  ///< braking to rest on the path, then disable
  kQuickStop,  ///< a drive fault: all six were sent quick stop
};
const char* to_string(PowerState state) noexcept;

/// The platform as a motion simulator's operator sees it (engage / park, daemon/engage_park.cpp).
enum class MotionState : std::uint8_t {
  kParked,    ///< drives disabled, no fault (at the park pose after `park`)
  kEngaging,  ///< enabling and moving to the neutral pose (`engage`, or a plain `enable`)
  kEngaged,   ///< drives enabled and following targets
  kParking,   ///< moving to the park pose at the reduced limits, then disabling
  kFault,     ///< a fault is latched
};
const char* to_string(MotionState state) noexcept;

/// Why a fault was latched (cleared only by `reset`).
enum class FaultReason : std::uint8_t {
  kNone,
  kDriveFault,        ///< a drive reported FAULT / EMCY
  kDriveLost,         ///< a drive went offline (heartbeat) or its TPDOs stopped (path stop)
  kDriveLeftEnabled,  ///< a drive left operation enabled by itself (quick stop, disabled)
  kHalError,          ///< read/write of the HAL failed
  kEnableFailed,      ///< the enable sequence did not complete in time
  kPlannerRejected,   ///< the planner refused a target while moving; it stopped on the path
  kPlannerNumerical,  ///< a non-finite value in the planner
  kPlannerReset,      ///< the planner could not start from the drives' positions (FK / stroke)
  kInjected,          ///< fault injected by a test command (virtual backend)
  kDriveRebooted,     ///< a drive sent a boot-up message while running: `reset` configures it again
  kFollowingError,    ///< |commanded - actual| over the limit (host side, statusword bit 13, EMCY 0x8611)
  kCommandOutsideStroke,  ///< the HAL's last line refused a command outside the stroke minus the margin
  kCommandStep,       ///< the HAL's last line refused a command step above the velocity limit
  kSendFailed,        ///< the bus refused frames for N consecutive cycles
  kBusOff,            ///< the CAN controller went bus-off
  kEmcyWarning,       ///< a drive sent a warning-class EMCY (e.g. 0x8120 CAN error passive): path stop
  kOverruns,          ///< N consecutive loop overruns: path stop
};
const char* to_string(FaultReason reason) noexcept;

/// Loop timing since start [ns]; quantiles are refreshed every 100 cycles.
struct LoopTiming {
  std::uint64_t cycles = 0;        ///< cycles executed
  std::uint64_t overruns = 0;      ///< deadlines missed (a cycle ended after the next deadline)
  std::int64_t period_ns = 0;
  std::int64_t started_ns = 0;     ///< CLOCK_MONOTONIC of the first deadline
  std::int64_t lateness_p50 = 0, lateness_p99 = 0, lateness_max = 0;  ///< wake-up after the deadline
  std::int64_t compute_p50 = 0, compute_p99 = 0, compute_max = 0;     ///< read + step + write
};

struct Telemetry {
  std::int64_t time_ns = 0;  ///< CLOCK_MONOTONIC of this cycle
  LoopTiming timing;
  PowerState power = PowerState::kDisabled;
  MotionState motion = MotionState::kParked;
  bool input_lost = false;               ///< the stream went silent while engaged; holding its last target
  std::uint64_t input_lost_actions = 0;  ///< times the input-lost action (neutral / park) was started
  planner::Status planner_status = planner::Status::kNotReset;
  bool shutting_down = false;
  bool finished = false;  ///< shutdown complete: drives disabled, the loop may end

  FaultReason fault = FaultReason::kNone;
  int fault_drive = -1;                 ///< drive concerned, -1 = none / all
  std::uint16_t fault_error_code = 0;   ///< EMCY error code of that drive
  hal::DriveState fault_drive_state = hal::DriveState::kOffline;
  hal::StopClass fault_stop = hal::StopClass::kPathStop;  ///< how the platform stops for it
  double fault_value = 0;               ///< the figure that tripped (following error [m], step [m/s], ...)
  double fault_limit = 0;               ///< the limit it was judged against
  std::uint64_t faults = 0;             ///< faults latched since start
  std::uint64_t settle_timeouts = 0;    ///< disables that came before the legs had settled on the command

  Array6 pose{};            ///< commanded pose [m, rad]
  Array6 legs{};            ///< commanded leg lengths [m]
  Array6 leg_velocities{};     ///< commanded: finite differences of the commanded lengths [m/s]
  Array6 leg_accelerations{};  ///< commanded [m/s^2]
  /// Commanded: the third difference of the commanded lengths [m/s^3], not the planner's model
  Array6 leg_jerks{};
  Array6 actual{};          ///< actual leg lengths [m]
  std::array<hal::DriveState, kLegs> drives{};
  std::array<std::uint16_t, kLegs> error_codes{};
  std::uint64_t stale_cycles = 0;
  std::array<std::uint64_t, kLegs> tx_errors{};    ///< frames to each drive the bus refused
  std::array<std::uint64_t, kLegs> tpdo_missed{};  ///< cycles without a TPDO from each drive
  std::array<double, kLegs> following_error{};     ///< |commanded - actual| per leg [m]
  std::uint64_t sync_errors = 0;
  std::uint64_t emcy_warnings = 0;
  std::uint32_t overrun_run = 0;               ///< consecutive overrun cycles now
  bool reconfiguring = false;                  ///< a rebooted drive is being configured again
  std::array<hal::ReferenceState, kLegs> reference{};  ///< position reference per drive
  bool referenced = true;                              ///< every position valid: enable allowed
  bool homing = false;                                 ///< home-drives runs

  double s = 0, sdot = 0, lambda_v = 1, kappa = 0, velocity_ratio = 0, acceleration_ratio = 0;
  double jerk_ratio = 0;  ///< max |leg_jerks| / jerk limit; 0 without a jerk limit
  WorkspaceLevel level = WorkspaceLevel::kOutside;
  std::uint64_t target_id = 0;          ///< id of the current move (0: none)
  Array6 target{};                      ///< its target pose
  bool target_reached = false;          ///< at rest at the target of the last move
  planner::PlannerCounters planner_counters{};

  std::uint64_t commands = 0;           ///< commands taken from the queue
  std::uint64_t stream_samples = 0, stream_rejected = 0, stream_timeouts = 0;
  double stream_last_t = 0;             ///< time of the last accepted stream sample [s]
  planner::StreamMode stream_mode = planner::StreamMode::kPath;  ///< of the current (or last) stream
  double lag_time = 0, lag_distance = 0;  ///< current stream lag [s], distance to the newest sample [m]
  std::uint64_t recorder_dropped = 0;
};

}  // namespace stewart::daemon
