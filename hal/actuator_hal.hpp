// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The actuator HAL: the six cylinders as the daemon sees them. Lifecycle (configure, activate,
// deactivate) runs outside the loop thread and may block, allocate and throw; the cycle calls (read,
// write) run on the 500 Hz loop thread and are noexcept, never allocate, never block on a lock.

#include <array>
#include <cstdint>
#include <string>

#include "stewart/types.hpp"

namespace stewart::hal {

enum class Result : std::int8_t { kOk = 0, kError = -1 };

/// What one drive reports, in the controller's units.
enum class DriveState : std::uint8_t {
  kOffline,          ///< not booted / no heartbeat
  kDisabled,         ///< booted, power stage off
  kEnabling,         ///< walking the CiA 402 enable sequence
  kEnabled,          ///< operation enabled, following commands
  kQuickStop,        ///< quick stop active
  kFault,            ///< fault (latched until reset)
};

const char* to_string(DriveState state) noexcept;

/// What one drive's position refers to (canopen.position_reference).
enum class ReferenceState : std::uint8_t {
  kAbsolute,  ///< absolute encoder: valid from power-on (checked for plausibility at start-up)
  kNotHomed,  ///< incremental encoder, not homed since power-on / start-up: motion is refused
  kWaiting,   ///< home-drives runs, this drive waits for its turn
  kHoming,    ///< homing under way on this drive
  kHomed,     ///< homing attained: the position is valid
  kError,     ///< homing failed (statusword bit 13, a fault, a refused set-up step)
  kTimeout,   ///< homing did not finish within its time-out
};
const char* to_string(ReferenceState state) noexcept;
/// True where the drive's position can be trusted. RT-safe.
inline bool referenced(ReferenceState state) noexcept {
  return state == ReferenceState::kAbsolute || state == ReferenceState::kHomed;
}

/// Why one leg stopped being fit to follow, as found by the drive, the CANopen master or the HAL's
/// last line. Latched per leg until request_fault_reset().
enum class LegFault : std::uint8_t {
  kNone,
  kDriveFault,      ///< the drive reports FAULT or sent an error EMCY (code = its error code)
  kDriveLost,       ///< heartbeat lost or the drive left NMT operational
  kFeedbackLate,    ///< no TPDO for N cycles while its heartbeat is fine (value = cycles, limit = N)
  kDriveRebooted,   ///< boot-up message while the master runs: the drive lost its configuration
  kFollowingError,  ///< |commanded - actual| over the limit for too long, statusword bit 13 or EMCY 0x8611
  kCommandOutsideStroke,  ///< a command outside the stroke minus the margin (value = command, limit = bound)
                          ///< [m]
  kCommandStep,           ///< a command step faster than the velocity limit (value, limit) [m/s]
  kSendFailed,            ///< N consecutive cycles whose frames the bus refused (value = cycles, limit = N)
  kBusOff,                ///< the CAN controller went bus-off
  kEmcyWarning,           ///< an EMCY of the warning class (code), e.g. 0x8120 CAN error passive
  kEnableTimeout,         ///< a CiA 402 transition did not happen in time
};
const char* to_string(LegFault fault) noexcept;

/// How the platform stops for a fault.
enum class StopClass : std::uint8_t {
  kPathStop,   ///< all six drives can still follow: brake on the path within the limits, then disable
  kQuickStop,  ///< a drive cannot follow: all six quick-stop at once on the same configured ramp
};
/// The one place that decides which faults keep the path. RT-safe.
StopClass stop_class(LegFault fault) noexcept;
const char* to_string(StopClass stop) noexcept;

/// A latched LegFault with its figures.
struct LegAlarm {
  LegFault fault = LegFault::kNone;
  double value = 0.0;      ///< the figure that tripped (see LegFault)
  double limit = 0.0;      ///< the limit it was judged against
  std::uint16_t code = 0;  ///< EMCY / error code where one applies
  explicit operator bool() const noexcept { return fault != LegFault::kNone; }
};

struct ActuatorFeedback {
  LegVector position = LegVector::Zero();  ///< actual leg lengths [m]
  LegVector velocity = LegVector::Zero();  ///< derived on the host from successive positions [m/s]
  std::array<DriveState, kLegs> state{};
  std::array<std::uint16_t, kLegs> error_code{};  ///< last EMCY error code per drive, 0 = none
  bool all_enabled = false;  ///< every drive in kEnabled
  bool any_fault = false;    ///< any drive in kFault / lost heartbeat / missing feedback
  std::uint64_t stale_cycles = 0;  ///< cycles since complete feedback was last received
  std::array<LegAlarm, kLegs> alarm{};            ///< latched supervision finding per leg (kNone: fine)
  std::array<std::uint64_t, kLegs> tx_errors{};   ///< frames to this drive the bus refused, since start
  std::array<std::uint64_t, kLegs> tpdo_missed{};  ///< cycles without a TPDO from this drive, since start
  std::array<double, kLegs> following_error{};     ///< |commanded - actual| at the last TPDO [m]
  std::uint64_t sync_errors = 0;                   ///< SYNC frames the bus refused, since start
  std::uint64_t emcy_warnings = 0;                 ///< warning-class EMCYs received, since start
  bool reconfiguring = false;  ///< a rebooted drive is being configured again (no cyclic exchange)
  std::array<ReferenceState, kLegs> reference{};  ///< position reference per drive
  bool referenced = true;  ///< every drive's position is valid: enable / motion allowed
  bool homing = false;     ///< home-drives runs (no cyclic exchange with the loop meanwhile)
};

struct ActuatorCommand {
  LegVector position = LegVector::Zero();  ///< commanded leg lengths [m] (CSP target)
};

class ActuatorHal {
 public:
  virtual ~ActuatorHal() = default;

  // ---- lifecycle: not RT, may block / allocate; failures returned with a reason in last_error() ----
  /// Boots and configures the six drives (NMT, SDO configuration, PDO mapping). Drives stay disabled.
  virtual Result configure() = 0;
  /// Starts cyclic exchange (NMT start, SYNC) with the drives still disabled.
  virtual Result activate() = 0;
  /// Stops cyclic exchange and disables the drives.
  virtual Result deactivate() = 0;

  // ---- enable requests: not RT-blocking; progress is seen in read() ----
  /// Requests the CiA 402 enable sequence on all drives; the command position is held at `hold`.
  virtual void request_enable(const LegVector& hold) noexcept = 0;
  virtual void request_disable() noexcept = 0;
  virtual void request_quick_stop() noexcept = 0;
  /// Clears latched faults; a drive that rebooted is configured again (off the loop thread: read()
  /// reports `reconfiguring` meanwhile).
  virtual void request_fault_reset() noexcept = 0;
  /// Starts homing every drive (incremental encoders, drives disabled), off the loop thread: read()
  /// reports `homing` and each drive's reference state meanwhile. False when there is nothing to home
  /// (absolute encoders) or homing already runs. RT thread, noexcept.
  virtual bool request_homing() noexcept { return false; }

  // ---- cycle: RT thread, noexcept, no allocation ----
  /// Collects the feedback that arrived since the last cycle.
  virtual Result read(ActuatorFeedback& feedback) noexcept = 0;
  /// Sends the leg position targets and the SYNC for this cycle.
  virtual Result write(const ActuatorCommand& command) noexcept = 0;
  /// Per drive, the position target the last write() put into its RPDO [m]: after the conversion to
  /// counts and its rounding, converted back. Equal to the command (rounded) only while the drive
  /// follows; a drive that does not (disabled, disabling, quick stop, held at start-up) gets its held
  /// last target or its actual position instead. NaN for a drive to which the last write() sent
  /// nothing (the HAL's worker owns the bus, or the master is not operational). A frame the bus
  /// refused still counts as sent here (ActuatorFeedback::tx_errors counts it). RT-safe.
  virtual const LegVector& sent_targets() const noexcept = 0;

  /// Reason of the last failure (lifecycle or cycle). Not RT (returns a copy); call it from the thread
  /// that owns the HAL (set-up, or after the loop stopped).
  virtual std::string last_error() const = 0;

  /// Backend name for logs and `hello` ("virtual", "canopen"). Any thread.
  virtual const char* backend_name() const noexcept = 0;
};

}  // namespace stewart::hal
