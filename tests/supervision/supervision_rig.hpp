// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Test rig of the supervision tests: the master and six simulated drives on one in-process virtual
// bus with a manual clock (deterministic), the master sending through a RefusingBus (TX failures on
// demand), a tester endpoint that sees every frame, and masters that can be replaced while the drives
// keep running (a daemon restart).

#include <chrono>
#include <memory>
#include <vector>

#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/master.hpp"
#include "hal/virtual/simulated_drive_set.hpp"
#include "refusing_bus.hpp"

namespace stewart::test {

class SupervisionRig {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  static canopen::CanopenConfig default_config() {
    canopen::CanopenConfig c;
    c.simulation.initial_length = 1.6;
    return c;
  }
  static hal::SupervisionConfig default_supervision() {
    hal::SupervisionConfig s;
    s.following_error_limit = 0.010;
    s.following_error_time = 0.020;
    return s;
  }

  explicit SupervisionRig(const canopen::CanopenConfig& config = default_config(),
                          const hal::SupervisionConfig& supervision = default_supervision())
      : config_(config), supervision_(supervision) {
    drives_ = std::make_unique<sim::SimulatedDriveSet>(drive_ep_, config_);
    new_master();
  }

  /// Replaces the master (the old one vanishes without a word, as a killed daemon's would).
  void new_master() {
    master_.reset();
    canopen::MasterHooks hooks;
    hooks.now = [this] { return clock_; };
    hooks.wait = [this](TimePoint) { advance(std::chrono::microseconds{200}); };
    master_ = std::make_unique<canopen::Master>(refusing_, config_, hooks);
    master_->set_supervision(supervision_);
  }

  canopen::Master& master() { return *master_; }
  sim::SimulatedDriveSet& drives() { return *drives_; }
  can::VirtualBus& bus() { return bus_; }
  RefusingBus& refusing() { return refusing_; }
  TimePoint now() const { return clock_; }
  const canopen::CanopenConfig& config() const { return config_; }

  void advance(std::chrono::microseconds dt) {
    clock_ += dt;
    drives_->step(clock_);
  }
  void boot() {
    drives_->power_on(clock_);
    master_->configure();
    master_->activate();
  }
  /// One loop cycle as the daemon runs it: read (SYNC first), write, then the drives answer.
  canopen::CycleResult cycle(const LegVector& targets) {
    master_->cycle_read(clock_);
    const auto r = master_->cycle_write(targets, clock_);
    drives_->step(clock_);
    clock_ += std::chrono::microseconds{config_.cycle_us};
    return r;
  }
  LegVector actual() const {
    LegVector v;
    for (std::size_t i = 0; i < kLegs; ++i)
      v[static_cast<Eigen::Index>(i)] = master_->drive(i).actual_position;
    return v;
  }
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
  /// Every frame the tester endpoint heard since the last call.
  std::vector<can::CanFrame> heard() {
    std::vector<can::CanFrame> frames;
    can::CanFrame f;
    while (!tester_.receive(f, TimePoint{})) frames.push_back(f);
    return frames;
  }

 private:
  canopen::CanopenConfig config_;
  hal::SupervisionConfig supervision_;
  can::VirtualBus bus_{"vbus"};
  can::VirtualBus::Endpoint& master_ep_ = bus_.add_endpoint("master");
  can::VirtualBus::Endpoint& drive_ep_ = bus_.add_endpoint("drives");
  can::VirtualBus::Endpoint& tester_ = bus_.add_endpoint("tester");
  RefusingBus refusing_{master_ep_};
  std::unique_ptr<sim::SimulatedDriveSet> drives_;
  std::unique_ptr<canopen::Master> master_;
  TimePoint clock_{std::chrono::seconds{1000}};
};

}  // namespace stewart::test
