// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The planner on the paper's rig: moves, arrival on state-dependent bounds, durations, retargets,
// rejection, stop requests, streams, and that step() does not allocate.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <cmath>
#include <algorithm>

#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"
#include "support/allocation_counter.hpp"

namespace stewart::planner {
namespace {

using test::planner_rig;
using test::prepared_move;

struct RunResult {
  int rows = 0;
  int finished_at = -1;
  double max_s_over_end = -1e9;
  std::string first_violation;
  PlannerOutput last;
};

// Steps until the planner reports `until` (or max_rows), judging every row with `check` (one checker per
// planner, kept across runs so that the rows before a retarget count too).
RunResult run(Planner& p, test::MotionChecker& check, int max_rows, Status until = Status::kFinished,
              const std::function<void(int, const PlannerOutput&)>& each = {}) {
  RunResult r;
  PlannerOutput out;
  for (int k = 0; k < max_rows; ++k) {
    const Status st = p.step(out);
    EXPECT_FALSE(is_error(st)) << to_string(st);
    const std::string why = check.add(out);
    if (!why.empty() && r.first_violation.empty()) r.first_violation = "row " + std::to_string(k) + ": " + why;
    r.max_s_over_end = std::max(r.max_s_over_end, out.s - out.s_end);
    if (each) each(k, out);
    ++r.rows;
    if (st == until) {
      r.finished_at = k;
      break;
    }
  }
  r.last = out;
  return r;
}

// The run had no violation and finished on `target` (to 1e-9 in every pose coordinate).
void expect_clean_arrival(const RunResult& r, const Pose& target) {
  EXPECT_EQ(r.first_violation, "");
  ASSERT_GT(r.finished_at, 0) << "never finished";
  EXPECT_LT((r.last.pose - target).cwiseAbs().maxCoeff(), 1e-9);
}

Pose neutral() {
  return planner_rig().kinematics.geometry().neutral_pose;
}

Planner make_planner(VelocityScaling scaling = VelocityScaling::kPaper) {
  const auto& rig = planner_rig();
  PlannerConfig cfg = rig.planner_config;
  cfg.velocity_scaling = scaling;
  return Planner(rig.kinematics, &rig.map, rig.regulation, cfg);
}

// adopt_target judges a blend candidate's start bounds without evaluating its path: at s = 0 a Hermite
// blend x0 -> x0 + chord with tangents xd0 / u and chord has T' = J xd0 / u and T'' = Q(xd0) / u^2 +
// 4 J chord - 4 J xd0 / u, with J xd0, Q(xd0) (path_derivatives with P'' = 0) and J chord (with P' = 0)
// evaluated once. Checked against the direct evaluation on random poses, velocities, chords and u.
TEST(Planner, BlendStartDerivativesSplitIntoTangentAndCurvatureParts) {
  const Kinematics& kin = planner_rig().kinematics;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  double worst = 0;
  for (int c = 0; c < 1000; ++c) {
    Pose x0 = neutral();
    Vec6 xd0, chord;
    for (int i = 0; i < 6; ++i) {
      x0[i] += (i < 3 ? 0.1 : 0.15) * d(rng);
      xd0[i] = (i < 3 ? 0.3 : 0.5) * d(rng);
      chord[i] = (i < 3 ? 0.2 : 0.3) * d(rng);
    }
    const double u = std::pow(10.0, 2.0 * d(rng));
    LocalPath blend;
    blend.set_hermite(x0, xd0 / u, x0 + chord, chord);
    PathPoint p;
    blend.eval(0.0, p);
    LegVector T, dT, ddT, j_xd0, q_xd0, j_chord, unused;
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
    kin.path_derivatives(x0, xd0, Vec6::Zero(), T, j_xd0, q_xd0);
    kin.path_derivatives(x0, Vec6::Zero(), chord, T, unused, j_chord);
    const LegVector split_dT = j_xd0 / u;
    const LegVector split_ddT = q_xd0 / (u * u) + 4.0 * j_chord - 4.0 * split_dT;
    const double scale = 1.0 + dT.cwiseAbs().maxCoeff() + ddT.cwiseAbs().maxCoeff();
    worst = std::max({worst, (split_dT - dT).cwiseAbs().maxCoeff() / scale,
                      (split_ddT - ddT).cwiseAbs().maxCoeff() / scale});
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Planner, StepBeforeResetIsAnError) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  PlannerOutput out;
  EXPECT_EQ(p.step(out), Status::kNotReset);
  EXPECT_FALSE(p.reset(Pose::Constant(std::nan(""))));
}

TEST(Planner, StartsFromTheMeasuredLegLengths) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  Pose measured = neutral();
  measured << 0.07, -0.05, 1.62, 0.03, -0.02, 0.04;
  LegVector l;
  p.kinematics().inverse(measured, l);
  ASSERT_TRUE(p.reset_from_lengths(l, neutral()));
  PlannerOutput out;
  EXPECT_EQ(p.step(out), Status::kIdle);
  EXPECT_LT((out.pose - measured).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((out.lengths - l).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_FALSE(p.reset_from_lengths(LegVector::Constant(5.0), neutral()));  // no such pose
}

TEST(Planner, MoveAsFastAsAllowedArrivesExactlyWithinLimits) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose target = neutral();
  target << 0.15, -0.1, 1.65, 0.05, -0.03, 0.08;
  p.submit(prepared_move(p, neutral(), target));
  const RunResult r = run(p, check, 20000);
  expect_clean_arrival(r, target);
  EXPECT_EQ(p.counters().end_clamp_cycles, 0u);
  // A move from rest never needs an infeasible cycle: none flagged, none above the limits.
  EXPECT_EQ(check.stats().flagged, 0u);
  EXPECT_EQ(p.counters().infeasible_cycles, 0u);
  EXPECT_EQ(p.counters().acceleration_violation_cycles, 0u);
  EXPECT_GT(check.stats().worst_acceleration_ratio, 0.95) << "a minimum-time move uses the acceleration limit";
  // It is a minimum-time law: some leg runs at its velocity limit on the way.
  double vr = 0;
  Planner q = make_planner();
  test::MotionChecker check_q(q);
  q.reset(neutral());
  q.submit(prepared_move(q, neutral(), target));
  run(q, check_q, 20000, Status::kFinished, [&](int, const PlannerOutput& o) { vr = std::max(vr, o.velocity_ratio); });
  EXPECT_GT(vr, 0.95);
}

// The failure docs/design.md describes (exact arrival): a long heave with a reference that runs ahead overshot the end on
// state-dependent bounds. Here: heaves over most of the stroke, up and down, must arrive exactly.
TEST(Planner, LongHeavesArriveExactlyOnStateDependentBounds) {
  int cases = 0;
  for (double z0 : {1.25, 1.3, 1.9}) {
    for (double z1 : {1.94, 1.3, 1.22}) {
      if (std::abs(z1 - z0) < 0.3) continue;
      Pose a = neutral(), b = neutral();
      a[2] = z0;
      b[2] = z1;
      Planner p = make_planner();
    test::MotionChecker check(p);
      ASSERT_EQ(p.check_pose(a), "");
      ASSERT_EQ(p.check_pose(b), "");
      ASSERT_TRUE(p.reset(a));
      p.submit(prepared_move(p, a, b));
      const RunResult r = run(p, check, 40000, Status::kFinished, [&](int k, const PlannerOutput& o) {
        if (std::getenv("PLANNER_TRACE") && k % 20 == 0)
          std::printf("%g->%g t %.3f s %.6f sdot %.5f sddot %.4f vf %.4f V+ %.4f a- %.4f a+ %.4f\n", z0, z1, o.time, o.s,
                      o.sdot, o.sddot, o.v_filter, o.bounds.V_plus, o.bounds.a_minus, o.bounds.a_plus);
      });
      EXPECT_EQ(r.first_violation, "") << z0 << " -> " << z1;
      ASSERT_GT(r.finished_at, 0) << z0 << " -> " << z1;
      EXPECT_LE(r.max_s_over_end, 0.0);
      EXPECT_LT(std::abs(r.last.pose[2] - z1), 1e-9);
      EXPECT_EQ(p.counters().end_clamp_cycles, 0u) << z0 << " -> " << z1;
      EXPECT_EQ(p.counters().acceleration_violation_cycles, 0u) << z0 << " -> " << z1;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 4);
}

TEST(Planner, MoveWithDurationFollowsTheCosineLaw) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose target = neutral();
  target[0] += 0.05;
  target[5] += 0.02;
  p.submit(prepared_move(p, neutral(), target, 4.0));
  double worst = 0;
  const RunResult r = run(p, check, 5000, Status::kFinished, [&](int, const PlannerOutput& o) {
    worst = std::max(worst, std::abs(o.s - o.o));
  });
  EXPECT_EQ(r.first_violation, "");
  ASSERT_GT(r.finished_at, 0);
  EXPECT_NEAR(r.finished_at * 0.002, 4.0, 0.05);  // a slow move is not scaled: it ends on time
  EXPECT_LT(worst, 1e-3);
}

TEST(Planner, RetargetKeepsPoseAndLegVelocityContinuous) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose t1 = neutral(), t2 = neutral();
  t1[0] += 0.25;
  t2[1] += 0.2;
  t2[3] += 0.05;
  p.submit(prepared_move(p, neutral(), t1));
  RunResult r = run(p, check, 400, Status::kFinished);
  ASSERT_LT(r.finished_at, 0) << "should still be moving";
  ASSERT_GT(r.last.sdot, 0);
  const PlannerOutput before = r.last;
  p.submit(prepared_move(p, before.pose, t2));
  PlannerOutput after;
  p.step(after);
  EXPECT_EQ(p.counters().retargets, 1u);
  EXPECT_EQ(check.add(after), "");
  EXPECT_NE(after.path_id, before.path_id);
  r = run(p, check, 20000);
  expect_clean_arrival(r, t2);
}

TEST(Planner, RetargetWithADurationContinuesTheCosineLawAtTheCurrentSpeed) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose t1 = neutral(), t2 = neutral();
  t1[0] += 0.1;
  t2[0] += 0.2;
  t2[1] += 0.05;
  p.submit(prepared_move(p, neutral(), t1, 3.0));
  RunResult r = run(p, check, 500, Status::kFinished);  // 1 s into the 3 s law
  ASSERT_GT(r.last.sdot, 0);
  p.submit(prepared_move(p, r.last.pose, t2, 4.0));
  PlannerOutput first;
  p.step(first);
  EXPECT_EQ(check.add(first), "");
  // The new reference starts at s = 0 with the current path speed, so the filter does not brake first.
  EXPECT_NEAR(first.odot, first.sdot, 1e-6 * first.sdot);
  EXPECT_EQ(first.o, 0.0);
  double worst = 0;
  r = run(p, check, 5000, Status::kFinished, [&](int, const PlannerOutput& o) { worst = std::max(worst, std::abs(o.s - o.o)); });
  EXPECT_EQ(r.first_violation, "");
  ASSERT_GT(r.finished_at, 0);
  EXPECT_NEAR((r.finished_at + 1) * 0.002, 4.0, 0.05);
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT((r.last.pose - t2).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Planner, TargetsOutsideTheStrokeOrWorkspaceAreRejectedWithAReason) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose high = neutral();
  high[2] = 2.3;
  auto c = p.validate_move({high, 0.0, 0}, neutral());
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.reason.find("outside the stroke"), std::string::npos) << c.reason;
  Pose bad = neutral();
  bad[0] = std::nan("");
  EXPECT_NE(p.validate_move({bad, 0.0, 0}, neutral()).reason.find("non-finite"), std::string::npos);
  EXPECT_NE(p.validate_move({neutral(), -1.0, 0}, neutral()).reason.find("duration"), std::string::npos);
  // An invalid (default) move is ignored and nothing moves.
  p.submit(PreparedMove{});
  PlannerOutput out;
  EXPECT_EQ(p.step(out), Status::kIdle);
  EXPECT_EQ(out.sdot, 0.0);
}

TEST(Planner, StopRequestBrakesOnThePathWithinLimits) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose t = neutral();
  t[1] -= 0.3;
  p.submit(prepared_move(p, neutral(), t));
  RunResult r = run(p, check, 200, Status::kFinished);
  ASSERT_GT(r.last.sdot, 0);
  p.request_stop();
  r = run(p, check, 5000, Status::kIdle);
  EXPECT_EQ(r.first_violation, "");
  ASSERT_GT(r.finished_at, 0);
  EXPECT_EQ(r.last.sdot, 0.0);
  PlannerOutput out;
  EXPECT_EQ(p.step(out), Status::kIdle);
  EXPECT_EQ(out.velocities.norm(), 0.0);
}

// A stream that stops arriving: the planner never runs past the last known part of the path and
// comes to rest there within the limits; end_stream() then takes it to the last sample exactly.
TEST(Planner, StreamNeverRunsPastTheKnownPathAndStopsThere) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  const double dt = 0.01;  // 100 Hz samples
  int sent = 0;
  Pose last = Pose::Zero();
  auto sample_at = [&](int i) {
    Pose x = neutral();
    const double t = i * dt;
    x[0] += 0.08 * std::sin(1.5 * t);
    x[2] += 0.05 * (1 - std::cos(2.0 * t));
    x[4] += 0.03 * std::sin(t);
    return StreamSample{t, x};
  };
  PlannerOutput out;
  double max_over = -1;
  for (int k = 0; k < 3000; ++k) {
    const double now = k * 0.002;
    while (sent < 250 && sent * dt <= now + 0.04) {  // samples arrive a little ahead, then stop at 2.5 s
      const auto c = p.validate_sample(sample_at(sent));
      ASSERT_TRUE(c.ok()) << c.reason;
      ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted) << "row " << k << " lag " << out.lag_time;
      last = c.value.sample().pose;
      ++sent;
    }
    const Status st = p.step(out);
    ASSERT_FALSE(is_error(st));
    ASSERT_EQ(check.add(out), "") << "row " << k;
    max_over = std::max(max_over, out.s - out.s_end);
  }
  EXPECT_LE(max_over, 0.0);
  EXPECT_EQ(out.status, Status::kStreamWaiting);
  EXPECT_EQ(out.sdot, 0.0);
  EXPECT_EQ(out.s, out.s_end);
  EXPECT_EQ(p.counters().end_clamp_cycles, 0u);
  EXPECT_EQ(p.counters().rejected_samples, 0u);
  p.end_stream();
  const RunResult r = run(p, check, 5000, Status::kFinished, [&](int k, const PlannerOutput& o) {
    if (std::getenv("PLANNER_TRACE") && k < 60) {
      std::printf("t %.3f %s s %.6f/%.6f sdot %.5f sddot %.4f a- %.4f a+ %.4f acc %.4f guard %d o %.4f vf %.4f\n",
                  o.time, to_string(o.status), o.s, o.s_end, o.sdot, o.sddot, o.bounds.a_minus, o.bounds.a_plus,
                  o.acceleration_ratio, o.velocity_guarded ? 1 : 0, o.o, o.v_filter);
    }
  });
  expect_clean_arrival(r, last);
}

TEST(Planner, StreamCannotStartWhileAMoveRuns) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose t = neutral();
  t[0] += 0.2;
  p.submit(prepared_move(p, neutral(), t));
  run(p, check, 100, Status::kFinished);
  const auto c = p.validate_sample({0.0, t});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(p.push_sample(c.value), SampleResult::kBusy);
  EXPECT_EQ(p.counters().rejected_samples, 1u);
  const RunResult r = run(p, check, 20000);  // the move goes on undisturbed
  EXPECT_EQ(r.first_violation, "");
  EXPECT_GT(r.finished_at, 0);
}

TEST(Planner, RetargetBehindTheMotionTurnsAroundWithinLimits) {
  for (const double back : {0.0, 0.02, 0.25}) {
    Planner p = make_planner();
    test::MotionChecker check(p);
    ASSERT_TRUE(p.reset(neutral()));
    Pose t1 = neutral();
    t1[1] += 0.3;
    t1[5] += 0.1;
    p.submit(prepared_move(p, neutral(), t1));
    RunResult r = run(p, check, 500, Status::kFinished);
    ASSERT_GT(r.last.sdot, 0);
    Pose t2 = r.last.pose;
    t2[1] -= back;  // behind the current motion (0: the current pose itself)
    p.submit(prepared_move(p, r.last.pose, t2));
    PlannerOutput after;
    p.step(after);
    EXPECT_EQ(check.add(after), "") << "back " << back;
    r = run(p, check, 20000);
    EXPECT_EQ(r.first_violation, "") << "back " << back;
    ASSERT_GT(r.finished_at, 0) << "back " << back;
    EXPECT_LT((r.last.pose - t2).cwiseAbs().maxCoeff(), 1e-9) << "back " << back;
    EXPECT_EQ(p.counters().retargets + p.counters().deferred_moves, 1u) << "back " << back;
  }
}

TEST(Planner, StreamSamplesMustHaveIncreasingTime) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  auto c = p.validate_sample({1.0, neutral()});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
  EXPECT_EQ(p.push_sample(c.value), SampleResult::kTimeNotIncreasing);
  EXPECT_EQ(p.counters().rejected_samples, 1u);
}

TEST(Planner, StepDoesNotAllocate) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  Pose t1 = neutral(), t2 = neutral();
  t1[0] += 0.2;
  t2[2] -= 0.1;
  const PreparedMove m1 = prepared_move(p, neutral(), t1), m2 = prepared_move(p, t1, t2);
  std::vector<PreparedSample> samples;
  for (int i = 0; i < 100; ++i) {
    Pose x = t2;
    x[1] += 0.001 * i;
    samples.push_back(p.validate_sample({0.01 * i, x}).value);
  }
  PlannerOutput out;
  test::AllocationGuard guard;
  p.submit(m1);
  for (int k = 0; k < 300; ++k) p.step(out);
  p.submit(m2);  // retarget while moving
  for (int k = 0; k < 3000 && out.status != Status::kFinished; ++k) p.step(out);
  for (int i = 0; i < 100; ++i) {
    p.push_sample(samples[i]);
    p.step(out);
    p.step(out);
    p.step(out);
    p.step(out);
    p.step(out);
  }
  p.request_stop();
  for (int k = 0; k < 1000; ++k) p.step(out);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(p.counters().stream_samples, 50u);
}


// A second stream after the first one ended (e.g. a stream time-out in the daemon) starts at rest where the
// platform stands: no step in the commanded pose, whatever the first new sample is.
TEST(Planner, NextStreamStartsWhereThePlatformStands) {
  Planner p = make_planner();
  test::MotionChecker check(p);
  ASSERT_TRUE(p.reset(neutral()));
  auto push = [&](double t, const Pose& x) {
    const auto c = p.validate_sample({t, x});
    ASSERT_TRUE(c.ok()) << c.reason;
    ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
  };
  Pose a = neutral();
  a[2] -= 0.012;
  for (int i = 0; i <= 20; ++i) push(0.01 * i, neutral() + (a - neutral()) * (i / 20.0));
  run(p, check, 400, Status::kStreamWaiting);
  p.end_stream();
  RunResult r = run(p, check, 5000, Status::kFinished);
  ASSERT_GT(r.finished_at, 0);
  const Pose rest = r.last.pose;
  Pose b = neutral();
  b[2] += 0.005;  // the next sample is 17 mm above where the platform stands
  push(0.5, b);
  push(0.51, b);
  PlannerOutput prev = r.last, out;
  for (int k = 0; k < 400; ++k) {
    p.step(out);
    if (k == 0) {  // the new stream's first command is the pose where the platform stands
      EXPECT_LT((out.pose - rest).cwiseAbs().maxCoeff(), 1e-12);
    }
    ASSERT_LT((out.pose - prev.pose).cwiseAbs().maxCoeff(), 1e-3) << "row " << k << " status " << to_string(out.status);
    ASSERT_EQ(check.add(out), "") << "row " << k;
    prev = out;
  }
  EXPECT_GT((out.pose - rest).cwiseAbs().maxCoeff(), 1e-3) << "the second stream should have moved the platform";
}


PreparedMove scaled_move(const Planner& p, const Pose& from, const Pose& target, double limit_scale) {
  MoveRequest request;
  request.pose = target;
  request.limit_scale = limit_scale;
  request.id = 7;
  const auto checked = p.validate_move(request, from);
  EXPECT_TRUE(checked.ok()) << checked.reason;
  return checked.value;
}

// MoveRequest::limit_scale (a gentle park): the commanded leg lengths, judged by finite differences,
// stay within the scaled limits (and use them: a minimum-time move at the scaled limits); a retarget
// blends within the new move's scaled limits; a stop keeps them; a stream afterwards plans with the
// full limits again; a scale outside (0, 1] is refused.
TEST(Planner, LimitScaleHoldsTheScaledLimitsOnTheCommandedLengths) {
  constexpr double kScale = 0.3;
  constexpr double kRoundOff = 1e-6;  // of a ratio: the checker's finite-difference allowance
  {
    Planner p = make_planner();
    test::MotionChecker check(p);
    ASSERT_TRUE(p.reset(neutral()));
    Pose target = neutral();
    target << 0.15, -0.1, 1.65, 0.05, -0.03, 0.08;
    p.submit(scaled_move(p, neutral(), target, kScale));
    const RunResult r = run(p, check, 40000);
    expect_clean_arrival(r, target);
    EXPECT_EQ(check.stats().flagged, 0u);
    EXPECT_LE(check.stats().worst_velocity_ratio, kScale + kRoundOff);
    EXPECT_LE(check.stats().worst_acceleration_ratio, kScale + kRoundOff);
    EXPECT_GT(check.stats().worst_acceleration_ratio, 0.95 * kScale) << "minimum time at the scaled limits";
  }
  {
    // Retarget a scaled move to another scaled move while moving, then stop: all within the scale.
    Planner p = make_planner();
    test::MotionChecker check(p);
    ASSERT_TRUE(p.reset(neutral()));
    Pose t1 = neutral(), t2 = neutral();
    t1[0] += 0.25;
    t2[1] += 0.2;
    t2[3] += 0.05;
    p.submit(scaled_move(p, neutral(), t1, kScale));
    RunResult r = run(p, check, 600, Status::kFinished);
    ASSERT_LT(r.finished_at, 0) << "should still be moving";
    ASSERT_GT(r.last.sdot, 0);
    p.submit(scaled_move(p, r.last.pose, t2, kScale));
    r = run(p, check, 600, Status::kFinished);
    EXPECT_EQ(p.counters().retargets + p.counters().deferred_moves, 1u);
    p.request_stop();
    r = run(p, check, 40000, Status::kIdle);
    ASSERT_GT(r.finished_at, 0) << "never came to rest";
    EXPECT_EQ(r.first_violation, "");
    EXPECT_LE(check.stats().worst_velocity_ratio, kScale + kRoundOff);
    EXPECT_LE(check.stats().worst_acceleration_ratio, kScale + kRoundOff);
    // A full-limit move afterwards uses the full limits again.
    Pose t3 = r.last.pose;
    t3[2] += 0.1;
    p.submit(prepared_move(p, r.last.pose, t3));
    r = run(p, check, 40000);
    ASSERT_GT(r.finished_at, 0);
    EXPECT_EQ(r.first_violation, "");
    EXPECT_GT(check.stats().worst_acceleration_ratio, 0.95);
  }
  {
    // A full-speed move retargeted to a scaled one: the blend must start within the scaled limits, so
    // the planner stops first (deferred) when it is too fast; never above the full limits.
    Planner p = make_planner();
    test::MotionChecker check(p);
    ASSERT_TRUE(p.reset(neutral()));
    Pose t1 = neutral();
    t1[0] += 0.25;
    p.submit(prepared_move(p, neutral(), t1));
    RunResult r = run(p, check, 150, Status::kFinished);
    ASSERT_GT(r.last.velocity_ratio, kScale) << "should be faster than the scaled limit";
    p.submit(scaled_move(p, r.last.pose, neutral(), kScale));
    r = run(p, check, 40000, Status::kFinished);
    ASSERT_GT(r.finished_at, 0);
    EXPECT_EQ(r.first_violation, "");
    EXPECT_EQ(p.counters().deferred_moves, 1u);
    EXPECT_LT((r.last.pose - neutral()).cwiseAbs().maxCoeff(), 1e-9);
  }
  {
    // A stream after a scaled move plans with the full limits.
    Planner p = make_planner();
    test::MotionChecker check(p);
    ASSERT_TRUE(p.reset(neutral()));
    Pose t1 = neutral();
    t1[2] += 0.01;
    p.submit(scaled_move(p, neutral(), t1, kScale));
    ASSERT_GT(run(p, check, 40000).finished_at, 0);
    test::MotionChecker stream_check(p);
    for (int i = 0; i <= 40; ++i) {
      Pose x = t1;
      x[2] -= 0.2 * (i / 40.0);  // 0.2 m in 0.4 s: faster than the scaled limits allow
      const auto c = p.validate_sample({0.01 * i, x});
      ASSERT_TRUE(c.ok()) << c.reason;
      ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
    }
    p.end_stream();
    const RunResult r = run(p, stream_check, 40000, Status::kFinished);
    ASSERT_GT(r.finished_at, 0);
    EXPECT_EQ(r.first_violation, "");
    EXPECT_GT(stream_check.stats().worst_velocity_ratio, 1.5 * kScale) << "the stream is not scaled";
  }
  {
    Planner p = make_planner();
    ASSERT_TRUE(p.reset(neutral()));
    for (const double bad : {0.0, -0.5, 1.5, std::nan("")}) {
      MoveRequest request;
      request.pose = neutral();
      request.limit_scale = bad;
      const auto checked = p.validate_move(request, neutral());
      EXPECT_FALSE(checked.ok()) << bad;
      EXPECT_NE(checked.reason.find("limit scale"), std::string::npos) << checked.reason;
    }
  }
}

}  // namespace
}  // namespace stewart::planner
