// Cost of one master cycle (cycle_read + cycle_write: 6 TPDOs in, 6 RPDOs + SYNC out) on the
// in-process virtual bus, and of one step of the six simulated drives answering it.
//   build-canopen/tests/canopen/bench_canopen_cycle
#include <benchmark/benchmark.h>

#include "rig.hpp"

namespace {
/// Boots and enables the rig; false (benchmark marked as failed) when that does not work.
bool ready(stewart::test::CanopenRig& rig, benchmark::State& state) {
  rig.boot();
  if (rig.enable_all()) return true;
  state.SkipWithError("drives did not enable");
  return false;
}

void BM_MasterCycle(benchmark::State& state) {
  stewart::test::CanopenRig rig;
  if (!ready(rig, state)) return;
  const stewart::LegVector hold = rig.actual();
  auto t = rig.now();
  for (auto _ : state) {
    rig.master().cycle_read(t);
    rig.master().cycle_write(hold, t);
    state.PauseTiming();
    rig.drives().step(t);
    t += std::chrono::microseconds{2000};
    state.ResumeTiming();
  }
  if (rig.master().any_fault()) state.SkipWithError(rig.master().last_error().c_str());
}
BENCHMARK(BM_MasterCycle);

void BM_SimulatedDrivesStep(benchmark::State& state) {
  stewart::test::CanopenRig rig;
  if (!ready(rig, state)) return;
  const stewart::LegVector hold = rig.actual();
  auto t = rig.now();
  for (auto _ : state) {
    state.PauseTiming();
    rig.master().cycle_read(t);
    rig.master().cycle_write(hold, t);
    state.ResumeTiming();
    rig.drives().step(t);
    t += std::chrono::microseconds{2000};
  }
}
BENCHMARK(BM_SimulatedDrivesStep);
}  // namespace

BENCHMARK_MAIN();
