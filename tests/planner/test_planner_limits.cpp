// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The limits hold whatever arrives: streams that ask more than the rig can give, stream starts and
// retarget chains, judged by test::MotionChecker on the commanded leg lengths (finite differences),
// never on the planner's own derivative columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"

namespace stewart::planner {
namespace {

using test::planner_rig;

Pose neutral() {
  return planner_rig().kinematics.geometry().neutral_pose;
}

Planner make_planner(StreamMode mode = StreamMode::kPath) {
  const auto& rig = planner_rig();
  PlannerConfig cfg = rig.planner_config;
  cfg.stream_mode = mode;
  return Planner(rig.kinematics, &rig.map, rig.regulation, cfg);
}

struct StreamRun {
  test::MotionStats stats;
  std::string first_violation;
  PlannerOutput last;
  std::uint64_t accepted = 0, refused = 0;
  Pose last_accepted = Pose::Zero();
  bool finished = false;
};

// Pushes each sample when planner time reaches its timestamp, closes the stream after the last one,
// and steps until the planner is at rest (finished) or max_rows. Every row is judged.
StreamRun run_stream(Planner& p, const std::vector<StreamSample>& samples, int max_rows) {
  StreamRun r;
  test::MotionChecker check(p);
  std::size_t next = 0;
  bool closed = false;
  for (int k = 0; k < max_rows; ++k) {
    const double now = k * p.config().ts;
    while (next < samples.size() && samples[next].time <= now + 1e-9) {
      const auto c = p.validate_sample(samples[next++]);
      if (c.ok() && p.push_sample(c.value) == SampleResult::kAccepted) {
        ++r.accepted;
        r.last_accepted = c.value.sample().pose;
      } else {
        ++r.refused;
      }
    }
    if (next == samples.size() && !closed) {
      p.end_stream();
      closed = true;
    }
    const Status st = p.step(r.last);
    EXPECT_FALSE(is_error(st)) << to_string(st);
    const std::string why = check.add(r.last);
    if (!why.empty() && r.first_violation.empty())
      r.first_violation = "row " + std::to_string(k) + ": " + why;
    if (closed && st == Status::kFinished) {
      // two more rows: the plan must hold still
      for (int j = 0; j < 2; ++j) {
        p.step(r.last);
        const std::string w = check.add(r.last);
        if (!w.empty() && r.first_violation.empty()) r.first_violation = "after finishing: " + w;
      }
      r.finished = true;
      const std::string rest = check.ended_at_rest();
      if (!rest.empty() && r.first_violation.empty()) r.first_violation = rest;
      break;
    }
  }
  r.stats = check.stats();
  return r;
}

// Heave and sway with direction reversals, at `rate` Hz for `seconds`, asking about `factor` times the
// leg velocity limit at its fastest (a heave of the paper's rig moves each leg at about 0.9 of the
// platform's vertical speed).
std::vector<StreamSample> reversing_stream(double rate, double seconds, double factor) {
  std::vector<StreamSample> s;
  const double v_leg = planner_rig().kinematics.limits().velocity;
  const double amp = 0.08;                        // [m]
  const double w = factor * v_leg / (0.9 * amp);  // peak vertical speed amp * w
  for (int i = 0; i <= static_cast<int>(seconds * rate); ++i) {
    const double t = i / rate;
    Pose x = neutral();
    x[2] += amp * std::sin(w * t) * std::min(1.0, t);  // reverses every pi / w seconds
    x[1] += 0.3 * amp * std::sin(0.37 * w * t);
    s.push_back({t, x});
  }
  return s;
}

// A cueing-like signal: a sum of incommensurate sines in every axis, up to about `factor` times the
// leg velocity limit.
std::vector<StreamSample> cueing_stream(double rate, double seconds, double factor) {
  std::vector<StreamSample> s;
  const double k = factor / 2.5;
  for (int i = 0; i <= static_cast<int>(seconds * rate); ++i) {
    const double t = i / rate;
    Pose x = neutral();
    x[0] += k * (0.05 * std::sin(2.1 * t) + 0.02 * std::sin(5.3 * t));
    x[1] += k * (0.04 * std::sin(1.7 * t + 1) + 0.015 * std::sin(6.1 * t));
    x[2] += k * (0.05 * std::sin(2.9 * t + 2) + 0.02 * std::sin(7.3 * t));
    x[3] += k * 0.04 * std::sin(2.3 * t);
    x[4] += k * 0.04 * std::sin(1.9 * t + 0.5);
    x[5] += k * 0.05 * std::sin(1.3 * t);
    s.push_back({t, x});
  }
  return s;
}

// Regression: a 100 Hz stream asking up to 4x the leg velocity limit with reversals drove the path speed
// negative (the filter's last clamp to [a-, a+] overrode sdot >= 0 when both bounds were negative), s
// stepped backwards, legs ran at 3.3x the velocity limit and the plan never finished.
TEST(PlannerLimits, OverLimitReversingStreamStaysWithinTheLimitsAndFinishes) {
  for (const StreamMode mode : {StreamMode::kPath, StreamMode::kFollow}) {
    Planner p = make_planner(mode);
    ASSERT_TRUE(p.reset(neutral()));
    const auto samples = reversing_stream(100.0, 10.0, 4.0);
    const StreamRun r = run_stream(p, samples, 60000);
    EXPECT_EQ(r.first_violation, "") << to_string(mode);
    EXPECT_TRUE(r.finished) << to_string(mode) << " ended " << to_string(r.last.status);
    EXPECT_LT((r.last.pose - r.last_accepted).cwiseAbs().maxCoeff(), 1e-9) << to_string(mode);
    EXPECT_GT(r.stats.worst_velocity_ratio, 0.9) << "the stream should drive the legs to their limit";
  }
}

// Regression: a 20 s cueing-like stream asking up to 2.5x the velocity limit filled the buffer (samples
// refused without a reason), ran above the acceleration limit on 1432 unflagged cycles (while the
// planner's own lddot said 0.6) and a closed stream ended 11 mm short of its last accepted sample.
TEST(PlannerLimits, OverLimitCueingStreamIsCommandedWithinTheLimits) {
  for (const StreamMode mode : {StreamMode::kPath, StreamMode::kFollow}) {
    Planner p = make_planner(mode);
    ASSERT_TRUE(p.reset(neutral()));
    const StreamRun r = run_stream(p, cueing_stream(100.0, 20.0, 2.5), 60000);
    EXPECT_EQ(r.first_violation, "") << to_string(mode);
    ASSERT_TRUE(r.finished) << to_string(mode);
    EXPECT_LT((r.last.pose - r.last_accepted).cwiseAbs().maxCoeff(), 1e-9)
        << to_string(mode) << ": a closed stream ends exactly on its last accepted sample";
    const PlannerCounters& k = p.counters();
    if (mode == StreamMode::kPath) {
      // Falling behind is said, with a reason, not hidden in a full buffer.
      EXPECT_EQ(k.refused_buffer_full, 0u);
      EXPECT_GT(k.refused_lag, 0u);
      EXPECT_EQ(r.refused, k.refused_lag + k.rejected_samples - k.refused_lag);
    } else {
      EXPECT_EQ(r.refused, 0u) << "follow mode refuses nothing";
      EXPECT_GT(k.retargets, 1000u) << "each new sample becomes the target while moving";
    }
  }
}

// Regression: at every stream start sddot jumped from the hold phase to a+, and the second difference
// of the commanded lengths was 1.03-1.05x the acceleration limit on 11-12 unflagged cycles.
TEST(PlannerLimits, StreamStartsStayWithinTheAccelerationLimit) {
  for (const StreamMode mode : {StreamMode::kPath, StreamMode::kFollow}) {
    for (const double factor : {0.5, 1.0, 3.0}) {
      Planner p = make_planner(mode);
      ASSERT_TRUE(p.reset(neutral()));
      std::vector<StreamSample> samples;
      for (int i = 0; i <= 100; ++i) {  // a ramp in heave from rest, then the stream closes
        Pose x = neutral();
        x[2] += factor * 0.2 * 0.01 * i;
        x[0] += factor * 0.05 * 0.01 * i;
        samples.push_back({0.01 * i, x});
      }
      const StreamRun r = run_stream(p, samples, 20000);
      EXPECT_EQ(r.first_violation, "") << to_string(mode) << " factor " << factor;
      EXPECT_TRUE(r.finished) << to_string(mode) << " factor " << factor;
      EXPECT_EQ(r.stats.flagged, 0u) << to_string(mode) << " factor " << factor;
    }
  }
}

// Regression: a chain of 40 random targets with a retarget every 0.7 s showed a cycle at 1.0125x the
// acceleration limit, unflagged, 28 ms after a retarget. Here 40 targets every 0.7 s and 40 every 4
// cycles.
TEST(PlannerLimits, RetargetChainsStayWithinTheLimits) {
  for (const int every : {350, 4}) {
    Planner p = make_planner();
    ASSERT_TRUE(p.reset(neutral()));
    test::MotionChecker check(p);
    std::mt19937_64 rng(9);
    std::string first;
    PlannerOutput out;
    p.step(out);
    check.add(out);
    int submitted = 0;
    for (int t = 0; t < 40; ++t) {
      for (int attempt = 0; attempt < 100; ++attempt) {
        const Pose target = test::random_pose(rng, neutral());
        const auto c = p.validate_move({target, 0.0, 1}, out.pose);
        if (!c.ok()) continue;
        p.submit(c.value);
        ++submitted;
        break;
      }
      for (int k = 0; k < every; ++k) {
        p.step(out);
        const std::string why = check.add(out);
        if (!why.empty() && first.empty())
          first = "target " + std::to_string(t) + " row " + std::to_string(k) + ": " + why;
      }
    }
    for (int k = 0; k < 20000 && out.status != Status::kFinished; ++k) {
      p.step(out);
      const std::string why = check.add(out);
      if (!why.empty() && first.empty()) first = "final approach row " + std::to_string(k) + ": " + why;
    }
    p.step(out);
    check.add(out);
    EXPECT_EQ(first, "") << "every " << every;
    EXPECT_EQ(check.ended_at_rest(), "") << "every " << every;
    EXPECT_EQ(out.status, Status::kFinished);
    EXPECT_GT(submitted, 30);
    EXPECT_GT(p.counters().retargets, 20u);
  }
}

// An adoption gives at most one blend candidate its full check (stroke, braking profile) per cycle;
// when that one fails, the current path runs on and the search resumes at the next cycle from that
// cycle's state. A cueing stream asking 10x the limits (samples beyond the stroke, clipped) at 100, 500
// and 1000 Hz makes some adoptions wait so (tens of cycles); every blend must
// still start exactly at the commanded state (a stale start would show as a jump in the commanded
// lengths), the limits hold by finite differences, and the stream ends on its last sample.
TEST(PlannerLimits, FollowAdoptionsThatWaitForTheBudgetStartAtTheCommandedState) {
  for (const double rate : {100.0, 500.0, 1000.0}) {
    Planner p = make_planner(StreamMode::kFollow);
    ASSERT_TRUE(p.reset(neutral()));
    const StreamRun r = run_stream(p, cueing_stream(rate, 8.0, 10.0), 60000);
    EXPECT_EQ(r.first_violation, "") << rate << " Hz";
    ASSERT_TRUE(r.finished) << rate << " Hz";
    EXPECT_LT((r.last.pose - r.last_accepted).cwiseAbs().maxCoeff(), 1e-9) << rate << " Hz";
    const PlannerCounters& k = p.counters();
    std::printf("follow %.0f Hz: %llu retargets, %llu cycles waited for the adoption budget\n", rate,
                static_cast<unsigned long long>(k.retargets), static_cast<unsigned long long>(k.adoption_waits));
    EXPECT_GT(k.adoption_waits, 0u) << "the stream should make some adoptions wait (else this tests nothing)";
    EXPECT_GT(k.retargets, static_cast<std::uint64_t>(std::min(rate, 500.0) * 8.0 / 2)) << rate << " Hz";
  }
}

// Follow mode sees no preview: the platform learns of a corner only as the samples turn it, and with
// the velocity it has then it cannot turn tighter than the radius v^2 / a (a: the leg acceleration
// limit, the least the platform's acceleration in an x-y translation can be, since a leg's length
// changes by at most the translation). A square of 8 cm side run at a constant speed (samples at 100
// and 500 Hz): the commanded pose leaves the square by no more than that radius at the platform's own
// highest speed (plus 1 mm), and never leaves the limits. That speed exceeds the samples' when the
// platform catches up after cutting a corner (0.27-0.34 m/s for samples at 0.2 m/s), and at 0.2 m/s
// the radius (about 0.12 m) exceeds the square: the platform circles outside it. Measured: 0.5 / 2.2 mm
// at 0.05 m/s (bound 9 / 11 mm), 4.3 / 8.9 mm at 0.1 m/s (41 / 44 mm), 65 / 60 mm at 0.2 m/s (118 / 121
// mm). With must_brake_for_target() disabled the platform runs 0.36-0.50 m out at up to 0.48 m/s, past
// the bound in five of the six cases.
TEST(PlannerLimits, FollowCornerOvershootIsBoundedByTheTightestTurn) {
  const auto& rig = planner_rig();
  const double side = 0.08;  // [m]
  const double a_limit = rig.kinematics.limits().acceleration;
  for (const double rate : {100.0, 500.0}) {
    for (const double speed : {0.05, 0.1, 0.2}) {  // [m/s]
      Planner p = make_planner(StreamMode::kFollow);
      ASSERT_TRUE(p.reset(neutral()));
      test::MotionChecker check(p);
      std::string first;
      PlannerOutput out;
      double overshoot = 0, vmax = 0;
      Eigen::Vector2d prev_xy = Eigen::Vector2d::Zero();
      int next = 0;
      const int samples = static_cast<int>(6.0 * rate);
      const std::array<double, 4> cx{0, side, side, 0}, cy{0, 0, side, side};
      for (int k = 0; k < 20000; ++k) {
        const double now = k * rig.planner_config.ts;
        for (; next <= samples && next / rate <= now + 1e-9; ++next) {
          const double d = std::fmod(speed * next / rate, 4 * side);  // along the perimeter [m]
          const auto i0 = static_cast<std::size_t>(d / side), i1 = (i0 + 1) % 4;
          const double f = (d - side * static_cast<double>(i0)) / side;
          Pose x = neutral();
          x[0] += cx[i0] + f * (cx[i1] - cx[i0]);
          x[1] += cy[i0] + f * (cy[i1] - cy[i0]);
          const auto c = p.validate_sample({next / rate, x}, StreamMode::kFollow);
          ASSERT_TRUE(c.ok()) << c.reason;
          ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
        }
        if (next > samples) p.end_stream();
        p.step(out);
        const std::string why = check.add(out);
        if (!why.empty() && first.empty()) first = "row " + std::to_string(k) + ": " + why;
        const double ex = out.pose[0] - neutral()[0], ey = out.pose[1] - neutral()[1];
        overshoot = std::max({overshoot, -ex, ex - side, -ey, ey - side});
        // (the commanded pose's x-y speed by finite differences)
        if (k > 0) vmax = std::max(vmax, (out.pose.head<2>() - prev_xy).norm() / rig.planner_config.ts);
        prev_xy = out.pose.head<2>();
        if (out.status == Status::kFinished) break;
      }
      const double radius = vmax * vmax / a_limit;
      std::printf("follow square at %.2f m/s, samples at %.0f Hz: overshoot %.4f m; platform up to %.3f m/s, "
                  "tightest turn radius %.4f m\n",
                  speed, rate, overshoot, vmax, radius);
      EXPECT_EQ(first, "") << speed << " m/s, " << rate << " Hz";
      EXPECT_EQ(out.status, Status::kFinished) << speed << " m/s, " << rate << " Hz";
      EXPECT_LE(overshoot, radius + 1e-3) << speed << " m/s, " << rate << " Hz";
    }
  }
}

// Follow mode heads for the newest sample as fast as the limits allow and never beyond it: a heave of
// +-3 cm sampled at 200 and 1000 Hz must keep the commanded pose within the envelope of the samples (a
// blend that lets the platform accelerate away from its target at every new sample winds up: it
// measured +25 cm of heave for +-3 cm asked).
// A follow sample whose straight line from the platform at rest dips below the stroke (a leg's length is
// convex along a translation: two feasible poses near the short end of the stroke can have a line between
// them that is not) is reached through the neutral pose, not dropped: the stream still ends on it.
TEST(PlannerLimits, FollowSampleBehindAStrokeDipIsReachedThroughTheNeutralPose) {
  const auto& rig = planner_rig();
  Planner probe = make_planner(StreamMode::kFollow);
  const double stroke_min = rig.kinematics.limits().stroke_min;
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> xy(-0.25, 0.25), dz(-0.4, 0.0), rot(-0.15, 0.15);
  auto random_pose = [&] {
    Pose q = neutral();
    q[0] += xy(rng);
    q[1] += xy(rng);
    q[2] += dz(rng);
    for (int i = 3; i < 6; ++i) q[i] += rot(rng);
    return q;
  };
  // The shortest leg along the straight line a -> b, at 129 points.
  auto shortest_leg_on_line = [&](const Pose& a, const Pose& b) {
    double shortest = 1e9;
    LegVector l;
    for (int k = 0; k <= 128; ++k) {
      rig.kinematics.inverse(a + (b - a) * (k / 128.0), l);
      shortest = std::min(shortest, l.minCoeff());
    }
    return shortest;
  };
  Pose a = neutral(), b = neutral();
  bool found = false;
  for (int tries = 0; tries < 200000 && !found; ++tries) {
    a = random_pose();
    b = random_pose();
    found = probe.check_pose(a).empty() && probe.check_pose(b).empty() &&
            shortest_leg_on_line(a, b) < stroke_min - 1e-3;
  }
  ASSERT_TRUE(found) << "no pair of feasible poses with a stroke dip between them";
  Planner p = make_planner(StreamMode::kFollow);
  ASSERT_TRUE(p.reset(a));
  const StreamRun r = run_stream(p, {StreamSample{0.0, b}}, 60000);
  EXPECT_EQ(r.first_violation, "");
  EXPECT_TRUE(r.finished) << to_string(r.last.status);
  EXPECT_EQ(r.accepted, 1u);
  EXPECT_EQ(p.counters().dropped_samples, 0u);
  EXPECT_LT((r.last.pose - b).cwiseAbs().maxCoeff(), 1e-9) << "ended " << (r.last.pose - b).cwiseAbs().maxCoeff()
                                                           << " away from the sample";
}

TEST(PlannerLimits, FollowHeaveStaysWithinTheSampleEnvelope) {
  const auto& rig = planner_rig();
  for (const double rate : {200.0, 1000.0}) {
    for (const double hz : {0.5, 1.0, 2.0}) {
      Planner p = make_planner(StreamMode::kFollow);
      ASSERT_TRUE(p.reset(neutral()));
      test::MotionChecker check(p);
      const double amp = 0.03;  // [m]
      const double z0 = neutral()[2];
      const double seconds = 4.0;
      std::string first;
      double z_min = z0, z_max = z0, worst_out = 0;
      PlannerOutput out;
      int next = 0;
      const int samples = static_cast<int>(seconds * rate);
      for (int k = 0; k < 20000; ++k) {
        const double now = k * rig.planner_config.ts;
        for (; next <= samples && next / rate <= now + 1e-9; ++next) {
          const double t = next / rate;
          Pose x = neutral();
          x[2] += amp * std::sin(2.0 * std::numbers::pi * hz * t);
          const auto c = p.validate_sample({t, x}, StreamMode::kFollow);
          ASSERT_TRUE(c.ok()) << c.reason;
          ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
          z_min = std::min(z_min, x[2]);
          z_max = std::max(z_max, x[2]);
        }
        if (next > samples) p.end_stream();
        p.step(out);
        const std::string why = check.add(out);
        if (!why.empty() && first.empty()) first = "row " + std::to_string(k) + ": " + why;
        worst_out = std::max({worst_out, out.pose[2] - z_max, z_min - out.pose[2]});
        if (out.status == Status::kFinished) break;
      }
      std::printf("follow heave %.1f Hz, samples at %.0f Hz: %.2e m outside the envelope at worst\n", hz,
                  rate, worst_out);
      EXPECT_EQ(first, "") << rate << " Hz samples, " << hz << " Hz heave";
      EXPECT_EQ(out.status, Status::kFinished) << rate << " Hz samples, " << hz << " Hz heave";
      EXPECT_LT(worst_out, 1e-4) << rate << " Hz samples, " << hz
                                 << " Hz heave: the commanded heave left the "
                                 << "envelope of the samples [" << z_min - z0 << ", " << z_max - z0
                                 << "] m by " << worst_out << " m";
    }
  }
}

}  // namespace
}  // namespace stewart::planner
