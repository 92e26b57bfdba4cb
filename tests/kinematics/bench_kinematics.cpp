// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Google Benchmark of the per-cycle kinematic work for six legs on the paper's rig:
//   BM_CycleKinematics: IK + T' + T'' (path_derivatives) + twist Jacobian + kappa  (target < 2 us)
//   BM_ForwardKinematics: Newton FK from the previous cycle's pose                 (target < 10 us)
// plus the pieces on their own. Run: build/tests/kinematics/bench_kinematics
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/condition_number.hpp"
#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace {

using namespace stewart;

const Kinematics& kin() {
  static const Kinematics k(
      load_rig_config_file(std::string(STEWART_SOURCE_DIR) + "/config/rigs/paper-rig.yaml").geometry);
  return k;
}

struct Sample {
  Pose P, previous;
  Vec6 dP, ddP;
  LegVector lengths;
};

// 1024 random feasible path points, so that the branch predictor does not learn one pose.
const std::vector<Sample>& samples() {
  static const std::vector<Sample> s = [] {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Sample> out;
    while (out.size() < 1024) {
      Sample x;
      x.P = kin().geometry().neutral_pose;
      for (int k = 0; k < 3; ++k) x.P[k] += 0.3 * u(rng);
      for (int k = 3; k < 6; ++k) x.P[k] += 0.15 * u(rng);
      if (!kin().feasible(x.P)) continue;
      for (int k = 0; k < 6; ++k) {
        x.dP[k] = 0.5 * u(rng);
        x.ddP[k] = 0.5 * u(rng);
      }
      x.previous = x.P - 0.002 * 0.2 * x.dP;  // 2 ms earlier
      kin().inverse(x.P, x.lengths);
      out.push_back(x);
    }
    return out;
  }();
  return s;
}

void BM_CycleKinematics(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  LegVector T, dT, ddT;
  Mat6 J;
  for (auto _ : state) {
    const Sample& x = s[i++ & 1023];
    kin().path_derivatives(x.P, x.dP, x.ddP, T, dT, ddT);
    kin().twist_jacobian(x.P, J);
    double kappa = condition_number(J);
    benchmark::DoNotOptimize(T);
    benchmark::DoNotOptimize(dT);
    benchmark::DoNotOptimize(ddT);
    benchmark::DoNotOptimize(kappa);
  }
}
BENCHMARK(BM_CycleKinematics);

void BM_InverseKinematics(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  LegVector l;
  for (auto _ : state) {
    kin().inverse(s[i++ & 1023].P, l);
    benchmark::DoNotOptimize(l);
  }
}
BENCHMARK(BM_InverseKinematics);

void BM_PathDerivatives(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  LegVector T, dT, ddT;
  for (auto _ : state) {
    const Sample& x = s[i++ & 1023];
    kin().path_derivatives(x.P, x.dP, x.ddP, T, dT, ddT);
    benchmark::DoNotOptimize(ddT);
  }
}
BENCHMARK(BM_PathDerivatives);

void BM_ConditionNumber(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  Mat6 J;
  for (auto _ : state) {
    kin().twist_jacobian(s[i++ & 1023].P, J);
    double kappa = condition_number(J);
    benchmark::DoNotOptimize(kappa);
  }
}
BENCHMARK(BM_ConditionNumber);

void BM_ForwardKinematics(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  ForwardKinematics fk(kin());
  Pose out;
  for (auto _ : state) {
    const Sample& x = s[i++ & 1023];
    FkStatus st = fk.solve(x.lengths, x.previous, out);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_ForwardKinematicsFromNeutral(benchmark::State& state) {
  const auto& s = samples();
  std::size_t i = 0;
  ForwardKinematics fk(kin());
  Pose out;
  for (auto _ : state) {
    FkStatus st = fk.solve(s[i++ & 1023].lengths, kin().geometry().neutral_pose, out);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ForwardKinematicsFromNeutral);

void BM_WorkspaceClassify(benchmark::State& state) {
  static const WorkspaceMap map = WorkspaceMap::build(
      kin(), load_rig_config_file(std::string(STEWART_SOURCE_DIR) + "/config/rigs/paper-rig.yaml").workspace);
  const auto& s = samples();
  std::size_t i = 0;
  for (auto _ : state) {
    WorkspaceLevel level = map.classify(s[i++ & 1023].P.head<3>());
    benchmark::DoNotOptimize(level);
  }
}
BENCHMARK(BM_WorkspaceClassify);

// Building the paper rig's workspace map, as the daemon does at start-up (wall time: the build uses
// every core).
void BM_WorkspaceMapBuild(benchmark::State& state) {
  const WorkspaceConfig config =
      load_rig_config_file(std::string(STEWART_SOURCE_DIR) + "/config/rigs/paper-rig.yaml").workspace;
  for (auto _ : state) {
    WorkspaceMap map = WorkspaceMap::build(kin(), config);
    benchmark::DoNotOptimize(map);
  }
}
BENCHMARK(BM_WorkspaceMapBuild)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
