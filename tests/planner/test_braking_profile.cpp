// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The braking profile's backward pass, judged against its own definition at every node: braking from
// the node's speed reaches the next node's speed at margin * (the smaller deceleration of the two speed
// ends), and no speed 1e-6 faster would (unless the node sits at its speed cap). Random straight and curved (Hermite) paths on the paper rig, evenly spaced nodes; and a stream
// profile extended sample by sample equals the one built from scratch at every sample; min_limit against
// limit over its window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "planner/planner_fixture.hpp"
#include "stewart/planner/bounds.hpp"
#include "stewart/planner/braking_profile.hpp"

namespace stewart::planner {
namespace {

struct Node {
  LegVector dT, ddT;
};

Node node_at(const LocalPath& path, const Kinematics& kin, double s) {
  PathPoint p;
  path.eval(s, p);
  Node n;
  LegVector T;
  kin.path_derivatives(p.pose, p.d1, p.d2, T, n.dT, n.ddT);
  return n;
}

// Deceleration available at speed v on a node [1/s^2] (the planner's own bounds, not re-derived).
double deceleration(const Node& n, const LegLimits& lim, double v) {
  return std::max(0.0, -compute_bounds(n.dT, n.ddT, v, lim.velocity, lim.acceleration).a_minus);
}

// Braking from v at a node over h reaches v_next at margin times the smaller end deceleration.
bool reaches(const Node& n, const LegLimits& lim, double v, double v_next, double margin, double h) {
  const double d = std::min(deceleration(n, lim, v), deceleration(n, lim, v_next));
  return v * v <= v_next * v_next + 2.0 * margin * d * h;
}

// A closed stream spline of 24 samples from `home` whose samples step log-uniformly from 10 um to 10 mm
// in all six coordinates (angles twice that in rad), within 5 cm / 0.1 rad of home: |T'| and a- change
// several-fold within one node spacing. false when a sample was refused.
bool random_step_stream(std::mt19937_64& rng, const Pose& home, LocalPath& path) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Pose x = home;
  path.set_stream(home, x, 0.0);
  for (int k = 1; k <= 24; ++k) {
    const double size = 1e-5 * std::pow(1e3, u01(rng));  // [m]
    for (int i = 0; i < 6; ++i) {
      const double step = size * (2.0 * u01(rng) - 1.0) * (i < 3 ? 1.0 : 2.0);  // [m], [rad]
      x[i] = std::clamp(x[i] + step, home[i] - (i < 3 ? 0.05 : 0.1), home[i] + (i < 3 ? 0.05 : 0.1));
    }
    if (!path.append(x, 0.1 * k)) return false;
  }
  path.close_stream();
  return true;
}

TEST(BrakingProfile, EveryNodeIsTheFastestSpeedThatStillStopsAtTheEnd) {
  const Kinematics& kin = test::planner_rig().kinematics;
  const LegLimits& lim = kin.limits();
  std::mt19937_64 rng(20261223);
  std::normal_distribution<double> tangent(0.0, 0.3);
  constexpr double kMargin = 0.9;
  constexpr int kNodes = 65;
  int capped = 0, bounded = 0;
  for (int c = 0; c < 200; ++c) {
    const Pose from = test::random_feasible_pose(rng, kin), to = test::random_feasible_pose(rng, kin);
    LocalPath path;
    if (c % 2 == 0) {
      path.set_line(from, to);
    } else {
      Vec6 m0, m1;
      for (int i = 0; i < 6; ++i) m0[i] = tangent(rng), m1[i] = tangent(rng);
      path.set_hermite(from, m0, to, m1);
    }
    BrakingProfile profile;
    profile.build(path, kin, 0.0, 1.0, kMargin, kNodes);
    EXPECT_EQ(profile.limit(1.0), 0.0);
    EXPECT_EQ(profile.limit(-1e-9), kNoVelocityBound);
    const double h = 1.0 / (kNodes - 1);
    for (int i = kNodes - 2; i >= 0; --i) {
      const double s = i * h;
      const Node n = node_at(path, kin, s), next = node_at(path, kin, (i + 1) * h);
      const double v = profile.limit(s), v_next = i + 2 == kNodes ? 0.0 : profile.limit((i + 1) * h);
      const double cap =
          std::min(planned_speed_bound(compute_bounds(n.dT, n.ddT, v_next, lim.velocity, lim.acceleration)),
                   planned_speed_bound(compute_bounds(next.dT, next.ddT, 0.0, lim.velocity, lim.acceleration)));
      ASSERT_LE(v, cap * (1 + 1e-12)) << "case " << c << " node " << i;
      // Stops: braking from v reaches v_next (round-off allowance relative to v^2).
      ASSERT_TRUE(reaches(n, lim, v * (1 - 1e-9), v_next, kMargin, h) || v <= v_next)
          << "case " << c << " node " << i << ": v " << v << " cannot brake to " << v_next;
      // Fastest: a speed 1e-6 above it would not stop, unless the cap holds it down.
      if (v >= cap * (1 - 1e-12)) {
        ++capped;
      } else {
        ++bounded;
        EXPECT_FALSE(reaches(n, lim, v * (1 + 1e-6), v_next, kMargin, h))
            << "case " << c << " node " << i << ": v " << v << " is not the fastest stoppable speed";
      }
    }
  }
  // Both kinds of node occur, so both assertions were exercised.
  EXPECT_GT(capped, 100);
  EXPECT_GT(bounded, 100);
}

// A stream spline grown sample by sample (a random walk around the neutral pose, steps up to 6 mm, about one node each): the
// profile extended after each sample is the profile built from scratch over the same path, at 64
// points of it. (With s_a fixed the two place their nodes alike, so they must agree exactly.)
// Second order with a 2 ms step period (set_step_period). Also with the jerk caps of a jerk-limited
// path-mode stream (5 m/s^3, 0.6 m/s^2, share 0.7, nodes up to one control point apart): the speed caps
// (min_cap) of the extended profile equal a fresh build's.
TEST(BrakingProfile, AStreamProfileExtendedSampleBySampleEqualsAFreshBuild) {
  const Kinematics& kin = test::planner_rig().kinematics;
  const Pose home = kin.geometry().neutral_pose;
  constexpr double kMargin = 0.9, kLegStep = 0.003;
  for (const bool jerk : {false, true}) {
    const JerkCaps caps = jerk ? JerkCaps{5.0, 0.6, 0.7} : JerkCaps{};
    const double max_step = jerk ? 1.0 : BrakingProfile::kMaxAdaptiveStep;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> step(-0.006, 0.006);
    LocalPath path;
    Pose x = home;
    path.set_stream(home, x, 0.0);
    BrakingProfile extended, fresh;
    // (second order as the planner runs it: with the step period's look-back)
    if (!jerk) {
      extended.set_step_period(0.002);
      fresh.set_step_period(0.002);
    }
    int compared = 0;
    bool capped = false;  // some jerk cap below the second-order caps
    for (int k = 1; k <= 60; ++k) {
      for (int i = 0; i < 3; ++i) x[i] = std::clamp(x[i] + step(rng), home[i] - 0.1, home[i] + 0.1);
      ASSERT_TRUE(path.append(x, 0.1 * k));
      if (k == 50) path.close_stream();
      extended.extend_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep, caps, max_step);
      fresh.build_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep, caps, max_step);
      ASSERT_EQ(extended.s_b(), fresh.s_b()) << "sample " << k;
      // (the same nodes and caps without the jerk's: caps too high to bind; a second-order build places
      // its nodes and caps by the whole interval instead)
      BrakingProfile second_order;
      const JerkCaps none{0.5 * kNoVelocityBound, kNoVelocityBound, 1.0};
      if (jerk) second_order.build_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep, none, max_step);
      for (int j = 0; j <= 64; ++j) {
        const double s = path.s_end() * j / 64.0;
        ASSERT_EQ(extended.limit(s), fresh.limit(s)) << "jerk " << jerk << " sample " << k << " s " << s;
        ASSERT_EQ(extended.min_cap(s, s + 0.5), fresh.min_cap(s, s + 0.5))
            << "jerk " << jerk << " sample " << k << " s " << s;
        if (jerk) {
          ASSERT_LE(fresh.min_cap(s, s + 0.5), second_order.min_cap(s, s + 0.5));
          capped = capped || fresh.min_cap(s, s + 0.5) < second_order.min_cap(s, s + 0.5);
        }
        ++compared;
      }
      if (k == 50) break;
    }
    EXPECT_EQ(compared, 50 * 65);
    if (jerk) {
      EXPECT_TRUE(capped) << "the jerk caps lower the speed caps somewhere";
    }
  }
}

// A second-order stream profile's braking curve (v^2 linear between nodes) against the deceleration the
// path has where the curve is, at 16 points per 0.01 of s (the nodes are not visible from outside).
// Stream splines of random_step_stream (|T'| and a- change several-fold within one node spacing).
// Braking read at the start of each interval only (as moves do) asks more than the path has at 14 % of
// the braking points; the smallest deceleration of the interval's start, middle and end leaves 6.7e-5
// of them (a kink of a- where the binding leg changes can still dip between the three points by more
// than the margin).
TEST(BrakingProfile, AStreamProfileBrakesWithinThePathsDeceleration) {
  const Kinematics& kin = test::planner_rig().kinematics;
  const LegLimits& lim = kin.limits();
  const Pose home = kin.geometry().neutral_pose;
  constexpr double kMargin = 0.85, kLegStep = 0.003;
  std::mt19937_64 rng(20261224);
  long judged = 0, braking = 0, over = 0;
  for (int c = 0; c < 100; ++c) {
    LocalPath path;
    ASSERT_TRUE(random_step_stream(rng, home, path));
    BrakingProfile profile;
    profile.build_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep);
    const double ds = 0.01 / 16;
    for (double s = ds; s + ds < profile.s_b(); s += ds) {
      const double v = profile.limit(s);
      // the curve's deceleration at s: -d(v^2)/ds / 2, by a central difference
      const double lo = profile.limit(s - 1e-7), hi = profile.limit(s + 1e-7);
      const double d = (lo * lo - hi * hi) / 4e-7;
      ++judged;
      if (d <= 1e-6 * std::max(1.0, v * v)) continue;
      ++braking;
      if (d > deceleration(node_at(path, kin, s), lim, v) * (1 + 1e-6)) ++over;
    }
  }
  std::printf("%ld points, %ld braking, %ld asking more than the path has\n", judged, braking, over);
  EXPECT_GT(braking, judged / 10) << "the curve brakes on a good share of the points";
  EXPECT_LT(over, braking / 5000) << "braking onto the path ahead asks more than it has";
}

// With a step period (set_step_period), the braking curve of a second-order stream profile against the
// path's deceleration up to 1.5 periods of travel before each point (at 0, 0.5 and 1.5 periods, at the
// curve's speed there): a step that begins there brakes with that deceleration over its whole period,
// towards the curve read that far ahead. Stream splines of random_step_stream at a 2 ms period, 16
// points per 0.01 of s. Without the period the curve asks more than that at many points. With it the
// curve stays above rest short of the end of the path (a look-back read at the interval's fastest speed,
// not at the crossing, held it at rest behind a wall of V+).
TEST(BrakingProfile, WithAStepPeriodTheCurveBrakesWithinTheDecelerationBehindIt) {
  const Kinematics& kin = test::planner_rig().kinematics;
  const LegLimits& lim = kin.limits();
  const Pose home = kin.geometry().neutral_pose;
  constexpr double kMargin = 0.85, kLegStep = 0.003, kPeriod = 0.002;
  long over[2] = {0, 0}, braking = 0, at_rest = 0;
  for (int with_period = 0; with_period < 2; ++with_period) {
    std::mt19937_64 rng(20261226);
    for (int c = 0; c < 20; ++c) {
      LocalPath path;
      ASSERT_TRUE(random_step_stream(rng, home, path));
      BrakingProfile profile;
      profile.set_step_period(with_period ? kPeriod : 0.0);
      profile.build_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep);
      const double ds = 0.01 / 16;
      for (double s = ds; s + ds < profile.s_b(); s += ds) {
        const double v = profile.limit(s);
        if (with_period && !(v > 0)) ++at_rest;
        const double lo = profile.limit(s - 1e-7), hi = profile.limit(s + 1e-7);
        const double d = (lo * lo - hi * hi) / 4e-7;  // the curve's deceleration at s
        if (d <= 1e-6 * std::max(1.0, v * v)) continue;
        if (with_period) ++braking;
        for (const double periods : {0.0, 0.5, 1.5}) {
          const double behind = std::max(0.0, s - periods * v * kPeriod);
          if (d > deceleration(node_at(path, kin, behind), lim, v) * (1 + 1e-6)) {
            ++over[with_period];
            break;
          }
        }
      }
    }
  }
  std::printf("%ld braking points; asking more than the path has behind: %ld without the period, %ld with\n",
              braking, over[0], over[1]);
  EXPECT_GT(braking, 10000);
  EXPECT_GT(over[0], 10 * over[1]) << "the period's look-back lowers the curve where a- grows along s";
  EXPECT_LT(over[1], braking / 10000);
  EXPECT_EQ(at_rest, 0) << "the curve is at rest short of the end of the path";
}

// min_limit(a, b), the second-order filter's reading of the profile over the half period after s_k+1,
// against limit() at 4096 points per unit of s in windows of 0.1-2 (a fast stream moves s by up to 2 per
// period): never above limit() anywhere in the window (a reading at the window's far end alone, past a
// valley of the caps, would be; round-off 1e-12), and within 1 % of the smallest limit() seen (not
// needlessly low).
// Stream splines of random_step_stream, whose caps dip and rise again within fractions of a segment.
TEST(BrakingProfile, MinLimitIsTheSmallestLimitOverItsWindow) {
  const Kinematics& kin = test::planner_rig().kinematics;
  const Pose home = kin.geometry().neutral_pose;
  constexpr double kMargin = 0.85, kLegStep = 0.003;
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  long windows = 0, valleys = 0;  // valleys: windows whose smallest limit is below both ends'
  for (int c = 0; c < 50; ++c) {
    LocalPath path;
    ASSERT_TRUE(random_step_stream(rng, home, path));
    BrakingProfile profile;
    profile.build_adaptive(path, kin, 0.0, path.s_end(), kMargin, kLegStep);
    for (int w = 0; w < 40; ++w) {
      const double a = profile.s_b() * u01(rng), b = a + 0.1 * std::pow(20.0, u01(rng));
      const double least = profile.min_limit(a, b);
      const int points = static_cast<int>(std::ceil((b - a) * 4096));
      double seen = kNoVelocityBound;
      for (int k = 0; k <= points; ++k) {
        const double s = a + (b - a) * k / points;
        const double v = profile.limit(s);
        ASSERT_LE(least, v * (1 + 1e-12)) << "case " << c << " window [" << a << ", " << b << "] at s " << s;
        seen = std::min(seen, v);
      }
      EXPECT_GE(least, 0.99 * seen) << "case " << c << " window [" << a << ", " << b << "]";
      ++windows;
      if (seen < 0.99 * std::min(profile.limit(a), profile.limit(b))) ++valleys;
    }
  }
  std::printf("%ld windows, %ld with a valley inside\n", windows, valleys);
  EXPECT_GT(valleys, windows / 20) << "valleys inside the window occur, so the first assertion was exercised";
}

}  // namespace
}  // namespace stewart::planner
