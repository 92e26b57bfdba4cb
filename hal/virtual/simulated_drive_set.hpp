// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The six simulated drives of a rig on one bus endpoint: what the daemon's virtual backend and
// stewart-drivesim run. A set may serve only some of the legs (stewart-drivesim --legs: one process per
// drive gives each drive its own thread, socket and timers); the others stay unpowered and silent, as if
// absent. Either step-by-step with a manual clock (deterministic tests: step(now)), or on an own thread
// with the steady clock (start() / stop()). All public methods are thread-safe (one
// mutex); they are simulation control, not RT code, but none allocates after construction.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <thread>

#include "hal/can/can_bus.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/virtual/simulated_drive.hpp"
#include "hal/virtual/simulation_config.hpp"
#include "stewart/types.hpp"

namespace stewart::sim {

/// Parameters of drive `leg`: node id, units and serial from the canopen section, behaviour from the
/// simulation section.
SimulatedDriveParams drive_params(const canopen::CanopenConfig& config, const SimulationConfig& simulation,
                                  std::size_t leg);

/// Which legs a set serves.
using ServedLegs = std::array<bool, kLegs>;
inline constexpr ServedLegs kAllLegs{true, true, true, true, true, true};

class SimulatedDriveSet {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  /// Set-up. The bus endpoint must outlive the set; the set owns the receiving side of it. Only the
  /// drives of `served` legs are ever powered, hear frames or run; fault injection and observation
  /// take the leg index of any leg (an unserved drive stays unpowered).
  SimulatedDriveSet(can::CanBus& bus, const canopen::CanopenConfig& config, const SimulationConfig& simulation = {},
                    const ServedLegs& served = kAllLegs);
  ~SimulatedDriveSet();
  SimulatedDriveSet(const SimulatedDriveSet&) = delete;
  SimulatedDriveSet& operator=(const SimulatedDriveSet&) = delete;

  /// Powers every served drive on (boot-up messages).
  void power_on(TimePoint now);
  /// True when this set runs the drive of `leg`.
  bool serves(std::size_t leg) const noexcept { return leg < kLegs && served_[leg]; }
  /// Handles every frame pending on the bus, then the time-driven work, at `now`. Returns the number
  /// of frames handled.
  std::size_t step(TimePoint now);

  /// Runs power_on() and then step() on an own thread with the steady clock, waking on every frame
  /// and at least every `tick`. Throws std::logic_error when already running.
  void start(std::chrono::microseconds tick = std::chrono::microseconds{500});
  /// Stops the thread (joins). No-op when not running.
  void stop();
  bool running() const noexcept { return running_.load(); }

  // ---- fault injection and observation (thread-safe) ----
  void set_faults(std::size_t leg, const DriveFaults& faults);
  DriveFaults faults(std::size_t leg) const;
  void fault_now(std::size_t leg, std::uint16_t emcy_code = 0x1000);
  /// Power loss of one drive (silent, brake holds, configuration lost) and its return (boot-up; a
  /// drive this set does not serve stays off).
  void power_off(std::size_t leg);
  void power_on(std::size_t leg, TimePoint now);
  DriveSnapshot snapshot(std::size_t leg) const;
  /// An EMCY without a fault (SimulatedDrive::warn_now).
  void warn_now(std::size_t leg, std::uint16_t emcy_code);
  /// Power loss and return of one drive (SimulatedDrive::power_cycle; served drives only).
  void power_cycle(std::size_t leg, TimePoint now);
  /// Leg index of a node id, or -1.
  int leg_of(NodeId node) const noexcept;

 private:
  void run(std::chrono::microseconds tick);
  /// One received frame to every served drive / the time-driven work of every served drive (mutex held).
  void handle_locked(const can::CanFrame& frame, TimePoint now);
  void tick_locked(TimePoint now);

  can::CanBus& bus_;
  std::array<SimulatedDrive, kLegs> drives_;
  ServedLegs served_;
  mutable std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
};

}  // namespace stewart::sim
