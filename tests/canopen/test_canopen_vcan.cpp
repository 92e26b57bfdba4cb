// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The master and the six simulated drives over a real kernel CAN stack (two raw sockets on vcan0),
// as on a rig. Label "vcan": runs where vcan0 exists (the tools/vcan-vm harness), and reports itself
// skipped with the reason elsewhere. Generous time-outs: timing under emulation is not faithful.
#include <gtest/gtest.h>

#include <thread>

#include "hal/can/socketcan_bus.hpp"
#include "hal/canopen/master.hpp"
#include "hal/virtual/simulated_drive_set.hpp"

using namespace stewart;
using std::chrono::milliseconds;

TEST(CanopenVcan, MasterBootsEnablesAndFollowsSimulatedDrivesOnVcan0) {
  const std::string why = can::SocketCanBus::probe("vcan0");
  if (!why.empty()) GTEST_SKIP() << why;
  canopen::CanopenConfig c;
  c.interface = "vcan0";
  c.heartbeat_timeout_ms = 3000;
  c.drive_consumer_timeout_ms = 3000;
  c.sdo_timeout_ms = 1000;
  c.enable_timeout_ms = 3000;
  c.tpdo_missing_cycles = 1000;
  can::SocketCanBus drive_bus("vcan0");
  can::SocketCanBus master_bus("vcan0");
  sim::SimulationConfig simulation;
  simulation.initial_length = 1.6;
  sim::SimulatedDriveSet drives(drive_bus, c, simulation);
  drives.start();
  canopen::Master master(master_bus, c);
  master.configure();
  master.activate();
  master.request_enable();
  const LegVector hold = LegVector::Constant(1.6);
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < 2000 && !master.all_enabled(); ++k) {
    next += milliseconds{2};
    std::this_thread::sleep_until(next);
    master.cycle_read(std::chrono::steady_clock::now());
    master.cycle_write(hold, std::chrono::steady_clock::now());
  }
  ASSERT_TRUE(master.all_enabled()) << master.last_error();
  LegVector target = hold;
  target[3] += 0.01;  // 1 cm on leg 3
  for (int k = 0; k < 500; ++k) {
    next += milliseconds{2};
    std::this_thread::sleep_until(next);
    master.cycle_read(std::chrono::steady_clock::now());
    master.cycle_write(target, std::chrono::steady_clock::now());
  }
  EXPECT_FALSE(master.any_fault()) << master.last_error();
  EXPECT_NEAR(drives.snapshot(3).position, 1.61, 1e-3);
  EXPECT_NEAR(master.drive(3).actual_position, 1.61, 1e-3);
  master.deactivate();
  drives.stop();
}
