// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/backends/virtual_hal.hpp"

#include <thread>

#include "hal/can/socketcan_bus.hpp"

namespace stewart::hal {

VirtualHal::VirtualHal(const canopen::CanopenConfig& config, const sim::SimulationConfig& simulation)
    : MasterHal("virtual") {
  can::CanBus* master_bus = nullptr;
  can::CanBus* drive_bus = nullptr;
  if (can::SocketCanBus::probe(config.interface).empty()) {
    master_socket_ = std::make_unique<can::SocketCanBus>(config.interface);
    drive_socket_ = std::make_unique<can::SocketCanBus>(config.interface);
    master_bus = master_socket_.get();
    drive_bus = drive_socket_.get();
    threaded_ = true;
    name_ = "virtual:" + config.interface;
  } else {
    virtual_bus_ = std::make_unique<can::VirtualBus>("virtual");
    master_bus = &virtual_bus_->add_endpoint("master");
    drive_bus = &virtual_bus_->add_endpoint("drives");
    name_ = "virtual:in-process";
  }
  drives_ = std::make_unique<sim::SimulatedDriveSet>(*drive_bus, config, simulation);
  canopen::MasterHooks hooks;
  if (!threaded_) {
    // Set-up never blocks on the in-process bus: while the master waits, the drives answer here.
    hooks.now = [] { return std::chrono::steady_clock::now(); };
    hooks.wait = [this](std::chrono::steady_clock::time_point deadline) {
      drives_->step(std::chrono::steady_clock::now());
      const auto next = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
      std::this_thread::sleep_until(next < deadline ? next : deadline);
    };
  }
  init_master(*master_bus, config, std::move(hooks));
}

VirtualHal::~VirtualHal() {
  stop_worker();  // it may be configuring a drive over the bus destroyed below
  if (threaded_ && drives_) drives_->stop();
}

Result VirtualHal::configure() {
  try {
    if (threaded_) {
      drives_->start();
    } else {
      drives_->power_on(std::chrono::steady_clock::now());
    }
  } catch (const std::exception& e) {
    setup_error_ = std::string("simulated drives: ") + e.what();
    return Result::kError;
  }
  return MasterHal::configure();
}

Result VirtualHal::deactivate() {
  const Result result = MasterHal::deactivate();
  if (!threaded_) drives_->step(std::chrono::steady_clock::now());
  return result;
}

void VirtualHal::after_write(std::chrono::steady_clock::time_point now) noexcept {
  if (!threaded_) drives_->step(now);
}

bool VirtualHal::inject_fault(std::size_t drive, SimulatedFault fault) noexcept {
  if (drive >= kLegs) return false;
  switch (fault) {
    case SimulatedFault::kFault:
      drives_->fault_now(drive);
      return true;
    case SimulatedFault::kReboot:
      drives_->power_cycle(drive, std::chrono::steady_clock::now());
      return true;
    case SimulatedFault::kCanWarning:
      drives_->warn_now(drive, 0x8120);
      return true;
    case SimulatedFault::kNoHeartbeat:
    case SimulatedFault::kSilent: {
      sim::DriveFaults faults = drives_->faults(drive);
      (fault == SimulatedFault::kSilent ? faults.silent : faults.no_heartbeat) = true;
      drives_->set_faults(drive, faults);
      return true;
    }
  }
  return false;
}

}  // namespace stewart::hal
