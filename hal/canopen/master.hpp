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
//     master.cycle_read(now);          // TPDOs, EMCY, heartbeats since the last cycle; time-outs
//     ... master.request_enable() / request_disable() / request_quick_stop() / request_fault_reset()
//     master.cycle_write(targets, now);  // 6 RPDOs (controlword + target), SYNC, master heartbeat
//   master.deactivate();               // disable voltage, NMT pre-operational
//
// Faults: missing TPDO for N cycles, heartbeat loss, EMCY, a drive's fault statusword, an enable
// transition time-out, bus-off: each latches kFault on the drive concerned with a Failure (reason)
// until request_fault_reset(); bus-off latches every drive. A latched drive gets quick stop (if its power
// stage is on) or disable voltage. The master never stops the other drives by itself: the daemon sees
// any_fault in the feedback and stops all six together.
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
#include "hal/canopen/drive_control.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/failure.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/sdo_client.hpp"
#include "stewart/types.hpp"

namespace stewart::canopen {

/// Result of a cycle call. Positive / zero: working; negative: something is latched or wrong.
enum class CycleResult : std::int8_t {
  kOk = 0,
  kNotOperational = -1,  ///< called before activate() or after deactivate(): nothing sent
  kFault = -2,           ///< at least one drive has a latched failure (see drive(i).failure)
};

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
  std::int32_t target_counts = 0;    ///< last target sent
  bool tpdo_seen = false;            ///< at least one TPDO since configure()
  bool tpdo_this_cycle = false;      ///< a TPDO arrived since the last SYNC
  std::uint32_t tpdo_missing = 0;    ///< consecutive SYNCs without a TPDO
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

  // ---- requests: any thread, noexcept, taken at the next cycle_write ----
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
  void apply_requests(TimePoint now) noexcept;

  can::CanBus& bus_;
  CanopenConfig config_;
  MasterHooks hooks_;
  SdoClient sdo_;
  BusLoad bus_load_;
  std::array<DriveStatus, kLegs> drives_{};
  std::array<DriveControl, kLegs> control_{};
  std::atomic<unsigned> requests_{0};
  bool configured_ = false;
  bool operational_ = false;
  bool sync_sent_ = false;        ///< a SYNC went out since the last cycle_read
  bool bus_off_latched_ = false;
  TimePoint next_heartbeat_{};
  NmtState own_state_ = NmtState::kPreOperational;
  Failure last_failure_{};
  std::uint64_t cycles_ = 0;
  std::uint64_t stale_cycles_ = 0;
  std::uint64_t send_errors_ = 0;
  std::array<bool, kLegs> booted_{};  ///< boot-up message seen since the NMT reset
};

}  // namespace stewart::canopen
