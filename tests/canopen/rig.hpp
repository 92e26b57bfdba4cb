// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Test rig: the master and six simulated drives on one in-process virtual bus, driven step by step
// with a manual clock, so every test is deterministic (no sleeping threads).

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "hal/can/logging_bus.hpp"
#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/master.hpp"
#include "hal/virtual/simulated_drive_set.hpp"

namespace stewart::test {

class CanopenRig {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  static constexpr std::chrono::microseconds kWaitStep{200};  ///< manual-clock step while set-up waits

  static canopen::CanopenConfig default_config() {
    canopen::CanopenConfig c;
    c.simulation.initial_length = 1.6;
    return c;
  }

  /// `log_path` non-empty: the master's side of the bus is recorded in candump format.
  explicit CanopenRig(const canopen::CanopenConfig& config = default_config(),
                      const std::string& log_path = {})
      : CanopenRig(config, config, log_path) {}

  /// The drives built from `drive_config` (e.g. with node ids swapped against what the master expects).
  CanopenRig(const canopen::CanopenConfig& config, const canopen::CanopenConfig& drive_config,
             const std::string& log_path = {})
      : config_(config) {
    if (!log_path.empty()) {
      can::CandumpLoggerOptions options;
      options.interface_name = "vcan0";
      options.ring_capacity = 1u << 18;  // the test runs faster than real time: keep every frame
      log_ = std::make_unique<can::CandumpLoggingBus>(master_ep_, log_path, options);
    }
    drives_ = std::make_unique<sim::SimulatedDriveSet>(drive_ep_, drive_config);
    canopen::MasterHooks hooks;
    hooks.now = [this] { return clock_; };
    hooks.wait = [this](TimePoint) { advance(kWaitStep); };
    master_ = std::make_unique<canopen::Master>(log_ ? static_cast<can::CanBus&>(*log_) : master_ep_, config_,
                                                hooks);
  }

  canopen::Master& master() { return *master_; }
  sim::SimulatedDriveSet& drives() { return *drives_; }
  can::VirtualBus& bus() { return bus_; }
  can::VirtualBus::Endpoint& master_endpoint() { return master_ep_; }
  can::CandumpLoggingBus* log() { return log_.get(); }
  TimePoint now() const { return clock_; }
  const canopen::CanopenConfig& config() const { return config_; }

  /// Lets time pass for the drives only (the master is silent, as if dead).
  void advance(std::chrono::microseconds dt) {
    clock_ += dt;
    drives_->step(clock_);
    if (observer_) observer_();
  }

  /// Called after every step of the drives (also while the master's set-up code waits).
  void set_observer(std::function<void()> observer) { observer_ = std::move(observer); }

  void power_on() { drives_->power_on(clock_); }

  void boot() {
    power_on();
    master_->configure();
    master_->activate();
  }

  /// One loop cycle as the daemon runs it: read, write, then the drives answer; time moves one period.
  canopen::CycleResult cycle(const LegVector& targets) {
    master_->cycle_read(clock_);
    const auto r = master_->cycle_write(targets, clock_);
    drives_->step(clock_);
    if (observer_) observer_();
    clock_ += std::chrono::microseconds{config_.cycle_us};
    return r;
  }

  /// Actual positions as the master last saw them (a hold target).
  LegVector actual() const {
    LegVector v;
    for (std::size_t i = 0; i < kLegs; ++i)
      v[static_cast<Eigen::Index>(i)] = master_->drive(i).actual_position;
    return v;
  }

  /// Requests enable and runs cycles until every drive is enabled; false after `max_cycles`.
  bool enable_all(int max_cycles = 50) {
    master_->request_enable();
    const LegVector hold = actual();
    for (int i = 0; i < max_cycles; ++i) {
      cycle(hold);
      if (master_->all_enabled()) return true;
    }
    return false;
  }

 private:
  canopen::CanopenConfig config_;
  can::VirtualBus bus_{"vbus"};
  can::VirtualBus::Endpoint& master_ep_ = bus_.add_endpoint("master");
  can::VirtualBus::Endpoint& drive_ep_ = bus_.add_endpoint("drives");
  std::unique_ptr<can::CandumpLoggingBus> log_;
  std::unique_ptr<sim::SimulatedDriveSet> drives_;
  std::unique_ptr<canopen::Master> master_;
  TimePoint clock_{std::chrono::seconds{1000}};
  std::function<void()> observer_;
};

}  // namespace stewart::test
