// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// One planner step on the paper's rig (path eval, IK + T' + T'', bounds, kappa + lambda_v, filter,
// braking-profile lookup, commanded-length guard), moving between random feasible targets with
// retargets, or following a cueing-like follow-mode stream at 100 Hz or 500 Hz (every sample adopted
// as a new blend target), the same moves with a leg jerk limit (retargets stopping first, or blending
// with PlannerConfig::jerk_blends; also a 100 Hz follow stream with the blends), or playing a path-mode stream at 100 Hz (the braking profile rebuilt as the
// known end moves). BM_PlannerStep: Google Benchmark's mean; BM_*Distribution: 10^5 individually timed
// steps -> p50 / p99.9 / max counters [us]: wall and thread CPU as run (p50_us, cpu_*), the smaller of
// the two per cycle (run_*: neither clock's artefact alone inflates it), and each cycle's own thread CPU,
// the median (own_*) and minimum (min_*) of five replays on a copy of the planner (the max includes the
// cycles that adopt a new target and build its braking profile). BM_FixedWorkDistribution: the same
// timing of a fixed workload, the machine's noise.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "planner/planner_fixture.hpp"

namespace stewart::planner {
namespace {

// The paper rig with a leg jerk limit of 5 m/s^3 (moves, stops and retargets jerk-limited), built once
// and kept in place (the planner keeps a pointer to its kinematics).
const test::JerkLimitedRig& jerk_rig() {
  static const test::JerkLimitedRig rig = [] {
    test::JerkLimitedRig r = test::jerk_limited_rig(5.0);
    r.config.jerk_blends = false;  // (retargets stop first: the comparison without the blends)
    return r;
  }();
  return rig;
}

// The same rig with the jerk-continuous blends (PlannerConfig::jerk_blends): retargets blend from the
// current pose acceleration instead of stopping first, and follow-mode samples are taken.
const PlannerConfig& jerk_blend_config() {
  static const PlannerConfig config = [] {
    PlannerConfig c = jerk_rig().config;
    c.jerk_blends = true;
    return c;
  }();
  return config;
}

struct Scenario {
  Planner planner;
  std::vector<PreparedMove> moves;
  std::size_t next = 0;
  PlannerOutput out;

  explicit Scenario(const Kinematics& kin = test::planner_rig().kinematics,
                    const PlannerConfig& config = test::planner_rig().planner_config)
      : planner(kin, &test::planner_rig().map, test::planner_rig().regulation, config) {
    planner.reset(kin.geometry().neutral_pose);
    std::mt19937_64 rng(42);
    Pose from = kin.geometry().neutral_pose;
    while (moves.size() < 200) {
      const Pose to = test::random_feasible_pose(rng, kin);
      const auto c = planner.validate_move({to, 0.0, moves.size()}, from);
      if (c.ok()) moves.push_back(c.value), from = to;
    }
  }
  // One cycle on planner p (the scenario's own, or a copy for a replay) after row `o`: a new target
  // when the last one finished, and a retarget every 700 cycles.
  void cycle_on(Planner& p, PlannerOutput& o, std::uint64_t k, std::size_t& n) const {
    if (o.status == Status::kFinished || o.status == Status::kIdle || k % 700 == 350) {
      p.submit(moves[n++ % moves.size()]);
    }
    p.step(o);
  }
};

// A stream: a sum of sines in every axis (at amplitude 1: about 1.5x the leg velocity limit at its
// fastest), one sample every `every` cycles, validated up front (the command thread's work). In follow
// mode every sample is a new blend target; in path mode each sample extends the spline and moves the
// known end, so the planner rebuilds the braking profile over the path ahead (up to
// BrakingProfile::kMaxNodes nodes) on the loop thread.
struct StreamScenario {
  Planner planner;
  std::vector<PreparedSample> samples;
  int every;
  std::size_t next = 0;
  PlannerOutput out;

  StreamScenario(int every_cycles, StreamMode mode, double amplitude,
                 const Kinematics& kin = test::planner_rig().kinematics,
                 const PlannerConfig& config = test::planner_rig().planner_config)
      : planner(kin, &test::planner_rig().map, test::planner_rig().regulation, config), every(every_cycles) {
    const Pose home = kin.geometry().neutral_pose;
    planner.reset(home);
    const double dt = every * planner.config().ts;
    for (int i = 0; i < 20000; ++i) {
      const double t = i * dt;
      Pose x = home;
      x[0] += amplitude * (0.06 * std::sin(2.1 * t) + 0.02 * std::sin(5.3 * t));
      x[1] += amplitude * 0.05 * std::sin(1.7 * t + 1);
      x[2] += amplitude * (0.06 * std::sin(2.9 * t + 2) + 0.02 * std::sin(7.3 * t));
      x[3] += amplitude * 0.05 * std::sin(2.3 * t);
      x[5] += amplitude * 0.06 * std::sin(1.3 * t);
      samples.push_back(planner.validate_sample({t, x}, mode).value);
    }
  }
  void cycle_on(Planner& p, PlannerOutput& o, std::uint64_t k, std::size_t& n) const {
    if (k % static_cast<std::uint64_t>(every) == 0) p.push_sample(samples[n++ % samples.size()]);
    p.step(o);
  }
};

void BM_PlannerStep(benchmark::State& state) {
  Scenario sc;
  std::uint64_t k = 0;
  for (auto _ : state) {
    sc.cycle_on(sc.planner, sc.out, k++, sc.next);
    benchmark::DoNotOptimize(sc.out.lengths);
  }
}
BENCHMARK(BM_PlannerStep);

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// 10^5 cycles, each timed (wall and thread CPU, the raw figures), and each also replayed kReplays
// times on a copy of the planner taken just before it: the median of the replays' thread CPU is the
// cycle's own cost, without the rare interrupt or stolen time that lands on one run of it (on this
// shared virtual machine such events reach a few hundred microseconds; BM_FixedWorkDistribution shows
// them on a fixed piece of work). The replays' copies are not timed; the replay runs with warm caches.
template <class S>
void step_distribution(benchmark::State& state, S& sc) {
  constexpr int kSteps = 100000;
  constexpr int kReplays = 5;
  std::vector<double> us(kSteps), cpu(kSteps), own(kSteps), floor(kSteps), run(kSteps);
  double worst_own = 0;
  int worst_k = 0;
  Status worst_status = Status::kIdle;
  bool worst_flags = false;
  // The cycle with the largest thread CPU as run: its index, own cost and wall time (a thread-CPU
  // figure above the wall time is the clock's, not work done), and how many cycles show that by more
  // than 10 us.
  double worst_cpu = 0, worst_cpu_own = 0, worst_cpu_wall = 0;
  int worst_cpu_k = 0, cpu_above_wall = 0;
  Planner scratch = sc.planner;
  PlannerOutput scratch_out;
  for (auto _ : state) {
    for (int k = 0; k < kSteps; ++k) {
      const auto kk = static_cast<std::uint64_t>(k);
      std::array<double, kReplays> replay{};
      for (double& r : replay) {
        scratch = sc.planner;
        scratch_out = sc.out;
        std::size_t n = sc.next;
        const double r0 = thread_cpu_us();
        sc.cycle_on(scratch, scratch_out, kk, n);
        r = thread_cpu_us() - r0;
      }
      std::sort(replay.begin(), replay.end());
      own[k] = replay[kReplays / 2];
      floor[k] = replay[0];
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      sc.cycle_on(sc.planner, sc.out, kk, sc.next);
      const auto t1 = std::chrono::steady_clock::now();
      cpu[k] = thread_cpu_us() - c0;
      if (own[k] > worst_own)
        worst_own = own[k], worst_k = k, worst_status = sc.out.status, worst_flags = sc.out.infeasible;
      us[k] = std::chrono::duration<double, std::micro>(t1 - t0).count();
      run[k] = std::min(us[k], cpu[k]);
      if (cpu[k] > us[k] + 10.0) ++cpu_above_wall;  // (the thread-CPU clock's own read costs about 1 us)
      if (cpu[k] > worst_cpu) worst_cpu = cpu[k], worst_cpu_k = k, worst_cpu_own = own[k], worst_cpu_wall = us[k];
    }
    benchmark::DoNotOptimize(sc.out.lengths);
  }
  // Wall time includes preemption on a shared machine; thread CPU time excludes it but not interrupts
  // or stolen time; the replays' median shows the step's own worst case.
  // p50, p99.9 and max of one column as counters <prefix>p50_us, <prefix>p999_us, <prefix>max_us
  auto percentiles = [&](std::vector<double>& v, const std::string& prefix) {
    std::sort(v.begin(), v.end());
    state.counters[prefix + "p50_us"] = v[kSteps / 2];
    state.counters[prefix + "p999_us"] = v[kSteps * 999 / 1000];
    state.counters[prefix + "max_us"] = v.back();
  };
  percentiles(us, "");
  percentiles(cpu, "cpu_");
  percentiles(own, "own_");
  percentiles(run, "run_");
  percentiles(floor, "min_");
  state.counters["own_p999_to_p50"] = own[kSteps * 999 / 1000] / own[kSteps / 2];
  state.counters["infeasible"] = static_cast<double>(sc.planner.counters().infeasible_cycles);
  state.counters["worst_k"] = worst_k;
  state.counters["cpu_max_k"] = worst_cpu_k;
  state.counters["cpu_max_own_us"] = worst_cpu_own;
  state.counters["cpu_max_wall_us"] = worst_cpu_wall;
  state.counters["cpu_above_wall"] = cpu_above_wall;
  state.counters["worst_status"] = static_cast<double>(worst_status);
  state.counters["worst_infeasible"] = worst_flags ? 1 : 0;
  state.counters["adopted"] = static_cast<double>(sc.planner.counters().moves);
  state.counters["adoption_waits"] = static_cast<double>(sc.planner.counters().adoption_waits);
  state.counters["rejected_samples"] = static_cast<double>(sc.planner.counters().rejected_samples);
}

// The machine's own noise under the same timing: a fixed piece of work (twelve evaluations of the
// legs' path derivatives, about the cost of a planner step without adoption) timed like a step. Its
// p99.9 and max are what interrupts, preemption and (on a virtual machine) stolen time add to any cycle;
// a planner cycle's figures cannot be read finer than these.
struct FixedWorkScenario {
  const Kinematics& kin = test::planner_rig().kinematics;
  Planner planner{test::planner_rig().kinematics, &test::planner_rig().map, test::planner_rig().regulation,
                  test::planner_rig().planner_config};  // unused: step_distribution reads its counters
  std::size_t next = 0;
  PlannerOutput out;
  void cycle_on(Planner&, PlannerOutput& o, std::uint64_t k, std::size_t&) const {
    const Vec6 d1 = Vec6::Constant(0.1), d2 = Vec6::Constant(0.01);
    Pose pose = kin.geometry().neutral_pose;
    LegVector T, dT, ddT;
    o.lengths.setZero();
    for (int i = 0; i < 12; ++i) {
      pose[0] = 1e-6 * static_cast<double>((k + static_cast<std::uint64_t>(i)) % 1000);
      kin.path_derivatives(pose, d1, d2, T, dT, ddT);
      o.lengths += T + dT + ddT;
    }
  }
};

void BM_PlannerStepDistribution(benchmark::State& state) {
  Scenario sc;
  step_distribution(state, sc);
}
BENCHMARK(BM_PlannerStepDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

// The same moves and retargets with the leg jerk limit (third-order filter, retargets stop first).
void BM_JerkLimitedStepDistribution(benchmark::State& state) {
  Scenario sc(jerk_rig().kinematics, jerk_rig().config);
  step_distribution(state, sc);
}
BENCHMARK(BM_JerkLimitedStepDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

// The same with the jerk-continuous blends: every retarget adopts a quintic blend (the candidates' jerk
// checks and caps, T''' at every profile node) instead of stopping first.
void BM_JerkBlendsStepDistribution(benchmark::State& state) {
  Scenario sc(jerk_rig().kinematics, jerk_blend_config());
  step_distribution(state, sc);
}
BENCHMARK(BM_JerkBlendsStepDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_FollowStream100HzDistribution(benchmark::State& state) {
  StreamScenario sc(5, StreamMode::kFollow, 1.0);
  step_distribution(state, sc);
}
BENCHMARK(BM_FollowStream100HzDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_FollowStream500HzDistribution(benchmark::State& state) {
  StreamScenario sc(1, StreamMode::kFollow, 1.0);
  step_distribution(state, sc);
}
BENCHMARK(BM_FollowStream500HzDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

// The 100 Hz follow stream on the jerk-limited rig with the blends (every sample a quintic blend target).
void BM_JerkFollowStream100HzDistribution(benchmark::State& state) {
  StreamScenario sc(5, StreamMode::kFollow, 1.0, jerk_rig().kinematics, jerk_blend_config());
  step_distribution(state, sc);
}
BENCHMARK(BM_JerkFollowStream100HzDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

// A path-mode stream at 100 Hz within the limits (0.5x the follow streams' amplitude): 10^5 cycles use
// 2 * 10^4 samples, each moving the known end of the path.
void BM_PathStream100HzDistribution(benchmark::State& state) {
  StreamScenario sc(5, StreamMode::kPath, 0.5);
  step_distribution(state, sc);
}
BENCHMARK(BM_PathStream100HzDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

// A path-mode stream on the jerk-limited rig (PlannerConfig::jerk_path_streams), at 0.25x the follow
// streams' amplitude: at 0.5x the samples ask a pose jerk of up to 4.6 m/s^3, more than the rig's
// 5 m/s^3 leaves at playback speed, playback falls more than stream_max_lag behind and most samples
// are refused (kTooFarBehind).
void BM_JerkPathStream100HzDistribution(benchmark::State& state) {
  static const PlannerConfig config = [] {
    PlannerConfig c = jerk_blend_config();
    c.jerk_path_streams = true;
    return c;
  }();
  StreamScenario sc(5, StreamMode::kPath, 0.25, jerk_rig().kinematics, config);
  step_distribution(state, sc);
}
BENCHMARK(BM_JerkPathStream100HzDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_FixedWorkDistribution(benchmark::State& state) {
  FixedWorkScenario sc;
  step_distribution(state, sc);
}
BENCHMARK(BM_FixedWorkDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stewart::planner

BENCHMARK_MAIN();
