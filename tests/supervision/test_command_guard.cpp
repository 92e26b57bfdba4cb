// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The HAL's last line: commands outside the stroke minus the margin, non-finite commands and steps
// above the velocity limit are reported with the leg and the figures and never become the last good
// command; legs whose drive does not follow are not judged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hal/command_guard.hpp"

using namespace stewart;
using namespace stewart::hal;

namespace {

SupervisionConfig config() {
  SupervisionConfig c;
  c.limits.stroke_min = 1.4;
  c.limits.stroke_max = 2.0;
  c.limits.velocity = 0.2;
  c.stroke_margin = 0.001;
  c.velocity_tolerance = 1.2;
  return c;
}

std::array<bool, kLegs> all_following() {
  std::array<bool, kLegs> f{};
  f.fill(true);
  return f;
}

}  // namespace

TEST(CommandGuard, PassesCommandsInsideTheStrokeAndUnderTheStep) {
  CommandGuard guard(config(), 0.002);
  std::size_t leg = 99;
  LegVector c = LegVector::Constant(1.7);
  EXPECT_FALSE(guard.check(c, all_following(), leg));
  c[3] += 0.2 * 1.2 * 0.002 * 0.99;  // just under the largest step
  EXPECT_FALSE(guard.check(c, all_following(), leg));
  EXPECT_EQ(guard.last_good(), c);
  EXPECT_EQ(leg, 99u);
}

TEST(CommandGuard, RefusesACommandOutsideTheStrokeMinusTheMargin) {
  CommandGuard guard(config(), 0.002);
  std::size_t leg = 99;
  LegVector c = LegVector::Constant(1.9995);
  EXPECT_FALSE(guard.check(LegVector::Constant(1.9985), all_following(), leg));
  const LegVector good = guard.last_good();
  c[4] = 1.9995;  // inside the stroke, outside the margin
  const LegAlarm a = guard.check(c, all_following(), leg);
  EXPECT_EQ(a.fault, LegFault::kCommandOutsideStroke);
  EXPECT_EQ(leg, 0u);  // the first leg that fails (all are at 1.9995)
  EXPECT_DOUBLE_EQ(a.value, 1.9995);
  EXPECT_DOUBLE_EQ(a.limit, 1.999);
  EXPECT_EQ(guard.last_good(), good);  // never adopted

  LegVector low = LegVector::Constant(1.7);
  CommandGuard g2(config(), 0.002);
  low[2] = 1.4005;
  const LegAlarm b = g2.check(low, all_following(), leg);
  EXPECT_EQ(b.fault, LegFault::kCommandOutsideStroke);
  EXPECT_EQ(leg, 2u);
  EXPECT_DOUBLE_EQ(b.limit, 1.401);
}

TEST(CommandGuard, RefusesANonFiniteCommand) {
  CommandGuard guard(config(), 0.002);
  std::size_t leg = 99;
  LegVector c = LegVector::Constant(1.7);
  c[5] = std::numeric_limits<double>::quiet_NaN();
  const LegAlarm a = guard.check(c, all_following(), leg);
  EXPECT_EQ(a.fault, LegFault::kCommandOutsideStroke);
  EXPECT_EQ(leg, 5u);
}

TEST(CommandGuard, RefusesAStepAboveTheVelocityLimit) {
  CommandGuard guard(config(), 0.002);
  std::size_t leg = 99;
  LegVector c = LegVector::Constant(1.7);
  ASSERT_FALSE(guard.check(c, all_following(), leg));
  c[1] += 0.001;  // 0.5 m/s in one 2 ms cycle
  const LegAlarm a = guard.check(c, all_following(), leg);
  EXPECT_EQ(a.fault, LegFault::kCommandStep);
  EXPECT_EQ(leg, 1u);
  EXPECT_NEAR(a.value, 0.5, 1e-9);
  EXPECT_NEAR(a.limit, 0.24, 1e-12);
  EXPECT_EQ(guard.last_good(), LegVector::Constant(1.7));
}

TEST(CommandGuard, LegsThatDoNotFollowAreNotJudgedAndTheirFirstFollowingStepIsFree) {
  CommandGuard guard(config(), 0.002);
  std::size_t leg = 99;
  std::array<bool, kLegs> following{};
  LegVector c = LegVector::Constant(1.0);  // a disabled rig parked below the stroke: not commanded
  EXPECT_FALSE(guard.check(c, following, leg));
  following.fill(true);
  c = LegVector::Constant(1.7);
  EXPECT_FALSE(guard.check(c, following, leg));  // no previous following command to step from
  c[0] += 0.01;
  EXPECT_EQ(guard.check(c, following, leg).fault, LegFault::kCommandStep);
}

TEST(CommandGuard, NoStrokeConfiguredChecksOnlyTheStep) {
  SupervisionConfig c = config();
  c.limits = LegLimits{};
  CommandGuard guard(c, 0.002);
  std::size_t leg = 99;
  EXPECT_FALSE(guard.check(LegVector::Constant(5.0), all_following(), leg));
  EXPECT_FALSE(guard.check(LegVector::Constant(6.0), all_following(), leg));  // velocity 0: unchecked
}
