// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CANopen master for the six CiA 402 drives of the platform.
//
// Lifecycle (set-up code: may block, allocate, log and throw CanopenError with the reason):
//   Master master(bus, config);        // checks the bus load (refuses > 90 %)
//   master.configure();                // NMT reset communication, boot-up of every node, SDO
//                                      // configuration (0x1000, 0x1018 identity, 0x1017, 0x1016, 0x60C2,
//                                      // 0x1006, PDO remap, CSP, the drive objects of drive_objects.hpp,
//                                      // the config's sdo lists), every write read back and compared;
//                                      // drives left pre-operational and disabled
//   master.activate();                 // NMT start; waits for every heartbeat to say operational
//   loop every cycle (RT thread, noexcept, no allocation, never blocks):
//     master.cycle_read(now);          // SYNC first (right after the wake-up), then the TPDOs, EMCY and
//                                      // heartbeats since the last cycle; time-outs; supervision
//     ... master.request_enable() / request_disable() / request_quick_stop() / request_fault_reset()
//     master.cycle_write(targets, now);  // 6 RPDOs (controlword + target), master heartbeat
//   master.deactivate();               // disable voltage at the last target, NMT pre-operational
//
// Timing: the SYNC of cycle k leaves at its start, so its jitter is the wake-up jitter only. The
// drives apply the RPDOs computed in cycle k at SYNC k+1: a constant latency of one cycle from the
// computation to the drive, and the TPDO read in cycle k was sampled at SYNC k-1.
//
// Faults: heartbeat loss, an error EMCY, a drive's fault statusword, an enable transition time-out,
// bus-off latch kFault on the drive concerned with a Failure (reason) until request_fault_reset();
// bus-off latches every drive. A latched drive gets quick stop (if its power stage is on) or disable
// voltage. Supervision findings that leave the drive able to follow (a warning EMCY, TPDOs missing for
// N cycles while the heartbeat is fine) and host-side ones (following error, N consecutive cycles of
// refused frames) latch a hal::LegAlarm instead and leave the drive following. The master never stops
// the other drives by itself: the daemon sees the alarms and states in the feedback and stops all six
// together, on the path or by quick stop (hal::stop_class).
//
// Threads: one thread owns the master (set-up, then the loop thread). The request_* calls may come from
// any thread (atomic flags, taken at the next cycle_write).

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "hal/actuator_hal.hpp"
#include "hal/can/can_bus.hpp"
#include "hal/canopen/bus_load.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/cia402/power_state_machine.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/failure.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/sdo_client.hpp"
#include "hal/supervision_config.hpp"
#include "stewart/types.hpp"

namespace stewart::canopen {

/// Result of a cycle call. Positive / zero: working; negative: something is latched or wrong.
enum class CycleResult : std::int8_t {
  kOk = 0,
  kNotOperational = -1,  ///< called before activate() or after deactivate(): nothing sent
  kFault = -2,           ///< at least one drive has a latched failure (see drive(i).failure)
};

using TimePointSteady = std::chrono::steady_clock::time_point;

/// What the master knows about one drive. Read on the master's thread.
struct DriveStatus {
  NodeId node = 0;
  NmtState nmt = NmtState::kBootUp;  ///< from the last heartbeat
  bool heartbeat_seen = false;
  std::chrono::steady_clock::time_point last_heartbeat{};
  std::uint16_t statusword = 0;
  cia402::State state = cia402::State::kUnknown;
  std::int32_t actual_counts = 0;
  double actual_position = 0.0;      ///< [m]
  double actual_velocity = 0.0;      ///< [m/s], from successive TPDOs at the cycle period
  std::int32_t target_counts = 0;    ///< target of the last RPDO (also when the bus refused it)
  bool tpdo_seen = false;            ///< at least one TPDO since configure()
  bool tpdo_this_cycle = false;      ///< a TPDO arrived since the last SYNC
  std::uint32_t tpdo_missing = 0;    ///< consecutive cycles without a TPDO
  std::uint64_t tpdo_missed = 0;     ///< cycles without a TPDO since configure()
  std::uint64_t tx_errors = 0;       ///< RPDOs to this drive the bus refused since configure()
  std::uint32_t tx_failing = 0;      ///< consecutive cycles whose RPDO the bus refused
  std::int32_t applied_counts = 0;   ///< the target in effect when the last TPDO was sampled
  double following_error = 0.0;      ///< |applied target - actual| at the last TPDO [m]
  TimePointSteady following_error_since{};  ///< start of the current excess (epoch: none)
  std::uint64_t emcy_warnings = 0;   ///< warning-class EMCYs (supervision.emcy_warnings)
  std::uint64_t reboots = 0;         ///< boot-up messages while operational
  bool rebooted = false;             ///< rebooted since the last configuration: needs reconfigure()
  bool held = false;                 ///< found enabled at start-up and held at hold_counts
  std::int32_t hold_counts = 0;
  hal::LegAlarm alarm{};             ///< latched supervision finding (kNone when fine)
  Emcy last_emcy{};                  ///< last emergency received (code 0: none)
  std::uint64_t emcy_count = 0;
  hal::DriveState hal_state = hal::DriveState::kOffline;
  Failure failure{};                 ///< latched reason, kind kNone when fine
  /// 0x1018 sub 1..4 as read at configuration (vendor, product, revision, serial); 0 where not read.
  std::array<std::uint32_t, 4> identity{};
};

/// Hooks for deterministic tests and for the simulated backend; the defaults use the steady clock
/// and block on the bus.
struct MasterHooks {
  /// Time source of the set-up code (the cycle calls take `now` as an argument).
  std::function<std::chrono::steady_clock::time_point()> now;
  /// When set, set-up code never blocks on the bus: with no frame pending it calls wait(deadline)
  /// (a test advances its manual clock and steps the simulated drives there), then polls again.
  std::function<void(std::chrono::steady_clock::time_point deadline)> wait;
};

class Master final : private SdoLink {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  /// Set-up. Throws CanopenError (kind kNone, message) when the bus load of the configuration is
  /// over kMaxBusLoad. The bus must outlive the master.
  Master(can::CanBus& bus, const CanopenConfig& config, MasterHooks hooks = {});
  ~Master() override = default;
  Master(const Master&) = delete;
  Master& operator=(const Master&) = delete;

  // ---- lifecycle: not RT; blocks; throws CanopenError with the reason (also kept in last_failure) ----
  /// NMT reset communication of each drive, waits for their boot-up messages, configures each drive
  /// by SDO (see the file comment). Leaves the drives pre-operational, power stage disabled.
  void configure();
  /// NMT start of each drive; waits until every heartbeat reports operational. Requires configure().
  void activate();
  /// Sends disable voltage in one last cycle, then NMT enter pre-operational. Never throws.
  void deactivate() noexcept;
  /// Set-up: the limits and options of the host-side supervision (default: SupervisionConfig{}, whose
  /// emcy warning list applies; the stroke is not the master's concern).
  void set_supervision(const hal::SupervisionConfig& supervision) { supervision_ = supervision; }
  /// True when a drive rebooted while operational and needs reconfigure_rebooted(). Master's thread.
  bool needs_reconfigure() const noexcept;
  /// Not RT, blocks: configures again (the full SDO list) every drive that rebooted, starts it (NMT)
  /// and clears its failure; the other drives keep their state. The caller must not run the cycle
  /// calls meanwhile. Throws CanopenError with the reason.
  void reconfigure_rebooted();
  /// Not RT, blocks (like reconfigure_rebooted, the caller runs no cycle calls meanwhile): CiA 402
  /// homing of every drive (incremental encoders), all six together or one after the other as
  /// `position_reference.homing.sequence` says. Per drive: 0x6060 = 6 (0x6061 polled), enable,
  /// controlword bit 4 until statusword bits 12 + 10 (attained, at rest), or bit 13 / the time-out;
  /// then disable and 0x6060 = 8 again, 0x6064 read. The master runs SYNC, RPDOs and TPDOs itself
  /// meanwhile at the cycle period. The drives must be disabled. Throws CanopenError naming the leg
  /// and the figures; the drives that failed show kError / kTimeout in reference().
  void home_drives();
  /// Any thread: ends a home_drives() under way at its next cycle (the drives halt, CSP again, throws).
  void abort_homing() noexcept { homing_abort_.store(true, std::memory_order_relaxed); }
  /// Position reference of drive `leg`. Any thread (atomic).
  hal::ReferenceState reference(std::size_t leg) const noexcept {
    return reference_[leg].load(std::memory_order_acquire);
  }
  /// Every drive's position is valid (absolute encoders, or all homed). Any thread.
  bool referenced() const noexcept;

  // ---- requests: any thread, noexcept, taken at the next cycle_write ----
  /// Ignored (refused_enables() counts it) while referenced() is false: homing first.
  void request_enable() noexcept { requests_.fetch_or(kRequestEnable, std::memory_order_relaxed); }
  void request_disable() noexcept { requests_.fetch_or(kRequestDisable, std::memory_order_relaxed); }
  void request_quick_stop() noexcept { requests_.fetch_or(kRequestQuickStop, std::memory_order_relaxed); }
  void request_fault_reset() noexcept { requests_.fetch_or(kRequestFaultReset, std::memory_order_relaxed); }

  // ---- cycle: RT thread, noexcept, no allocation, never blocks ----
  /// Drains the bus (TPDOs, EMCY, heartbeats, boot-ups), checks heartbeat and TPDO time-outs and the
  /// bus state, updates every DriveStatus.
  CycleResult cycle_read(TimePoint now) noexcept;
  /// Sends one RPDO per drive (controlword from its state machine; target = `targets` [m] while the
  /// drive is enabled, its actual position otherwise, so enabling never jumps), then SYNC, then the
  /// master's heartbeat when due. A non-finite or out-of-range target latches kBadTarget on that drive
  /// and its last target is repeated.
  CycleResult cycle_write(const LegVector& targets, TimePoint now) noexcept;

  /// Fills the HAL feedback from the drive states. RT-safe. `stale_cycles` = cycles since every
  /// drive last delivered a TPDO.
  void fill_feedback(hal::ActuatorFeedback& feedback) const noexcept;

  // ---- state: the master's thread ----
  const DriveStatus& drive(std::size_t leg) const noexcept { return drives_[leg]; }
  /// The target of the leg's last RPDO [m]: its counts (DriveStatus::target_counts) converted back with
  /// the drive's units, so the rounding to counts shows. RT-safe.
  double sent_target(std::size_t leg) const noexcept {
    return config_.drives[leg].units.to_metres(drives_[leg].target_counts);
  }
  bool operational() const noexcept { return operational_; }
  bool any_fault() const noexcept;
  bool all_enabled() const noexcept;
  /// The first latched failure (set-up or cycle) since construction / the last fault reset.
  const Failure& last_failure() const noexcept { return last_failure_; }
  /// describe(last_failure()); not RT.
  std::string last_error() const { return describe(last_failure_); }
  const BusLoad& bus_load() const noexcept { return bus_load_; }
  const CanopenConfig& config() const noexcept { return config_; }
  std::uint64_t cycles() const noexcept { return cycles_; }
  /// Frames the bus refused (the TPDO and heartbeat checks catch the consequences).
  std::uint64_t send_errors() const noexcept { return send_errors_; }
  /// SYNC frames the bus refused.
  std::uint64_t sync_errors() const noexcept { return sync_errors_; }
  /// Enable requests ignored because a drive's position had no reference (not homed).
  std::uint64_t refused_enables() const noexcept { return refused_enables_; }

 private:
  static constexpr unsigned kRequestEnable = 1, kRequestDisable = 2, kRequestQuickStop = 4, kRequestFaultReset = 8;

  // SdoLink (set-up)
  void sdo_send(const can::CanFrame& frame) override;
  bool sdo_wait(can::CanFrame& frame, TimePoint deadline) override;
  TimePoint sdo_now() override { return now(); }

  TimePoint now() const;
  /// Set-up: next frame before `deadline` (dispatched to the handlers first); keeps the heartbeat going.
  bool wait_frame(can::CanFrame& frame, TimePoint deadline);
  /// Set-up: waits until pred() or the deadline; false on time-out.
  bool wait_until(TimePoint deadline, const std::function<bool()>& pred);
  void send_setup(const can::CanFrame& frame);
  void configure_drive(std::size_t leg);
  void check_identity(std::size_t leg);
  /// SDO download, then upload of the same object; the bits of `compare_mask` must match, else
  /// kVerifyMismatch naming the leg, the object and both values.
  void write_verified(std::size_t leg, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                      std::uint32_t compare_mask = 0xFFFFFFFFu, bool is_signed = false);
  void write_user_sdo(std::size_t leg, const SdoWrite& write);
  [[noreturn]] void fail_setup(const Failure& failure, const std::string& message);
  void produce_heartbeat(TimePoint now) noexcept;
  [[noreturn]] void fail_setup(const Failure& failure);
  void mark_failed(std::size_t leg, const Failure& failure) noexcept;

  /// Handles one received frame (set-up and cycle). RT-safe.
  void dispatch(const can::CanFrame& frame, TimePoint now) noexcept;
  int leg_of(NodeId node) const noexcept;
  void latch(std::size_t leg, const Failure& failure) noexcept;
  /// Latches `failure` in the leg's state machine unless a fault is latched there already. RT-safe.
  bool latch_in_state_machine(std::size_t leg, const Failure& failure) noexcept;
  /// The leg's latched failure in the master's terms (none when the state machine is not latched). RT-safe.
  Failure failure_of(std::size_t leg) const noexcept;
  void apply_requests(TimePoint now) noexcept;
  /// Latches a supervision alarm on a leg (the first one is kept). RT-safe.
  void alarm(std::size_t leg, const hal::LegAlarm& alarm) noexcept;
  /// Host-side supervision of one drive after its TPDO: following error, statusword bit 13. RT-safe.
  void supervise(std::size_t leg, TimePoint now) noexcept;
  /// The alarm the feedback shows for a leg: its own, or one derived from its latched failure. RT-safe.
  hal::LegAlarm alarm_of(std::size_t leg) const noexcept;
  /// Set-up: what configure_drive does with a drive found in operation enabled.
  void take_over(std::size_t leg, std::uint16_t statusword);
  void start_and_wait(const std::array<bool, kLegs>& which);
  /// Set-up: 0x6060 = mode, then 0x6061 polled until it shows it (kWrongMode after the enable time-out).
  void set_mode(std::size_t leg, std::int8_t mode);
  /// Set-up: one cycle (SYNC, TPDOs, RPDOs holding the actual positions), then waits for the next one.
  void setup_cycle();
  /// Set-up: the homing procedure for the drives in `which` (see home_drives).
  void home_group(const std::array<bool, kLegs>& which);
  /// Set-up: runs setup_cycle() until pred() or `timeout`; false on time-out.
  bool cycle_until(std::chrono::milliseconds timeout, const std::function<bool()>& pred);

  can::CanBus& bus_;
  CanopenConfig config_;
  MasterHooks hooks_;
  SdoClient sdo_;
  BusLoad bus_load_;
  std::array<DriveStatus, kLegs> drives_{};
  std::array<cia402::PowerStateMachine, kLegs> control_{};
  std::array<Failure, kLegs> external_failure_{};  ///< details of a kExternal latch in control_
  std::atomic<unsigned> requests_{0};
  bool configured_ = false;
  bool operational_ = false;
  bool watching_ = false;         ///< a cycle_read ran since activate(): the TPDO watchdog counts
  std::uint32_t sync_failing_ = 0; ///< consecutive cycles whose SYNC the bus refused
  hal::SupervisionConfig supervision_;
  bool bus_off_latched_ = false;
  TimePoint next_heartbeat_{};
  NmtState own_state_ = NmtState::kPreOperational;
  Failure last_failure_{};
  std::uint64_t cycles_ = 0;
  std::uint64_t stale_cycles_ = 0;
  std::uint64_t send_errors_ = 0;
  std::uint64_t sync_errors_ = 0;
  std::uint64_t refused_enables_ = 0;
  std::array<bool, kLegs> booted_{};  ///< boot-up message seen since the NMT reset
  std::array<std::atomic<hal::ReferenceState>, kLegs> reference_{};
  std::array<bool, kLegs> homing_start_{};  ///< controlword bit 4 in this drive's RPDO
  std::array<bool, kLegs> homing_mode_{};
  std::atomic<bool> homing_abort_{
      false};  ///< 0x6060 = 6: no CSP supervision (the count jumps at the reference)
};

}  // namespace stewart::canopen
