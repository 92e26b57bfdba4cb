#pragma once
// The actuator HAL: the six cylinders as the daemon sees them. Lifecycle (configure, activate,
// deactivate) runs outside the loop thread and may block, allocate and throw; the cycle calls (read,
// write) run on the 500 Hz loop thread and are noexcept, never allocate, never block on a lock.

#include <array>
#include <cstdint>
#include <string>

#include "stewart/types.hpp"
#include "hal/simulated_fault.hpp"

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

struct ActuatorFeedback {
  LegVector position = LegVector::Zero();  ///< actual leg lengths [m]
  LegVector velocity = LegVector::Zero();  ///< derived on the host from successive positions [m/s]
  std::array<DriveState, kLegs> state{};
  std::array<std::uint16_t, kLegs> error_code{};  ///< last EMCY error code per drive, 0 = none
  bool all_enabled = false;  ///< every drive in kEnabled
  bool any_fault = false;    ///< any drive in kFault / lost heartbeat / missing feedback
  std::uint64_t stale_cycles = 0;  ///< cycles since complete feedback was last received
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
  virtual void request_fault_reset() noexcept = 0;

  // ---- cycle: RT thread, noexcept, no allocation ----
  /// Collects the feedback that arrived since the last cycle.
  virtual Result read(ActuatorFeedback& feedback) noexcept = 0;
  /// Sends the leg position targets and the SYNC for this cycle.
  virtual Result write(const ActuatorCommand& command) noexcept = 0;

  /// Reason of the last failure (lifecycle or cycle). Not RT (returns a copy); call it from the thread
  /// that owns the HAL (set-up, or after the loop stopped).
  virtual std::string last_error() const = 0;

  /// Backend name for logs and `hello` ("virtual", "canopen"). Any thread.
  virtual const char* backend_name() const noexcept = 0;

  /// Virtual backend only: injects `fault` into simulated drive `drive` (0..5). RT thread, noexcept, no
  /// allocation. Returns false when the backend has no simulated drives (real hardware) or the index is
  /// out of range.
  virtual bool inject_fault(std::size_t drive, SimulatedFault fault) noexcept {
    (void)drive;
    (void)fault;
    return false;
  }
};

}  // namespace stewart::hal
