// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/virtual/simulated_drive_set.hpp"

#include <cmath>
#include <stdexcept>

namespace stewart::sim {

SimulatedDriveParams drive_params(const canopen::CanopenConfig& config, const SimulationConfig& simulation,
                                  std::size_t leg) {
  SimulatedDriveParams p;
  p.node = config.drives.at(leg).node_id;
  p.units = config.drives[leg].units;
  p.servo = simulation.servo;
  p.following_error_limit = simulation.following_error_limit;
  p.initial_length = std::isnan(simulation.initial_length) ? p.units.offset : simulation.initial_length;
  // The serial number belongs to the drive of this leg (it moves with the drive if node ids are swapped).
  p.identity = {simulation.vendor_id, simulation.product_code, simulation.revision,
                config.drives[leg].serial.value_or(0x1000u + static_cast<std::uint32_t>(leg))};
  p.incremental = config.reference.encoder == canopen::EncoderKind::kIncremental;
  p.power_on_counts = simulation.power_on_counts;
  p.home_switch = simulation.home_switch;
  p.negative_limit_switch = simulation.negative_limit_switch;
  p.index_phase = simulation.index_phase;
  p.stroke_min = config.limits.stroke_min;
  p.stroke_max = config.limits.stroke_max;
  return p;
}

namespace {
std::array<SimulatedDrive, kLegs> make_drives(const canopen::CanopenConfig& config,
                                              const SimulationConfig& simulation) {
  return {SimulatedDrive(drive_params(config, simulation, 0)), SimulatedDrive(drive_params(config, simulation, 1)),
          SimulatedDrive(drive_params(config, simulation, 2)), SimulatedDrive(drive_params(config, simulation, 3)),
          SimulatedDrive(drive_params(config, simulation, 4)), SimulatedDrive(drive_params(config, simulation, 5))};
}
}  // namespace

SimulatedDriveSet::SimulatedDriveSet(can::CanBus& bus, const canopen::CanopenConfig& config,
                                     const SimulationConfig& simulation, const ServedLegs& served)
    : bus_(bus), drives_(make_drives(config, simulation)), served_(served) {
  static_assert(kLegs == 6, "make_drives lists six drives");
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (!served_[i]) drives_[i].power_off();  // absent: never powered here
  }
}

SimulatedDriveSet::~SimulatedDriveSet() { stop(); }

void SimulatedDriveSet::power_on(TimePoint now) {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (served_[i]) drives_[i].power_on(bus_, now);
  }
}

void SimulatedDriveSet::handle_locked(const can::CanFrame& frame, TimePoint now) {
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (served_[i]) drives_[i].on_frame(frame, bus_, now);
  }
}

void SimulatedDriveSet::tick_locked(TimePoint now) {
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (served_[i]) drives_[i].tick(bus_, now);
  }
}

std::size_t SimulatedDriveSet::step(TimePoint now) {
  std::lock_guard lock(mutex_);
  std::size_t handled = 0;
  can::CanFrame frame;
  while (!bus_.receive(frame, TimePoint{})) {
    handle_locked(frame, now);
    ++handled;
  }
  tick_locked(now);
  return handled;
}

void SimulatedDriveSet::start(std::chrono::microseconds tick) {
  if (running_.exchange(true)) throw std::logic_error("SimulatedDriveSet::start: already running");
  stop_ = false;
  power_on(std::chrono::steady_clock::now());
  thread_ = std::thread([this, tick] { run(tick); });
}

void SimulatedDriveSet::stop() {
  if (!running_.load()) return;
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

void SimulatedDriveSet::run(std::chrono::microseconds tick) {
  can::CanFrame frame;
  while (!stop_.load(std::memory_order_relaxed)) {
    const auto now = std::chrono::steady_clock::now();
    const std::error_code ec = bus_.receive(frame, now + tick);
    std::lock_guard lock(mutex_);
    const auto t = std::chrono::steady_clock::now();
    if (!ec) {
      handle_locked(frame, t);
      while (!bus_.receive(frame, TimePoint{})) handle_locked(frame, t);
    } else if (ec == std::errc::network_down) {
      std::this_thread::sleep_for(tick);  // our controller is bus-off: nothing to hear
    }
    tick_locked(t);
  }
}

void SimulatedDriveSet::set_faults(std::size_t leg, const DriveFaults& faults) {
  std::lock_guard lock(mutex_);
  drives_.at(leg).set_faults(faults);
}

DriveFaults SimulatedDriveSet::faults(std::size_t leg) const {
  std::lock_guard lock(mutex_);
  return drives_.at(leg).faults();
}

void SimulatedDriveSet::power_off(std::size_t leg) {
  std::lock_guard lock(mutex_);
  drives_.at(leg).power_off();
}

void SimulatedDriveSet::power_on(std::size_t leg, TimePoint now) {
  std::lock_guard lock(mutex_);
  if (served_.at(leg)) drives_[leg].power_on(bus_, now);
}

void SimulatedDriveSet::fault_now(std::size_t leg, std::uint16_t emcy_code) {
  std::lock_guard lock(mutex_);
  drives_.at(leg).fault_now(emcy_code);
}

void SimulatedDriveSet::warn_now(std::size_t leg, std::uint16_t emcy_code) {
  std::lock_guard lock(mutex_);
  drives_.at(leg).warn_now(emcy_code);
}

void SimulatedDriveSet::power_cycle(std::size_t leg, TimePoint now) {
  std::lock_guard lock(mutex_);
  if (served_.at(leg)) drives_[leg].power_cycle(bus_, now);
}

DriveSnapshot SimulatedDriveSet::snapshot(std::size_t leg) const {
  std::lock_guard lock(mutex_);
  return drives_.at(leg).snapshot();
}

int SimulatedDriveSet::leg_of(NodeId node) const noexcept {
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (drives_[i].node() == node) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace stewart::sim
