// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The paper's rig with its workspace map and regulation, built once per test binary, and a planner
// move helper used by the planner tests. The commanded motion is judged by planner/motion_checker.hpp.

#include <functional>

#include "kinematics/paper_rig.hpp"
#include "stewart/planner/planner.hpp"
#include "stewart/rig/rig_model.hpp"

namespace stewart::test {

/// The paper rig's models, built on first use (about a second for the map, or loaded from the cache).
const RigModel& planner_rig();

/// The paper rig's kinematics with a leg jerk limit [m/s^3], and its planner configuration with
/// PlannerConfig::jerk_limited_moves set. A jerk-limited planner (keep the rig alive and in place: the
/// planner keeps a pointer to its kinematics):
///   const JerkLimitedRig j = jerk_limited_rig(5.0);
///   planner::Planner p(j.kinematics, &planner_rig().map, planner_rig().regulation, j.config);
struct JerkLimitedRig {
  Kinematics kinematics;
  planner::PlannerConfig config;
};
JerkLimitedRig jerk_limited_rig(double jerk);

/// A validated move from the planner's current pose (fails the test when validation fails).
planner::PreparedMove prepared_move(const planner::Planner& p, const Pose& from, const Pose& target,
                                    double duration = 0.0);

}  // namespace stewart::test
