// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// plan_move: plans one move offline with the stewartd planner from the installed CMake package
// `stewart` and prints when it arrives and how close the legs came to their limits.
//   plan_move RIG_FILE [x y z roll pitch yaw]   (target in m and degrees; default: 5 cm in x and
//                                                3 deg of yaw from the rig's neutral pose)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "stewart/planner/planner.hpp"
#include "stewart/rig/rig_model.hpp"

namespace {
int fail(int status, const std::string& message) {
  std::fprintf(stderr, "plan_move: %s\n", message.c_str());
  return status;
}
}  // namespace

int main(int argc, char** argv) try {
  using namespace stewart;
  if (argc != 2 && argc != 8) return fail(2, "usage: plan_move RIG_FILE [x y z roll pitch yaw]");
  const RigModel rig = RigModel::load_file(argv[1]);  // kinematics, workspace map, regulation, limits
  planner::Planner planner(rig.kinematics, &rig.map, rig.regulation, rig.planner_config);

  const Pose start = rig.rig.geometry.neutral_pose;
  if (!planner.reset(start)) return fail(1, "the neutral pose is outside the stroke");
  constexpr double kDeg = std::numbers::pi / 180;
  Pose target = start + (Pose() << 0.05, 0, 0, 0, 0, 3 * kDeg).finished();
  for (int i = 0; argc == 8 && i < 6; ++i) target[i] = std::atof(argv[2 + i]) * (i < 3 ? 1 : kDeg);
  // Validation belongs off the RT thread (it may allocate); submit() and step() are RT-safe.
  const auto move = planner.validate_move({target, /*duration=*/0.0, /*id=*/1}, start);
  if (!move.ok()) return fail(1, "move rejected: " + move.reason);
  planner.submit(move.value);

  planner::PlannerOutput out;
  double worst_velocity = 0, worst_acceleration = 0;
  while (planner.step(out) != planner::Status::kFinished) {
    if (planner::is_error(out.status) || out.time > 60) return fail(1, planner::to_string(out.status));
    worst_velocity = std::max(worst_velocity, out.velocity_ratio);
    worst_acceleration = std::max(worst_acceleration, out.acceleration_ratio);
  }
  std::printf(
      "reached in %.3f s (%llu cycles), max leg velocity %.1f %%, acceleration %.1f %% of the limits, "
      "position error %.1e m\n",
      out.time, static_cast<unsigned long long>(out.counters.cycles), 100 * worst_velocity,
      100 * worst_acceleration, (out.pose - target).head<3>().norm());
  return 0;
} catch (const std::exception& e) {
  return fail(2, e.what());
}
