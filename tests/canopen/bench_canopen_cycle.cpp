// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Cost of one master cycle (cycle_read + cycle_write: 6 TPDOs in, 6 RPDOs + SYNC out) on the
// in-process virtual bus, and of a whole cycle with the six simulated drives answering it. No timer
// is paused inside the loops (pausing costs more than what is measured).
//   build/tests/canopen/bench_canopen_cycle
#include <benchmark/benchmark.h>

#include <vector>

#include "hal/canopen/cob_id.hpp"
#include "rig.hpp"

namespace {
/// Boots and enables the rig; false (benchmark marked as failed) when that does not work.
bool ready(stewart::test::CanopenRig& rig, benchmark::State& state) {
  rig.boot();
  if (rig.enable_all()) return true;
  state.SkipWithError("drives did not enable");
  return false;
}

/// The master alone: the drives' answers of one cycle (six TPDOs, and their heartbeats every tenth
/// cycle, as the simulated drives sent them) are replayed from a stand-in endpoint, so that each
/// iteration costs the master's cycle plus six (or twelve) virtual-bus sends of about 0.1 us each
/// (bench_can_bus).
void BM_MasterCycle(benchmark::State& state) {
  using namespace stewart;
  test::CanopenRig rig;
  if (!ready(rig, state)) return;
  can::VirtualEndpointOptions options;
  options.rx_capacity = 16;  // the stand-in never reads: the master's frames overflow its small ring
  can::VirtualBus::Endpoint& standin = rig.bus().add_endpoint("drives-standin", options);
  const LegVector hold = rig.actual();
  std::vector<can::CanFrame> tpdos, heartbeats;
  {
    can::VirtualBus::Endpoint& listener = rig.bus().add_endpoint("listener");
    for (int i = 0; i < 12 && (tpdos.size() < kLegs || heartbeats.size() < kLegs); ++i) {
      rig.cycle(hold);
      can::CanFrame f;
      while (!listener.receive(f, {})) {
        const auto kind = canopen::classify_cob_id(f.id).kind;
        if (kind == canopen::CobKind::kTpdo1 && tpdos.size() < kLegs) tpdos.push_back(f);
        if (kind == canopen::CobKind::kHeartbeat && f.id != 0x700U + rig.config().master_node_id &&
            heartbeats.size() < kLegs) {
          heartbeats.push_back(f);
        }
      }
    }
    listener.inject_state(can::BusState::kBusOff);  // stops receiving: costs nothing from here on
  }
  if (tpdos.size() != kLegs || heartbeats.size() != kLegs) {
    state.SkipWithError("did not capture the drives' TPDOs and heartbeats");
    return;
  }
  auto t = rig.now();
  std::uint64_t n = 0;
  for (auto _ : state) {
    rig.master().cycle_read(t);
    rig.master().cycle_write(hold, t);
    for (const auto& f : tpdos) (void)standin.send(f);
    if (++n % 10 == 0) {
      for (const auto& f : heartbeats) (void)standin.send(f);
    }
    t += std::chrono::microseconds{2000};
  }
  if (rig.master().any_fault()) state.SkipWithError(rig.master().last_error().c_str());
}
BENCHMARK(BM_MasterCycle);

/// One whole cycle as the virtual backend runs it: the master, then the six simulated drives.
void BM_MasterAndSimulatedDrivesCycle(benchmark::State& state) {
  stewart::test::CanopenRig rig;
  if (!ready(rig, state)) return;
  const stewart::LegVector hold = rig.actual();
  for (auto _ : state) rig.cycle(hold);
  if (rig.master().any_fault()) state.SkipWithError(rig.master().last_error().c_str());
}
BENCHMARK(BM_MasterAndSimulatedDrivesCycle);
}  // namespace

BENCHMARK_MAIN();
