// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Random sessions (count and seed from argv): requests, drive faults, lost heartbeats, silent drives,
// dropped TPDOs, bus-off episodes and target steps in random order. On every cycle: a drive is in
// kFault exactly when it has a latched reason; a drive the master has latched for a few cycles is never
// left in "operation enabled"; nothing allocates. At the end, once the faults are healed, a fault reset
// and an enable bring all six back.
#include <gtest/gtest.h>

#include <random>

#include "rig.hpp"
#include "support/allocation_counter.hpp"
#include "support/property_args.hpp"

using namespace stewart;
using namespace stewart::canopen;
using DriveState = hal::DriveState;

TEST(CanopenMasterProperty, RandomFaultSessionsEndInDefinedStatesAndRecover) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> leg_of(0, 5);
  for (std::uint64_t c = 0; c < args.count; ++c) {
    SCOPED_TRACE(::testing::Message() << "case " << c << " seed " << args.seed);
    test::CanopenRig rig;
    rig.boot();
    ASSERT_TRUE(rig.enable_all());
    const LegVector base = rig.actual();
    LegVector target = base;
    std::array<int, kLegs> latched_for{};
    std::array<int, kLegs> reachable_for{};  // RPDOs act at the next SYNC: a stop needs 2 cycles on the bus
    bool bus_off = false;
    std::size_t allocations = 0;
    for (int k = 0; k < 300; ++k) {
      const double r = u(rng);
      const auto leg = static_cast<std::size_t>(leg_of(rng));
      sim::DriveFaults f = rig.drives().faults(leg);
      if (r < 0.02) rig.master().request_enable();
      else if (r < 0.03) rig.master().request_disable();
      else if (r < 0.04) rig.master().request_quick_stop();
      else if (r < 0.06) rig.master().request_fault_reset();
      else if (r < 0.07) rig.drives().fault_now(leg, 0x5530);
      else if (r < 0.08) { f.no_heartbeat = !f.no_heartbeat; rig.drives().set_faults(leg, f); }
      else if (r < 0.085) { f.silent = !f.silent; rig.drives().set_faults(leg, f); }
      else if (r < 0.09) { f.fail_to_enable = !f.fail_to_enable; rig.drives().set_faults(leg, f); }
      else if (r < 0.095) rig.bus().faults().drop_matching(0x180 + rig.config().drives[leg].node_id, 0x7FF, 1 + leg);
      else if (r < 0.1) {
        bus_off = !bus_off;
        bus_off ? rig.master_endpoint().inject_state(can::BusState::kBusOff) : rig.master_endpoint().recover();
      } else if (r < 0.15) {
        target[static_cast<Eigen::Index>(leg)] = base[static_cast<Eigen::Index>(leg)] + (u(rng) < 0.2 ? 0.08 : 0.004) * (u(rng) - 0.5);
      }
      const auto t = rig.now();
      {
        test::AllocationGuard guard;
        rig.master().cycle_read(t);
        rig.master().cycle_write(target, t);
        allocations += guard.allocations();
      }
      rig.drives().step(t);
      rig.advance(std::chrono::microseconds{2000});
      for (std::size_t i = 0; i < kLegs; ++i) {
        const DriveStatus& d = rig.master().drive(i);
        ASSERT_EQ(d.hal_state == DriveState::kFault, static_cast<bool>(d.failure))
            << "cycle " << k << " leg " << i << " state " << hal::to_string(d.hal_state) << ": " << describe(d.failure);
        if (d.failure) {
          ASSERT_EQ(describe(d.failure).find("unknown"), std::string::npos) << describe(d.failure);
        }
        latched_for[i] = d.failure ? latched_for[i] + 1 : 0;
        const auto s = rig.drives().snapshot(i);
        const bool reachable = !bus_off && !rig.drives().faults(i).silent;
        reachable_for[i] = reachable ? reachable_for[i] + 1 : 0;
        if (latched_for[i] >= 3 && reachable_for[i] >= 3 && rig.master().drive(i).tpdo_missing == 0) {
          ASSERT_NE(s.state, cia402::State::kOperationEnabled)
              << "cycle " << k << " leg " << i << " latched '" << describe(d.failure) << "' but still enabled";
        }
      }
    }
    EXPECT_EQ(allocations, 0u);
    // Heal everything, let the heartbeats come back, reset and enable.
    for (std::size_t i = 0; i < kLegs; ++i) rig.drives().set_faults(i, sim::DriveFaults{});
    rig.bus().faults().clear();
    rig.master_endpoint().recover();
    const LegVector hold = rig.actual();
    for (int k = 0; k < 30; ++k) rig.cycle(hold);
    rig.master().request_fault_reset();
    for (int k = 0; k < 10; ++k) rig.cycle(rig.actual());
    const bool enabled = rig.enable_all(100);
    std::string states;
    for (std::size_t i = 0; i < kLegs; ++i) {
      const auto s = rig.drives().snapshot(i);
      states += ::testing::PrintToString(i) + ": master " + hal::to_string(rig.master().drive(i).hal_state) + " / " +
                describe(rig.master().drive(i).failure) + ", drive " + cia402::to_string(s.state) + " nmt " +
                to_string(s.nmt) + "; ";
    }
    EXPECT_TRUE(enabled) << states;
  }
}

STEWART_PROPERTY_MAIN()
