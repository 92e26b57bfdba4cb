// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Backend `virtual`: the same CiA 402 master as on the rig, in front of six simulated drives
// (hal/virtual). When canopen.interface names a CAN interface that can be opened here (vcan0), master
// and drives talk over it and the drives run on their own thread; otherwise (no kernel CAN, the default
// on a developer machine) they share an in-process VirtualBus and the drives are stepped on the loop
// thread right after each SYNC, which keeps the simulation deterministic and cheap.
// The only backend with fault injection (hal::FaultInjection).

#include <memory>

#include "hal/backends/master_hal.hpp"
#include "hal/can/can_bus.hpp"
#include "hal/can/virtual_bus.hpp"
#include "hal/fault_injection.hpp"
#include "hal/virtual/simulated_drive_set.hpp"
#include "hal/virtual/simulation_config.hpp"

namespace stewart::hal {

class VirtualHal final : public MasterHal, public FaultInjection {
 public:
  /// Set-up (allocates, may throw). `config` is the bus and the drives' node ids and units (the same
  /// section a real bus uses), `simulation` how the simulated drives behave.
  VirtualHal(const canopen::CanopenConfig& config, const sim::SimulationConfig& simulation);
  ~VirtualHal() override;

  Result configure() override;
  Result deactivate() override;
  bool inject_fault(std::size_t drive, SimulatedFault fault) noexcept override;

  /// True when master and drives use a SocketCAN interface (vcan) rather than the in-process bus.
  bool on_socketcan() const noexcept { return threaded_; }
  /// The simulated drives (tests: fault injection beyond inject_fault, observation).
  sim::SimulatedDriveSet& drives() noexcept { return *drives_; }
  /// The in-process bus (tests: frame-level fault injection); null on SocketCAN.
  can::VirtualBus* virtual_bus() noexcept { return virtual_bus_.get(); }

 private:
  void after_write(std::chrono::steady_clock::time_point now) noexcept override;

  std::unique_ptr<can::VirtualBus> virtual_bus_;
  std::unique_ptr<can::CanBus> master_socket_, drive_socket_;
  std::unique_ptr<sim::SimulatedDriveSet> drives_;
  bool threaded_ = false;
};

}  // namespace stewart::hal
