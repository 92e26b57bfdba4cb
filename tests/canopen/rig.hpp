// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Test rig: the master and six simulated drives on one in-process virtual bus, driven step by step
// with a manual clock, so every test is deterministic (no sleeping threads). The master sends through
// a RefusingBus (TX failures on demand); options add a candump log of the master's side, a supervision
// config, and a tester endpoint that hears every frame. The master can be replaced while the drives
// keep running (a daemon restart).

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/can/logging_bus.hpp"
#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/master.hpp"
#include "hal/virtual/simulated_drive_set.hpp"
#include "refusing_bus.hpp"

namespace stewart::test {

/// What the rig is built from: the master's canopen section with the simulated drives' section beside
/// it, as a deployment config holds them. The rig's drives start at 1.6 m, mid-stroke, also when it is
/// built from a plain canopen config.
struct CanopenRigConfig : canopen::CanopenConfig {
  CanopenRigConfig() { simulation.initial_length = kInitialLength; }
  CanopenRigConfig(const canopen::CanopenConfig& canopen)  // NOLINT(google-explicit-constructor)
      : canopen::CanopenConfig(canopen) {
    simulation.initial_length = kInitialLength;
  }
  static constexpr double kInitialLength = 1.6;  ///< [m]
  sim::SimulationConfig simulation;
};

struct CanopenRigOptions {
  /// The drives' config when it differs from the master's (e.g. node ids swapped against what the
  /// master expects); empty: the master's.
  std::optional<canopen::CanopenConfig> drive_config;
  std::string log_path;  ///< non-empty: the master's side of the bus is recorded in candump format
  std::optional<hal::SupervisionConfig> supervision;  ///< set on every master the rig builds
  bool tester = false;                                ///< a third endpoint that hears every frame (heard())
};

class CanopenRig {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  static constexpr std::chrono::microseconds kWaitStep{200};  ///< manual-clock step while set-up waits

  static CanopenRigConfig default_config() { return {}; }

  /// `log_path` non-empty: the master's side of the bus is recorded in candump format.
  explicit CanopenRig(const CanopenRigConfig& config = default_config(), const std::string& log_path = {})
      : CanopenRig(config, CanopenRigOptions{std::nullopt, log_path, std::nullopt, false}) {}

  /// The drives built from `drive_config` (e.g. with node ids swapped against what the master expects).
  CanopenRig(const CanopenRigConfig& config, const canopen::CanopenConfig& drive_config,
             const std::string& log_path = {})
      : CanopenRig(config, CanopenRigOptions{drive_config, log_path, std::nullopt, false}) {}

  CanopenRig(const CanopenRigConfig& config, const CanopenRigOptions& options)
      : config_(config), simulation_(config.simulation), supervision_(options.supervision) {
    if (options.tester) tester_ = &bus_.add_endpoint("tester");
    if (!options.log_path.empty()) {
      can::CandumpLoggerOptions log_options;
      log_options.interface_name = "vcan0";
      log_options.ring_capacity = 1u << 18;  // the test runs faster than real time: keep every frame
      log_ = std::make_unique<can::CandumpLoggingBus>(master_ep_, options.log_path, log_options);
    }
    // A refused frame never reaches the bus, so the refusing bus sits between the master and the log.
    refusing_ = std::make_unique<RefusingBus>(log_ ? static_cast<can::CanBus&>(*log_) : master_ep_);
    drives_ = std::make_unique<sim::SimulatedDriveSet>(drive_ep_, options.drive_config.value_or(config),
                                                       config.simulation);
    new_master();
  }

  /// Replaces the master (the old one vanishes without a word, as a killed daemon's would).
  void new_master() {
    master_.reset();
    canopen::MasterHooks hooks;
    hooks.now = [this] { return clock_; };
    hooks.wait = [this](TimePoint) { advance(kWaitStep); };
    master_ = std::make_unique<canopen::Master>(*refusing_, config_, hooks);
    if (supervision_) master_->set_supervision(*supervision_);
  }

  canopen::Master& master() { return *master_; }
  sim::SimulatedDriveSet& drives() { return *drives_; }
  can::VirtualBus& bus() { return bus_; }
  can::VirtualBus::Endpoint& master_endpoint() { return master_ep_; }
  can::CandumpLoggingBus* log() { return log_.get(); }
  RefusingBus& refusing() { return *refusing_; }
  TimePoint now() const { return clock_; }
  const canopen::CanopenConfig& config() const { return config_; }
  const sim::SimulationConfig& simulation() const { return simulation_; }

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

  hal::ActuatorFeedback feedback() const {
    hal::ActuatorFeedback fb;
    master_->fill_feedback(fb);
    return fb;
  }

  /// Every frame the tester endpoint heard since the last call (needs CanopenRigOptions::tester).
  std::vector<can::CanFrame> heard() {
    if (tester_ == nullptr) throw std::logic_error("CanopenRig::heard: the rig was built without a tester");
    std::vector<can::CanFrame> frames;
    can::CanFrame f;
    while (!tester_->receive(f, TimePoint{})) frames.push_back(f);
    return frames;
  }

 private:
  canopen::CanopenConfig config_;
  sim::SimulationConfig simulation_;
  std::optional<hal::SupervisionConfig> supervision_;
  can::VirtualBus bus_{"vbus"};
  can::VirtualBus::Endpoint& master_ep_ = bus_.add_endpoint("master");
  can::VirtualBus::Endpoint& drive_ep_ = bus_.add_endpoint("drives");
  can::VirtualBus::Endpoint* tester_ = nullptr;
  std::unique_ptr<can::CandumpLoggingBus> log_;
  std::unique_ptr<RefusingBus> refusing_;
  std::unique_ptr<sim::SimulatedDriveSet> drives_;
  std::unique_ptr<canopen::Master> master_;
  TimePoint clock_{std::chrono::seconds{1000}};
  std::function<void()> observer_;
};

}  // namespace stewart::test
