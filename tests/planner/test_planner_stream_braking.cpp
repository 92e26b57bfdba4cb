// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Second-order path-mode streams brake onto the known end of their path within the acceleration limit,
// judged by test::MotionChecker on the commanded lengths, with the known-path rule on
// (judge_braking_on_known_path: no flagged row above the limit on a path known since the speed last
// rose).
#include <gtest/gtest.h>

#include <string>

#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"

namespace stewart::planner {
namespace {

// A path-mode stream begun on a planner that has just finished a move: the move's braking profile
// ended at s = 1, and so does the stream's first segment while only two samples have arrived. The
// stream's profile must still be built for it (a stale end once made the planner skip that build and
// run the first segment with no braking curve: its end came at 75 times the acceleration limit here,
// 13-47 times in the property run at seed 20261223).
TEST(PlannerStreamBraking, AStreamAfterAMoveBrakesOntoItsFirstSegment) {
  const auto& rig = test::planner_rig();
  const Pose home = rig.kinematics.geometry().neutral_pose;
  Planner p(rig.kinematics, &rig.map, rig.regulation, rig.planner_config);
  ASSERT_TRUE(p.reset(home));
  Pose target = home;
  target[2] += 0.02;
  p.submit(test::prepared_move(p, home, target));
  test::MotionChecker check(p);
  check.judge_braking_on_known_path(true);
  PlannerOutput out;
  for (int k = 0; k < 5000 && out.status != Status::kFinished; ++k) {
    p.step(out);
    ASSERT_EQ(check.add(out), "") << "move row " << k;
  }
  ASSERT_EQ(out.status, Status::kFinished);
  // Two samples 4 cm apart, 0.1 s apart (0.4 m/s asked: faster than the legs can stop on the segment).
  for (int i = 1; i <= 2; ++i) {
    Pose x = target;
    x[0] += 0.04 * i;
    const auto sample = p.validate_sample({0.1 * i, x}, StreamMode::kPath);
    ASSERT_TRUE(sample.ok()) << sample.reason;
    ASSERT_EQ(p.push_sample(sample.value), SampleResult::kAccepted);
  }
  int rows = 0;
  for (; rows < 5000 && (rows < 10 || out.status == Status::kStreaming); ++rows) {
    p.step(out);
    ASSERT_EQ(check.add(out), "") << "stream row " << rows;
  }
  EXPECT_EQ(out.status, Status::kStreamWaiting) << "the stream waits at the end of its known path";
  EXPECT_GT(out.s, 0.99) << "it got there";
  EXPECT_EQ(check.stats().flagged_over, 0u);
}

}  // namespace
}  // namespace stewart::planner
