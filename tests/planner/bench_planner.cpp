// One planner step on the paper's rig (path eval, IK + T' + T'', bounds, kappa + lambda_v, filter,
// braking-profile lookup, next-state evaluation), moving between random feasible targets with
// retargets. BM_PlannerStep: Google Benchmark's mean; BM_PlannerStepDistribution: 10^5 individually
// timed steps -> p50 / p99 / p99.9 / max counters [us] (the max includes the cycles that adopt a new
// target and build its braking profile).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>
#include <vector>

#include "planner/planner_fixture.hpp"

namespace stewart::planner {
namespace {

struct Scenario {
  Planner planner;
  std::vector<PreparedMove> moves;
  std::size_t next = 0;
  PlannerOutput out;

  Scenario() : planner(test::planner_rig().kin, &test::planner_rig().map, test::planner_rig().regulation,
                       test::planner_rig().config) {
    const auto& kin = test::planner_rig().kin;
    planner.reset(kin.geometry().neutral_pose);
    std::mt19937_64 rng(42);
    Pose from = kin.geometry().neutral_pose;
    while (moves.size() < 200) {
      const Pose to = test::random_feasible_pose(rng, kin);
      const auto c = planner.validate_move({to, 0.0, moves.size()}, from);
      if (c.ok()) moves.push_back(c.value), from = to;
    }
  }
  // One cycle; a new target when the last one finished, and a retarget every 700 cycles.
  void cycle(std::uint64_t k) {
    if (out.status == Status::kFinished || out.status == Status::kIdle || k % 700 == 350) {
      planner.submit(moves[next++ % moves.size()]);
    }
    planner.step(out);
  }
};

void BM_PlannerStep(benchmark::State& state) {
  Scenario sc;
  std::uint64_t k = 0;
  for (auto _ : state) {
    sc.cycle(k++);
    benchmark::DoNotOptimize(sc.out.lengths);
  }
}
BENCHMARK(BM_PlannerStep);

void BM_PlannerStepDistribution(benchmark::State& state) {
  Scenario sc;
  constexpr int kSteps = 100000;
  std::vector<double> us(kSteps), cpu(kSteps);
  auto thread_cpu_us = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
  };
  for (auto _ : state) {
    for (int k = 0; k < kSteps; ++k) {
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      sc.cycle(static_cast<std::uint64_t>(k));
      const auto t1 = std::chrono::steady_clock::now();
      cpu[k] = thread_cpu_us() - c0;
      us[k] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    }
    benchmark::DoNotOptimize(sc.out.lengths);
  }
  // Wall time includes preemption on a shared machine; thread CPU time shows the step's own worst case.
  std::sort(us.begin(), us.end());
  std::sort(cpu.begin(), cpu.end());
  state.counters["p50_us"] = us[kSteps / 2];
  state.counters["p99_us"] = us[kSteps * 99 / 100];
  state.counters["p999_us"] = us[kSteps * 999 / 1000];
  state.counters["max_us"] = us.back();
  state.counters["cpu_p50_us"] = cpu[kSteps / 2];
  state.counters["cpu_max_us"] = cpu.back();
  state.counters["infeasible"] = static_cast<double>(sc.planner.counters().infeasible_cycles);
}
BENCHMARK(BM_PlannerStepDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stewart::planner

BENCHMARK_MAIN();
