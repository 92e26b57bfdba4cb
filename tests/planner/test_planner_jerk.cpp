// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The planner with a leg jerk limit (docs/jerk.md) on the paper's rig: moves from rest, retargets,
// stops, follow- and path-mode streams, judged by test::MotionChecker on the commanded leg lengths
// alone (velocity, acceleration and jerk by finite differences on every cycle); no allocation in step().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "stewart/config/config_node.hpp"
#include "stewart/planner/planner_config.hpp"

#include "planner/double_s.hpp"
#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"
#include "support/allocation_counter.hpp"

namespace stewart::planner {
namespace {

using test::jerk_limited_rig;
using test::planner_rig;

struct RunResult {
  std::string why;  // "" or the first violation
  int rows = 0;     // rows until the resting status
  PlannerOutput last;
};

// With JERK_TRACE set, one line per row (state, bounds, ratios, guard and flag).
void trace_row(int row, const PlannerOutput& o) {
  if (std::getenv("JERK_TRACE") == nullptr) return;
  std::printf("row %d %s s %.9f/%.6f sdot %.6g sddot %.6g sdddot %.4g vf %.5g a %.4g %.4g j %.4g %.4g ratios %.4f %.4f %.4f g %d inf %d\n",
              row, to_string(o.status), o.s, o.s_end, o.sdot, o.sddot, o.sdddot, o.v_filter, o.bounds.a_minus,
              o.bounds.a_plus, o.jerk_bounds.j_minus, o.jerk_bounds.j_plus, o.velocity_ratio, o.acceleration_ratio,
              o.jerk_ratio, o.length_guarded ? 1 : 0, o.infeasible ? 1 : 0);
}

// Steps until `until` (or max_rows), judging every row; then two more rows must hold still.
RunResult run_until(Planner& p, test::MotionChecker& check, Status until, int max_rows) {
  RunResult r;
  for (; r.rows < max_rows; ++r.rows) {
    p.step(r.last);
    trace_row(r.rows, r.last);
    if (std::string why = check.add(r.last); !why.empty()) {
      r.why = "row " + std::to_string(r.rows) + ": " + why;
      return r;
    }
    if (r.last.status == until) break;
  }
  if (r.last.status != until) {
    r.why = std::string("not ") + to_string(until) + " after " + std::to_string(max_rows) + " rows";
    return r;
  }
  for (int k = 0; k < 2; ++k) {
    p.step(r.last);
    if (std::string why = check.add(r.last); !why.empty()) {
      r.why = "holding: " + why;
      return r;
    }
  }
  r.why = check.ended_at_rest();
  return r;
}

// A jerk-limited planner on the paper's rig at rest at the neutral pose (`p` keeps a pointer to the
// rig's kinematics: the object stays in place).
struct AtHome {
  explicit AtHome(double jerk, bool blends = false, bool path_streams = true)
      : rig(with_blends(jerk_limited_rig(jerk), blends, path_streams)),
        p(rig.kinematics, &planner_rig().map, planner_rig().regulation, rig.config),
        home(rig.kinematics.geometry().neutral_pose) {
    EXPECT_TRUE(p.reset(home));
  }
  static test::JerkLimitedRig with_blends(test::JerkLimitedRig r, bool blends, bool path_streams) {
    r.config.jerk_blends = blends;
    r.config.jerk_path_streams = path_streams;
    return r;
  }
  test::JerkLimitedRig rig;
  Planner p;
  Pose home;
};

Pose translated(const Pose& x, double dx, double dy, double dz) {
  Pose y = x;
  y.head<3>() += Vec3(dx, dy, dz);
  return y;
}

// A move from `from` to `to`, judged for `rows` rows (the last one in `out`): "" or the first violation.
std::string move_for(Planner& p, test::MotionChecker& check, const Pose& from, const Pose& to, int rows,
                     PlannerOutput& out) {
  p.submit(test::prepared_move(p, from, to));
  for (int k = 0; k < rows; ++k) {
    p.step(out);
    if (std::string why = check.add(out); !why.empty()) return "row " + std::to_string(k) + ": " + why;
  }
  return "";
}

// Resets the planner at rest on a random feasible pose and submits a move to another (its target in
// `to`); false when the planner refuses that target from there.
bool submit_random_move_from_rest(Planner& p, std::mt19937_64& rng, const Kinematics& kin, Pose& to) {
  const Pose from = test::random_feasible_pose(rng, kin);
  to = test::random_feasible_pose(rng, kin);
  const auto checked = p.validate_move({to, 0.0, 1}, from);
  if (!checked.ok()) return false;
  if (!p.reset(from)) {
    ADD_FAILURE() << "a random feasible pose was refused by reset";
    return false;
  }
  p.submit(checked.value);
  return true;
}

TEST(JerkPlanner, AFiniteJerkLimitNeedsTheMovesOnlyOption) {
  test::JerkLimitedRig j = jerk_limited_rig(5.0);
  j.config.jerk_limited_moves = false;
  EXPECT_THROW(Planner(j.kinematics, &planner_rig().map, planner_rig().regulation, j.config),
               std::invalid_argument);
  j.config.jerk_limited_moves = true;
  const Planner p(j.kinematics, &planner_rig().map, planner_rig().regulation, j.config);
  EXPECT_TRUE(p.jerk_limited());
  const Planner second_order(planner_rig().kinematics, &planner_rig().map, planner_rig().regulation, j.config);
  EXPECT_FALSE(second_order.jerk_limited()) << "an infinite jerk limit is the second-order planner";
}

// Random rest-to-rest moves between feasible poses at 2, 5 and 20 m/s^3: every row within all three
// limits (no row flagged), each move arrives on its target at rest with zero acceleration.
TEST(JerkPlanner, RestToRestMovesStayWithinAllThreeLimits) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    const test::JerkLimitedRig j = jerk_limited_rig(jerk);
    Planner p(j.kinematics, &planner_rig().map, planner_rig().regulation, j.config);
    std::mt19937_64 rng(12);
    double worst_v = 0, worst_a = 0, worst_j = 0;
    for (int m = 0; m < 20; ++m) {
      Pose to;
      if (!submit_random_move_from_rest(p, rng, j.kinematics, to)) continue;
      test::MotionChecker check(p);
      const RunResult r = run_until(p, check, Status::kFinished, 20000);
      ASSERT_EQ(r.why, "") << "J " << jerk << " move " << m;
      EXPECT_LT((r.last.pose - to).cwiseAbs().maxCoeff(), 1e-9) << "J " << jerk << " move " << m;
      EXPECT_EQ(check.stats().flagged, 0u) << "J " << jerk << " move " << m;
      worst_v = std::max(worst_v, check.stats().worst_velocity_ratio);
      worst_a = std::max(worst_a, check.stats().worst_acceleration_ratio);
      worst_j = std::max(worst_j, check.stats().worst_jerk_ratio);
    }
    std::printf("J %.0f m/s^3: worst commanded |v|/limit %.6f, |a|/limit %.6f, |j|/limit %.6f\n", jerk, worst_v,
                worst_a, worst_j);
    EXPECT_GT(worst_j, 0.5) << "the jerk limit is reached (the test would not see a filter that ignores it)";
  }
}

// A leg that cruises at its velocity limit while T' changes along the path runs under a speed cap that
// moves with s: the commanded jerk there stays small (third differences of the commanded lengths), not
// a train of full-jerk pulses at every node of the braking profile (a stepped cap had pulsed above 0.1
// of the limit on 30 % of the cruise rows).
TEST(JerkPlanner, CruiseAtTheVelocityLimitIsSmooth) {
  constexpr double kJerk = 5.0;
  const test::JerkLimitedRig j = jerk_limited_rig(kJerk);
  Planner p(j.kinematics, &planner_rig().map, planner_rig().regulation, j.config);
  const double ts = p.config().ts, v_limit = j.kinematics.limits().velocity;
  std::mt19937_64 rng(12);
  int cruise_rows = 0, jerky_rows = 0;
  for (int m = 0; m < 20; ++m) {
    Pose to;
    if (!submit_random_move_from_rest(p, rng, j.kinematics, to)) continue;
    test::MotionChecker check(p);
    std::vector<LegVector> lengths;
    PlannerOutput out;
    for (int k = 0; k < 20000 && out.status != Status::kFinished; ++k) {
      p.step(out);
      ASSERT_EQ(check.add(out), "") << "move " << m << " row " << k;
      lengths.push_back(out.lengths);
    }
    // A cruise row: the leg within 1.5 % of its velocity limit over the five rows either side.
    const auto velocity = [&](std::size_t k, int leg) { return (lengths[k][leg] - lengths[k - 1][leg]) / ts; };
    for (int leg = 0; leg < 6; ++leg) {
      for (std::size_t k = 8; k + 8 < lengths.size(); ++k) {
        bool cruise = true;
        for (std::size_t q = k - 5; q <= k + 5 && cruise; ++q) cruise = std::abs(velocity(q, leg)) > 0.985 * v_limit;
        if (!cruise) continue;
        ++cruise_rows;
        const double jerk = (lengths[k][leg] - 3 * lengths[k - 1][leg] + 3 * lengths[k - 2][leg] - lengths[k - 3][leg]) /
                            (ts * ts * ts);
        if (std::abs(jerk) > 0.1 * kJerk) ++jerky_rows;
      }
    }
  }
  std::printf("cruise rows %d, with |jerk| > 0.1 of the limit %d\n", cruise_rows, jerky_rows);
  ASSERT_GT(cruise_rows, 200) << "the moves must cruise at the velocity limit for the test to mean anything";
  EXPECT_LT(jerky_rows, cruise_rows / 10);
}

// Without PlannerConfig::jerk_blends a retarget while moving stops on the current path within the jerk
// limit, then moves from rest.
TEST(JerkPlanner, RetargetStopsOnThePathThenMovesFromRest) {
  AtHome at(5.0);
  Planner& p = at.p;
  const Pose home = at.home;
  const Pose t1 = translated(home, 0.2, 0.0, 0.0), t2 = translated(home, 0.0, -0.15, 0.05);
  test::MotionChecker check(p);
  PlannerOutput out;
  ASSERT_EQ(move_for(p, check, home, t1, 250, out), "");
  ASSERT_GT(out.sdot, 0.0);
  p.submit(test::prepared_move(p, out.pose, t2));
  const RunResult r = run_until(p, check, Status::kFinished, 20000);
  ASSERT_EQ(r.why, "");
  EXPECT_LT((r.last.pose - t2).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(p.counters().deferred_moves, 1u);
  EXPECT_EQ(p.counters().retargets, 0u) << "no blend: the retarget is adopted from rest";
  EXPECT_EQ(check.stats().flagged, 0u);
}

// With PlannerConfig::jerk_blends a retarget while moving blends from the current state (a quintic matching pose, pose velocity and
// pose acceleration): no stop on the way (the path speed stays positive until the arrival), every row
// within all three limits by finite differences (a jump of the leg accelerations at the blend would be
// a third difference of (a jump) / Ts, far above the limit) except on flagged rows, which the checker
// accepts only where no next length keeps all three limits. Retargets at several points of the first
// move: speeding up, cruising, braking. The blends still have flagged rows (docs/jerk.md, "What is
// left"): at most kFlaggedRows per retarget here, and where one is flagged the speed may drop to zero
// on the way.
TEST(JerkPlanner, RetargetBlendsFromTheCurrentAcceleration) {
  constexpr std::uint64_t kFlaggedRows = 3;
  for (const int at_row : {60, 250, 420}) {
    AtHome at(5.0, true);
    Planner& p = at.p;
    const Pose home = at.home;
    const Pose t1 = translated(home, 0.2, 0.0, 0.0), t2 = translated(home, 0.0, -0.15, 0.05);
    test::MotionChecker check(p);
    PlannerOutput out;
    ASSERT_EQ(move_for(p, check, home, t1, at_row, out), "") << at_row;
    ASSERT_GT(out.sdot, 0.0);
    ASSERT_NE(out.sddot, 0.0) << at_row << ": the blend must start from a state with an acceleration";
    const std::uint32_t first_path = out.path_id;
    // The pose acceleration P'' s'^2 + P' s'' of a row on the path it was made on (the commanded-length
    // guard would hide a jump of it in the lengths by trimming s; this sees the plan itself).
    auto pose_acceleration = [&](const PlannerOutput& row) {
      PathPoint q;
      p.path().eval(row.s, q);
      return Vec6(q.d2 * (row.sdot * row.sdot) + q.d1 * row.sddot);
    };
    Vec6 xdd_before = pose_acceleration(out), xdd_change = Vec6::Zero();
    p.submit(test::prepared_move(p, out.pose, t2));
    bool stopped_on_the_way = false, blended = false;
    RunResult r;
    for (; r.rows < 20000 && r.last.status != Status::kFinished; ++r.rows) {
      p.step(r.last);
      if (!blended) {
        const Vec6 xdd = pose_acceleration(r.last);
        if (r.last.path_id == first_path) {
          xdd_change = xdd - xdd_before;  // one period's change on the first path
        } else {
          blended = true;
          // Continuous: the change over the period of the adoption is of the size of one period's
          // change on the first path, or of one period at twice the jerk limit (a blend that ignored
          // s'' or the curvature would jump by the whole acceleration, about 1 m/s^2 here).
          EXPECT_LT((xdd - xdd_before).norm(), std::max(3.0 * xdd_change.norm(), 2.0 * 5.0 * p.config().ts))
              << at_row;
        }
        xdd_before = xdd;
      }
      trace_row(r.rows, r.last);
      ASSERT_EQ(check.add(r.last), "") << at_row << " row " << r.rows;
      if (r.last.path_id != first_path && r.last.sdot == 0.0 && r.last.status != Status::kFinished &&
          r.last.s < r.last.s_end - 1e-6)
        stopped_on_the_way = true;
    }
    ASSERT_EQ(r.last.status, Status::kFinished) << at_row;
    EXPECT_LT((r.last.pose - t2).cwiseAbs().maxCoeff(), 1e-9) << at_row;
    EXPECT_EQ(p.counters().deferred_moves, 0u) << at_row;
    EXPECT_EQ(p.counters().retargets, 1u) << at_row << ": the retarget is a blend";
    EXPECT_LE(check.stats().flagged, kFlaggedRows) << at_row;
    if (check.stats().flagged == 0) {
      EXPECT_FALSE(stopped_on_the_way) << at_row;
    }
    std::printf("retarget at row %d: %llu flagged rows%s; worst |v| %.4f |a| %.4f |j| %.4f of the limits\n", at_row,
                static_cast<unsigned long long>(check.stats().flagged), stopped_on_the_way ? ", stopped on the way" : "",
                check.stats().worst_velocity_ratio, check.stats().worst_acceleration_ratio,
                check.stats().worst_jerk_ratio);
  }
}

// request_stop() in full motion: the stop stays on the path, within all three limits, and ends idle at
// rest with zero acceleration.
TEST(JerkPlanner, StopRequestBrakesWithinTheJerkLimit) {
  AtHome at(5.0);
  Planner& p = at.p;
  const Pose home = at.home;
  const Pose t = translated(home, -0.25, 0.0, 0.1);
  test::MotionChecker check(p);
  PlannerOutput out;
  ASSERT_EQ(move_for(p, check, home, t, 400, out), "");
  ASSERT_GT(out.sdot, 0.0);
  const double s_at_request = out.s;
  p.request_stop();
  const RunResult r = run_until(p, check, Status::kIdle, 20000);
  ASSERT_EQ(r.why, "");
  EXPECT_GT(r.last.s, s_at_request);
  EXPECT_LT(r.last.s, r.last.s_end) << "stopped on the way, not at the target";
  EXPECT_EQ(check.stats().flagged, 0u);
}

// A path-mode stream on a jerk-limited planner (PlannerConfig::jerk_path_streams): samples handed over in their arrival cycles, every
// row judged; then closed (end_stream: the plan must end exactly on the last accepted sample) or left
// silent (it must wait at rest at the end of the known path).
struct PathStream {
  struct Arrival {
    int row;  // the cycle the sample is handed over in
    StreamSample sample;
  };
  std::vector<Arrival> arrivals;
  bool close = true;
};
struct PathStreamResult {
  std::string why;
  PlannerOutput last;
  Pose last_accepted = Pose::Zero();
  std::uint64_t accepted = 0, too_far = 0, other_refusals = 0;
  int waiting_rows = 0;   // rows at rest at the end of the known path while samples were due
  double worst_lag = 0;   // PlannerOutput::lag_time [s]
};

PathStreamResult run_path_stream(Planner& p, test::MotionChecker& check, const PathStream& stream) {
  PathStreamResult r;
  const int last_row = stream.arrivals.empty() ? 0 : stream.arrivals.back().row;
  std::size_t next = 0;
  for (int row = 0; row <= last_row; ++row) {
    for (; next < stream.arrivals.size() && stream.arrivals[next].row <= row; ++next) {
      const auto c = p.validate_sample(stream.arrivals[next].sample, StreamMode::kPath);
      if (!c.ok()) {
        r.why = "sample " + std::to_string(next) + " invalid: " + c.reason;
        return r;
      }
      const SampleResult res = p.push_sample(c.value);
      if (res == SampleResult::kAccepted) {
        ++r.accepted;
        r.last_accepted = c.value.sample().pose;
      } else if (res == SampleResult::kTooFarBehind) {
        ++r.too_far;
      } else {
        ++r.other_refusals;
      }
    }
    p.step(r.last);
    trace_row(row, r.last);
    if (r.last.status == Status::kStreamWaiting) ++r.waiting_rows;
    r.worst_lag = std::max(r.worst_lag, r.last.lag_time);
    if (std::string why = check.add(r.last); !why.empty()) {
      r.why = "row " + std::to_string(row) + ": " + why;
      return r;
    }
  }
  if (stream.close) p.end_stream();
  const RunResult end = run_until(p, check, stream.close ? Status::kFinished : Status::kStreamWaiting, 50000);
  r.last = end.last;
  if (!end.why.empty()) {
    r.why = (stream.close ? "closed: " : "silent: ") + end.why;
  } else if (stream.close && (end.last.pose - r.last_accepted).cwiseAbs().maxCoeff() > 1e-9) {
    r.why = "ended " + std::to_string((end.last.pose - r.last_accepted).cwiseAbs().maxCoeff()) +
            " away from the last accepted sample";
  } else if (!stream.close && end.last.s != end.last.s_end) {
    r.why = "silent: waits short of the end of the known path";
  }
  return r;
}

// Samples of pose_at(t) every `every` cycles (arrival in the cycle of the sample's time) for `seconds`.
template <class PoseAt>
PathStream sampled(const Planner& p, PoseAt pose_at, int every, double seconds) {
  PathStream st;
  const double ts = p.config().ts;
  for (int row = 0; row * ts <= seconds; row += every) st.arrivals.push_back({row, {row * ts, pose_at(row * ts)}});
  return st;
}

void print_path_stream(const char* what, double jerk, const Planner& p, const test::MotionChecker& check,
                       const PathStreamResult& r) {
  const test::MotionStats& m = check.stats();
  std::printf("J %.0f m/s^3 path stream, %s: %llu rows, %llu accepted, %llu too far behind, worst lag %.3f s, "
              "%llu flagged (%llu second-order steps); worst |v| %.4f |a| %.4f |j| %.4f of the limits "
              "(unflagged |j| %.4f)\n",
              jerk, what, static_cast<unsigned long long>(m.rows), static_cast<unsigned long long>(r.accepted),
              static_cast<unsigned long long>(r.too_far), r.worst_lag, static_cast<unsigned long long>(m.flagged),
              static_cast<unsigned long long>(p.counters().jerk_relaxed_cycles), m.worst_velocity_ratio,
              m.worst_acceleration_ratio, m.worst_jerk_ratio, m.worst_unflagged_jerk_ratio);
}

// A path-mode stream of pose_at(home, t), sampled every 5 cycles for 3 s and closed, on a jerk-limited
// planner with PlannerConfig::jerk_path_streams at rest at home, judged by its checker (printed when
// it passed).
struct PathStreamCase {
  template <class PoseAt>
  PathStreamCase(double jerk, PoseAt pose_at, const char* what) : at(jerk, true, true), check(at.p) {
    stream = sampled(at.p, [&](double t) { return pose_at(at.home, t); }, 5, 3.0);
    result = run_path_stream(at.p, check, stream);
    if (result.why.empty()) print_path_stream(what, jerk, at.p, check, result);
  }
  AtHome at;  // (the planner keeps a pointer to its rig: in place)
  test::MotionChecker check;
  PathStream stream;
  PathStreamResult result;
};

// Path-mode samples are taken by default (PlannerConfig::jerk_path_streams, also as a rig file with a
// jerk limit loads), with or without the blends (the stream starts from rest on its own C2 spline), and
// refused (jerk_limit_no_streams) with jerk_path_streams: false; follow-mode samples need the blends.
TEST(JerkPlanner, PathModeSamplesAreTakenUnlessThePathStreamOptionIsOff) {
  EXPECT_TRUE(PlannerConfig{}.jerk_path_streams);
  EXPECT_TRUE(jerk_limited_rig(5.0).config.jerk_path_streams);
  const auto loaded = load_planner_config(ConfigNode::parse("limits:\n  jerk: 5\n", "rig.yaml"));
  EXPECT_TRUE(loaded.jerk_limited_moves);
  EXPECT_TRUE(loaded.jerk_path_streams);
  EXPECT_FALSE(
      load_planner_config(
          ConfigNode::parse("limits:\n  jerk: 5\nplanner:\n  jerk_path_streams: false\n", "rig.yaml"))
          .jerk_path_streams);
  {
    AtHome at(5.0, true, false);
    const auto path_sample = at.p.validate_sample({0.0, at.home}, StreamMode::kPath);
    ASSERT_TRUE(path_sample.ok()) << path_sample.reason;
    EXPECT_EQ(at.p.push_sample(path_sample.value), SampleResult::kJerkLimitNoStreams);
    EXPECT_STREQ(to_string(SampleResult::kJerkLimitNoStreams), "jerk_limit_no_streams");
    EXPECT_EQ(at.p.counters().rejected_samples, 1u);
  }
  for (const bool blends : {true, false}) {
    AtHome at(5.0, blends, true);
    Planner& p = at.p;
    const auto path_sample = p.validate_sample({0.0, translated(at.home, 0.01, 0.0, 0.0)}, StreamMode::kPath);
    ASSERT_TRUE(path_sample.ok()) << path_sample.reason;
    EXPECT_EQ(p.push_sample(path_sample.value), SampleResult::kAccepted) << "blends " << blends;
    // (the stream's time must increase; a follow sample does not mix into a path-mode stream)
    EXPECT_EQ(p.push_sample(path_sample.value), SampleResult::kTimeNotIncreasing);
    const auto follow_sample =
        p.validate_sample({0.1, translated(at.home, 0.01, 0.0, 0.0)}, StreamMode::kFollow);
    ASSERT_TRUE(follow_sample.ok()) << follow_sample.reason;
    EXPECT_EQ(p.push_sample(follow_sample.value),
              blends ? SampleResult::kModeMismatch : SampleResult::kJerkLimitNoStreams);
  }
  AtHome without(5.0, false);
  const auto follow_sample = without.p.validate_sample({0.0, without.home}, StreamMode::kFollow);
  EXPECT_EQ(without.p.push_sample(follow_sample.value), SampleResult::kJerkLimitNoStreams);
}

// A feasible path-mode stream (100 Hz, surge and heave sines well within the leg limits, 3 s, then
// closed) at 2, 5 and 20 m/s^3: every sample taken, velocity and acceleration within their limits on
// every row by finite differences, playback keeps up (the lag stays below half of stream_max_lag at 5
// and 20 m/s^3, below 0.6 of it at 2 m/s^3: 0.502 s there since a speed-up holds s'' by the largest
// curvature over its slow-down's way), the plan ends exactly on the last sample at rest with zero
// acceleration; at 5 and 20 m/s^3 no row is
// flagged (every row within all three limits); at 2 m/s^3 a few are (jerk only: the start and the
// closing segment).
TEST(JerkPlanner, FeasiblePathStreamStaysWithinAllThreeLimits) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    const PathStreamCase run(
        jerk,
        [](const Pose& home, double t) {
          return translated(home, 0.03 * std::sin(2.0 * t), 0.0, 0.02 * (1.0 - std::cos(2.5 * t)));
        },
        "feasible");
    const PathStreamResult& r = run.result;
    const PathStream& st = run.stream;
    const Planner& p = run.at.p;
    const test::MotionChecker& check = run.check;
    ASSERT_EQ(r.why, "") << "J " << jerk;
    EXPECT_EQ(r.accepted, st.arrivals.size()) << "J " << jerk;
    EXPECT_LE(check.stats().worst_velocity_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_LE(check.stats().worst_acceleration_ratio, 1.0 + 1e-6) << "J " << jerk;
    if (jerk >= 5.0) {
      EXPECT_EQ(check.stats().flagged, 0u) << "J " << jerk;
      EXPECT_LE(check.stats().worst_jerk_ratio, 1.0 + 1e-6) << "J " << jerk;
    } else {
      EXPECT_LE(check.stats().flagged, check.stats().rows / 100) << "J " << jerk;
    }
    EXPECT_LT(r.worst_lag, (jerk >= 5.0 ? 0.5 : 0.6) * p.config().stream_max_lag) << "J " << jerk;
    EXPECT_GT(check.stats().worst_velocity_ratio, 0.1) << "J " << jerk << ": the stream moves the legs";
  }
}

// The demo's path-mode stream (tools/run-demo.sh): 6 s at 100 Hz of heave 0.03 m sin(2 pi 0.5 t) and
// roll 2 deg sin(2 pi 0.4 t) from the neutral pose, ramped in and out by a smoothstep over 1.5 s,
// written as the demo writes it (heave to 1e-6 m, roll to 1e-5 deg), then closed; on the rig file's
// planner (blends and jerk path streams on). At 5 and 20 m/s^3 it is within all three limits at its
// own rate: every sample taken, no row flagged, the plan ends on the last sample. The rounding to
// 1e-6 m alone adds up to 4e-6 m to a B-spline segment's third difference, about 4 m/s^3 of heave
// jerk at 100 samples a second. Seen failing at 5 m/s^3 before the jerk caps of a stream profile's
// nodes took the worse side of a join (|j| 14 times the limit on a flagged row at s 479.2, where the
// jerk bounds turned same-signed in a segment whose own cap was below the caps of its two joins), and
// before a closed stream's stop onto its end planned its jerk bounds over its own s'' range (one
// flagged row at the very end, |j| 1.31 times the limit: the speed reached zero 0.009 control points
// short of the end with s'' at -2700).
// At 2 m/s^3 the stream itself asks more than the limit at its own rate (the smoothstep's second
// derivative jumps at 1.5 and 4.5 s: about 4 m/s^3 of heave jerk over one sample interval, and the
// rounding as much again): playback falls behind and samples are refused kTooFarBehind; velocity and
// acceleration stay within their limits on every row; a few rows are flagged (jerk only), in the stop
// onto the last sample taken.
TEST(JerkPlanner, DemoHeaveAndRollPathStreamKeepsTheLimits) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    AtHome at(jerk, true, true);
    test::MotionChecker check(at.p);
    const Pose home = at.home;
    const PathStream st = sampled(
        at.p,
        [&](double t) {
          const double up = std::min(1.0, t / 1.5) * std::min(1.0, (6.0 - t) / 1.5);
          const double ramp = up * up * (3.0 - 2.0 * up);
          Pose x = home;
          x[2] = std::round((home[2] + 0.03 * ramp * std::sin(2.0 * std::numbers::pi * 0.5 * t)) * 1e6) / 1e6;
          const double roll_deg = std::round(2.0 * ramp * std::sin(2.0 * std::numbers::pi * 0.4 * t) * 1e5) / 1e5;
          x[3] = home[3] + roll_deg * std::numbers::pi / 180.0;
          return x;
        },
        5, 6.0);
    const PathStreamResult r = run_path_stream(at.p, check, st);
    ASSERT_EQ(r.why, "") << "J " << jerk;
    print_path_stream("demo heave and roll", jerk, at.p, check, r);
    EXPECT_LE(check.stats().worst_velocity_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_LE(check.stats().worst_acceleration_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_GT(check.stats().worst_velocity_ratio, 0.3) << "J " << jerk << ": the stream moves the legs";
    EXPECT_LE(check.stats().worst_unflagged_jerk_ratio, 1.0 + 1e-6) << "J " << jerk;
    if (jerk >= 5.0) {
      EXPECT_EQ(r.accepted, st.arrivals.size()) << "J " << jerk;
      EXPECT_EQ(check.stats().flagged, 0u) << "J " << jerk;
      EXPECT_LE(check.stats().worst_jerk_ratio, 1.0 + 1e-6) << "J " << jerk;
    } else {
      EXPECT_GT(r.too_far, 0u) << "J " << jerk << ": the stream asks more jerk than 2 m/s^3 at its rate";
      EXPECT_LE(check.stats().flagged, 10u) << "J " << jerk;
    }
  }
}

// A stream faster than the rig (100 Hz, surge and heave sines asking about 3x the leg velocity limit,
// a reversal every half period), 3 s, closed: playback falls behind (samples refused kTooFarBehind),
// velocity and acceleration within their limits on every row, the jerk within its limit or flagged,
// the plan ends exactly on the last accepted sample at rest.
TEST(JerkPlanner, OverLimitPathStreamStaysWithinTheLimits) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    const PathStreamCase run(
        jerk,
        [](const Pose& home, double t) {
          return translated(home, 0.08 * std::sin(7.0 * t), 0.0, 0.05 * std::sin(11.0 * t));
        },
        "3x the velocity limit");
    const PathStreamResult& r = run.result;
    const test::MotionChecker& check = run.check;
    ASSERT_EQ(r.why, "") << "J " << jerk;
    EXPECT_LE(check.stats().worst_velocity_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_LE(check.stats().worst_acceleration_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_GT(r.too_far, 0u) << "J " << jerk << ": playback cannot keep up with this stream";
    EXPECT_GT(check.stats().worst_velocity_ratio, 0.5) << "J " << jerk;
  }
}

// Reversals: surge back and forth (0.06 m at up to 0.16 m/s, a reversal every 0.6 s) sampled at
// 50 Hz, 4 s, closed; and the same with a gap (no sample for 0.6 s: the plan waits at rest at the end
// of the known path, then goes on; samples may then be refused kTooFarBehind, nothing else), a burst
// (0.2 s of samples held back, then handed over in one cycle) and silent at the end (no end_stream: it
// waits at rest at the end of the known path). Velocity and acceleration within their limits on every
// row, the jerk within its limit or flagged.
TEST(JerkPlanner, PathStreamReversalsGapsBurstsAndEnds) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    for (const char* kind : {"reversals", "gap", "burst", "silent"}) {
      AtHome at(jerk, true, true);
      Planner& p = at.p;
      const Pose home = at.home;
      test::MotionChecker check(p);
      // (surge back and forth, 0.06 m at up to 0.15 m/s, a reversal every 0.6 s)
      auto reversing = [&](double t) { return translated(home, 0.03 * (1.0 - std::cos(5.236 * t)), 0.0, 0.0); };
      PathStream st = sampled(p, reversing, 10, 4.0);
      const std::string k = kind;
      if (k == "gap") {  // the samples after 1.2 s arrive from 1.8 s on (their times unchanged)
        std::vector<PathStream::Arrival> kept;
        for (auto a : st.arrivals) {
          if (a.sample.time > 1.2 && a.sample.time < 1.8) continue;
          kept.push_back(a);
        }
        st.arrivals = kept;
      } else if (k == "burst") {  // the samples of [1.0, 1.2) s arrive together at 1.2 s
        for (auto& a : st.arrivals)
          if (a.sample.time >= 1.0 && a.sample.time < 1.2) a.row = static_cast<int>(std::lround(1.2 / p.config().ts));
      } else if (k == "silent") {
        st.close = false;
      }
      const PathStreamResult r = run_path_stream(p, check, st);
      ASSERT_EQ(r.why, "") << "J " << jerk << " " << kind;
      print_path_stream(kind, jerk, p, check, r);
      EXPECT_EQ(r.other_refusals, 0u) << "J " << jerk << " " << kind;
      if (k == "gap") {  // (after the gap playback may be more than stream_max_lag behind: refused;
                         // at 2 m/s^3 half of the samples are, 86 of 172)
        EXPECT_GE(r.accepted, st.arrivals.size() / 2) << "J " << jerk;
      } else {
        EXPECT_EQ(r.accepted, st.arrivals.size()) << "J " << jerk << " " << kind;
      }
      EXPECT_LE(check.stats().worst_velocity_ratio, 1.0 + 1e-6) << "J " << jerk << " " << kind;
      EXPECT_LE(check.stats().worst_acceleration_ratio, 1.0 + 1e-6) << "J " << jerk << " " << kind;
      if (k == "gap") {
        EXPECT_GT(r.waiting_rows, 0) << "J " << jerk << ": waits at the end of the known path";
      }
      if (k == "silent") {
        EXPECT_EQ(r.last.status, Status::kStreamWaiting);
      }
    }
  }
}

// A path-mode stream at the highest rate (a sample every cycle) that turns sharply between two samples:
// surge at 0.12 m/s (0.24 mm a sample) for 0.5 s, then round a 3 cm circle in sway and heave at a
// radian a sample, closed after 1 s. The stream's parameter counts samples, so V+ falls by two orders
// of magnitude within one control point (a wall of V+: T' grows about 100 times) while the platform
// plays back at hundreds of control points per second; beyond the wall the bounds at rest are tiny.
// A stop planned with the smallest deceleration bound over its way took the bound behind the wall
// and braked at a quarter of the bound here, too late for the wall: |a| 23 times the limit on a
// flagged row at 5 m/s^3. Velocity and acceleration within their limits on every row, the jerk within
// its limit or flagged, the plan ends exactly on the last accepted sample (samples the full stream
// ring refuses are not).
TEST(JerkPlanner, HighRatePathStreamTurningSharplyBetweenTwoSamplesKeepsTheLimits) {
  for (const double jerk : {5.0, 20.0}) {
    AtHome at(jerk, true, true);
    Planner& p = at.p;
    test::MotionChecker check(p);
    const double ts = p.config().ts;
    constexpr int kTurnRow = 250, kRows = 500;
    PathStream st;
    for (int row = 0; row <= kRows; ++row) {
      const double t = row * ts;
      const double surge = 0.12 * std::min(row, kTurnRow) * ts;
      const double turn = std::max(row - kTurnRow, 0);  // [rad]
      st.arrivals.push_back(
          {row, {t, translated(at.home, surge, 0.03 * std::sin(turn), 0.03 * (1.0 - std::cos(turn)))}});
    }
    const PathStreamResult r = run_path_stream(p, check, st);
    ASSERT_EQ(r.why, "") << "J " << jerk;
    print_path_stream("sharp turn at 500 Hz", jerk, p, check, r);
    EXPECT_LE(check.stats().worst_velocity_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_LE(check.stats().worst_acceleration_ratio, 1.0 + 1e-6) << "J " << jerk;
    EXPECT_GT(check.stats().worst_velocity_ratio, 0.3) << "J " << jerk << ": fast before the turn";
  }
}

// An over-limit cueing-like follow stream (100 Hz, surge and heave sines asking about 3x the leg
// velocity limit, with a reversal every half period) at each of 2, 5 and 20 m/s^3, then closed: every
// row within all three limits by finite differences (flags only where no next length keeps them), the
// plan ends exactly on the last sample, at rest with zero acceleration.
TEST(JerkPlanner, OverLimitFollowStreamStaysWithinAllThreeLimits) {
  for (const double jerk : {2.0, 5.0, 20.0}) {
    AtHome at(jerk, true);
    Planner& p = at.p;
    const Pose home = at.home;
    test::MotionChecker check(p);
    PlannerOutput out;
    Pose last = home;
    for (int row = 0; row < 1500; ++row) {
      if (row % 5 == 0) {
        const double t = row * p.config().ts;
        const Pose x = translated(home, 0.08 * std::sin(7.0 * t), 0.0, 0.05 * std::sin(11.0 * t));
        const auto c = p.validate_sample({t, x}, StreamMode::kFollow);
        ASSERT_TRUE(c.ok()) << c.reason;
        ASSERT_EQ(p.push_sample(c.value), SampleResult::kAccepted);
        last = c.value.sample().pose;
      }
      p.step(out);
      trace_row(row, out);
      ASSERT_EQ(check.add(out), "") << "J " << jerk << " row " << row;
    }
    p.end_stream();
    const RunResult r = run_until(p, check, Status::kFinished, 20000);
    ASSERT_EQ(r.why, "") << "J " << jerk;
    EXPECT_LT((r.last.pose - last).cwiseAbs().maxCoeff(), 1e-9) << "J " << jerk;
    EXPECT_GT(p.counters().retargets, 50u) << "J " << jerk << ": the samples are blended into";
    std::printf("J %.0f m/s^3 follow: %llu rows, %llu flagged, %llu blends, %llu stops; worst |v| %.4f |a| %.4f "
                "|j| %.4f of the limits (unflagged |a| %.4f |j| %.4f)\n",
                jerk, static_cast<unsigned long long>(check.stats().rows),
                static_cast<unsigned long long>(check.stats().flagged),
                static_cast<unsigned long long>(p.counters().retargets),
                static_cast<unsigned long long>(p.counters().deferred_moves), check.stats().worst_velocity_ratio,
                check.stats().worst_acceleration_ratio, check.stats().worst_jerk_ratio,
                check.stats().worst_unflagged_acceleration_ratio, check.stats().worst_unflagged_jerk_ratio);
    EXPECT_GT(check.stats().worst_jerk_ratio, 0.5) << "J " << jerk << ": the jerk limit is reached";
  }
}

TEST(JerkPlanner, StepDoesNotAllocate) {
  AtHome at(5.0, true, true);
  Planner& p = at.p;
  const Pose home = at.home;
  const Pose t1 = translated(home, 0.2, 0.0, 0.0), t2 = translated(home, 0.0, 0.0, -0.1);
  const PreparedMove m1 = test::prepared_move(p, home, t1), m2 = test::prepared_move(p, t1, t2);
  int refused = 0;
  std::vector<PreparedSample> path;  // a path-mode stream at 100 Hz, 1.5 s, back to home
  for (int i = 0; i <= 150; ++i) {
    const double t = 0.01 * i;
    path.push_back(p.validate_sample({t, translated(home, 0.03 * std::sin(4.18879 * t), 0.0, 0.02 * std::sin(8.37758 * t))},
                                     StreamMode::kPath)
                       .value);
  }
  std::vector<PreparedSample> follow;  // a follow stream at 100 Hz (every 5 cycles), 2 s
  for (int i = 0; i < 200; ++i) {
    const double t = 0.01 * i;
    follow.push_back(p.validate_sample({t, translated(t2, 0.06 * std::sin(5.0 * t), 0.03 * std::sin(9.0 * t), 0.0)},
                                       StreamMode::kFollow)
                         .value);
  }
  PlannerOutput out;
  test::AllocationGuard guard;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (p.push_sample(path[i]) != SampleResult::kAccepted) ++refused;
    for (int k = 0; k < 5; ++k) p.step(out);
  }
  p.end_stream();
  for (int k = 0; k < 6000 && out.status != Status::kFinished; ++k) p.step(out);
  const bool path_finished = out.status == Status::kFinished;
  p.submit(m1);
  for (int k = 0; k < 300; ++k) p.step(out);
  p.submit(m2);  // retarget while moving: a quintic blend
  for (int k = 0; k < 6000 && out.status != Status::kFinished; ++k) p.step(out);
  p.submit(m1);
  for (int k = 0; k < 200; ++k) p.step(out);
  p.request_stop();
  for (int k = 0; k < 2000; ++k) p.step(out);
  p.submit(m2);
  for (int k = 0; k < 150; ++k) p.step(out);
  for (std::size_t i = 0; i < follow.size(); ++i) {  // starts while the move runs
    p.push_sample(follow[i]);
    for (int k = 0; k < 5; ++k) p.step(out);
  }
  p.end_stream();
  for (int k = 0; k < 6000 && out.status != Status::kFinished; ++k) p.step(out);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(refused, 0);
  EXPECT_TRUE(path_finished) << "the path-mode stream ends at rest on its last sample";
  EXPECT_GE(p.counters().retargets, 50u);
  EXPECT_EQ(out.status, Status::kFinished);
  EXPECT_GT(p.counters().cycles, 1000u);
}

// A measurement (run with --gtest_also_run_disabled_tests): 40 random rest-to-rest moves between
// feasible poses of the paper's rig (seed 1, velocity scaling off so that only the leg limits bound the
// motion), as fast as allowed, second order and with jerk limits 2, 5, 20 m/s^3. For each move the
// arrival time (first row at rest on the target) against the lower bound of the same limits: the
// one-dimensional minimum time of the slowest leg (double-S over its length change; for the second
// order the same with an unbounded jerk). Every row is judged by the checker.
TEST(JerkPlanner, DISABLED_TimeCostAgainstTheSlowestLegLowerBound) {
  PlannerConfig second_config = planner_rig().planner_config;
  second_config.velocity_scaling = VelocityScaling::kNone;
  const LegLimits& lim = planner_rig().kinematics.limits();
  std::mt19937_64 rng(1);
  std::vector<std::pair<Pose, Pose>> moves;
  while (moves.size() < 40) {
    const Pose from = test::random_feasible_pose(rng, planner_rig().kinematics);
    const Pose to = test::random_feasible_pose(rng, planner_rig().kinematics);
    const Planner probe(planner_rig().kinematics, &planner_rig().map, planner_rig().regulation, second_config);
    if (probe.validate_move({to, 0.0, 1}, from).ok()) moves.emplace_back(from, to);
  }
  std::vector<double> second_order_time(moves.size());
  for (const double jerk : {0.0, 2.0, 5.0, 20.0}) {
    test::JerkLimitedRig j = jerk_limited_rig(jerk > 0 ? jerk : 1.0);
    j.config.velocity_scaling = VelocityScaling::kNone;
    const Kinematics& kin = jerk > 0 ? j.kinematics : planner_rig().kinematics;
    Planner p(kin, &planner_rig().map, planner_rig().regulation, jerk > 0 ? j.config : second_config);
    double sum_ratio = 0, worst_ratio = 0, sum_vs_second = 0, worst_vs_second = 0;
    double worst_v = 0, worst_a = 0, worst_j = 0;
    std::uint64_t flagged = 0;
    for (std::size_t m = 0; m < moves.size(); ++m) {
      ASSERT_TRUE(p.reset(moves[m].first));
      test::MotionChecker check(p);
      p.submit(p.validate_move({moves[m].second, 0.0, 1}, moves[m].first).value);
      const RunResult r = run_until(p, check, Status::kFinished, 50000);
      ASSERT_EQ(r.why, "") << "J " << jerk << " move " << m;
      const double arrival = r.rows * p.config().ts;
      LegVector l0, l1;
      kin.inverse(moves[m].first, l0);
      kin.inverse(moves[m].second, l1);
      double bound = 0;
      for (int i = 0; i < 6; ++i) {
        const double d = std::abs(l1[i] - l0[i]);
        if (d > 0) bound = std::max(bound, test::double_s(d, lim.velocity, lim.acceleration, jerk > 0 ? jerk : 1e12).total());
      }
      const double ratio = arrival / bound;
      sum_ratio += ratio;
      worst_ratio = std::max(worst_ratio, ratio);
      if (jerk == 0) {
        second_order_time[m] = arrival;
      } else {
        sum_vs_second += arrival / second_order_time[m];
        worst_vs_second = std::max(worst_vs_second, arrival / second_order_time[m]);
      }
      worst_v = std::max(worst_v, check.stats().worst_velocity_ratio);
      worst_a = std::max(worst_a, check.stats().worst_acceleration_ratio);
      worst_j = std::max(worst_j, check.stats().worst_jerk_ratio);
      flagged += check.stats().flagged;
    }
    const double n = static_cast<double>(moves.size());
    std::printf("%s: arrival / slowest-leg lower bound mean %.3f max %.4f", jerk > 0 ? ("J " + std::to_string(static_cast<int>(jerk)) + " m/s^3").c_str() : "second order", sum_ratio / n, worst_ratio);
    if (jerk > 0) std::printf("; / second order mean %.3f max %.4f", sum_vs_second / n, worst_vs_second);
    std::printf("; worst |v| %.4f |a| %.4f |j| %.4f of the limits; %llu flagged rows\n", worst_v, worst_a, worst_j,
                static_cast<unsigned long long>(flagged));
  }
}

}  // namespace
}  // namespace stewart::planner
