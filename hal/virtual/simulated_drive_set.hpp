// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The six simulated drives of a rig on one bus endpoint: what the daemon's virtual backend and
// stewart-drivesim run. Either step-by-step with a manual clock (deterministic tests: step(now)), or on
// an own thread with the steady clock (start() / stop()). All public methods are thread-safe (one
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

class SimulatedDriveSet {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  /// Set-up. The bus endpoint must outlive the set; the set owns the receiving side of it.
  SimulatedDriveSet(can::CanBus& bus, const canopen::CanopenConfig& config, const SimulationConfig& simulation = {});
  ~SimulatedDriveSet();
  SimulatedDriveSet(const SimulatedDriveSet&) = delete;
  SimulatedDriveSet& operator=(const SimulatedDriveSet&) = delete;

  /// Powers every drive on (boot-up messages).
  void power_on(TimePoint now);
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
  /// Power loss of one drive (silent, brake holds, configuration lost) and its return (boot-up).
  void power_off(std::size_t leg);
  void power_on(std::size_t leg, TimePoint now);
  DriveSnapshot snapshot(std::size_t leg) const;
  /// An EMCY without a fault (SimulatedDrive::warn_now).
  void warn_now(std::size_t leg, std::uint16_t emcy_code);
  /// Power loss and return of one drive (SimulatedDrive::power_cycle).
  void power_cycle(std::size_t leg, TimePoint now);
  /// Leg index of a node id, or -1.
  int leg_of(NodeId node) const noexcept;

 private:
  void run(std::chrono::microseconds tick);

  can::CanBus& bus_;
  std::array<SimulatedDrive, kLegs> drives_;
  mutable std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
};

}  // namespace stewart::sim
