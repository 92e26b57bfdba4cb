// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Property tests on the paper's rig (count and seed from argv, see tests/support/property_args.hpp):
// --count random streams and --count random move / retarget chains, every cycle judged by
// test::MotionChecker from the commanded leg lengths alone (finite differences; flags of infeasible
// cycles checked for legitimacy), every plan run until it is at rest.
//
// Streams: both modes; 10-1000 Hz; 0.1-10x the leg velocity limit; sums of sines in random pose
// directions (so direction reversals); timestamp and arrival jitter; gaps; bursts (several samples
// arriving in one cycle); samples far outside the workspace; started from rest or (follow) while a move
// runs; ended by end_stream() (the plan must end exactly on the last accepted sample), cut off (samples
// just stop) or by request_stop(). Chains: 1-8 targets anywhere in the workspace, retargets every few
// cycles or every few hundred, durations 0 or 0.3-3 s; the last one runs to the end and must arrive
// exactly. A share of the chains (kJerkShare) runs with a random leg jerk limit (log-uniform in
// [kJerkMin, kJerkMax] m/s^3, PlannerConfig::jerk_limited_moves): the checker then also judges the
// third differences of the commanded lengths, the velocity and acceleration on flagged rows too, and
// the end at rest with zero acceleration. The same share of the follow and of the path-mode streams
// runs with a random jerk limit (PlannerConfig::jerk_path_streams, the default; with
// PLANNER_JERK_PATH_STREAMS=0 the path-mode streams have none, as a planner without the option). Both blend
// (PlannerConfig::jerk_blends, the default); with PLANNER_JERK_BLENDS=0 the jerk-limited chains run without the blends (retargets
// stop first) and no stream has a jerk limit. Each case draws from its own generator (seed, case), so a failure names both:
//   test_planner_property --count=N+1 --seed=S --gtest_filter=... with PLANNER_CASE=N replays case N.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "planner/motion_checker.hpp"
#include "planner/planner_fixture.hpp"
#include "support/property_args.hpp"

namespace stewart::planner {
namespace {

// Chains with a random jerk limit: this share of the cases, limits log-uniform in [min, max] [m/s^3].
constexpr double kJerkShare = 0.4;
constexpr double kJerkMin = 0.5;
constexpr double kJerkMax = 50.0;

struct Totals {
  std::uint64_t cases = 0, cycles = 0, flagged = 0, flagged_over = 0, refused = 0, dropped = 0, clipped = 0;
  std::uint64_t retargets = 0, arrivals = 0, length_guarded = 0;
  std::uint64_t deferred = 0, flagged_jerk_over = 0, relaxed = 0, relaxed_flagged = 0, relaxed_avoidable = 0;
  std::uint64_t failed = 0;  // cases that broke the invariant (each reported as it fails)
  double worst_v = 0, worst_a = 0, worst_flagged_a = 0, worst_j = -1;
  double worst_outside = -1;  // streams: worst excess over the envelope of the poses asked for [m]
  void add(const test::MotionStats& m, const PlannerCounters& k) {
    cycles += m.rows;
    flagged += m.flagged;
    flagged_over += m.flagged_over;
    worst_v = std::max(worst_v, m.worst_velocity_ratio);
    worst_a = std::max(worst_a, m.worst_unflagged_acceleration_ratio);
    if (m.flagged_over > 0) worst_flagged_a = std::max(worst_flagged_a, m.worst_acceleration_ratio);
    refused += k.rejected_samples;
    dropped += k.dropped_samples;
    clipped += k.clipped_samples;
    retargets += k.retargets;
    deferred += k.deferred_moves;
    length_guarded += k.length_guard_cycles;
    flagged_jerk_over += m.flagged_jerk_over;
    relaxed += m.relaxed;
    relaxed_flagged += m.relaxed_flagged;
    relaxed_avoidable += m.relaxed_avoidable;
  }
  void add_jerk(const test::MotionStats& m) { worst_j = std::max(worst_j, m.worst_unflagged_jerk_ratio); }
  void print(const char* what) const {
    std::printf(
        "%s: %llu cases, %llu cycles, worst |v|/limit %.6f, worst unflagged |a|/limit %.6f, %llu flagged "
        "infeasible (%llu above the limit, worst %.3f), %llu length-guarded cycles, %llu retargets, "
        "%llu arrivals, samples: %llu refused, %llu dropped, %llu clipped; %llu failed cases\n",
        what, static_cast<unsigned long long>(cases), static_cast<unsigned long long>(cycles), worst_v,
        worst_a, static_cast<unsigned long long>(flagged), static_cast<unsigned long long>(flagged_over),
        worst_flagged_a, static_cast<unsigned long long>(length_guarded),
        static_cast<unsigned long long>(retargets), static_cast<unsigned long long>(arrivals),
        static_cast<unsigned long long>(refused), static_cast<unsigned long long>(dropped),
        static_cast<unsigned long long>(clipped), static_cast<unsigned long long>(failed));
    if (worst_j >= 0)
      std::printf("%s with a jerk limit: worst unflagged |j|/limit %.6f, %llu flagged rows above it, %llu retargets "
                  "stopped first (all cases), %llu second-order steps (%llu flagged, %llu of them with a next "
                  "length within all three limits)\n",
                  what, worst_j, static_cast<unsigned long long>(flagged_jerk_over),
                  static_cast<unsigned long long>(deferred), static_cast<unsigned long long>(relaxed),
                  static_cast<unsigned long long>(relaxed_flagged), static_cast<unsigned long long>(relaxed_avoidable));
    if (worst_outside >= 0)
      std::printf("%s: worst excess over the envelope of the poses asked for %.3g m\n", what, worst_outside);
  }
};

// A stream's commanded pose stays within the per-coordinate envelope of the poses asked for (start and
// accepted samples) up to this much [m; angles count at kEnvelopeAngleRadius]. Path mode keeps it
// exactly (a B-spline lies in the hull of its control points). Follow mode keeps it in one axis
// (FollowHeaveStaysWithinTheSampleEnvelope: 1e-4 m), but a blend from a moving state towards a target
// off the current direction bulges sideways along the current velocity: up to 0.084 m on seed 20261213
// at 10^4 cases. The bound catches a wind-up (0.26 m before the follow braking rule). A follow stream
// that detours through the neutral pose (PlannerCounters::neutral_detours: the line to a sample left
// the stroke) owns the neutral pose's way too.
constexpr double kEnvelopeTolerance = 0.1;
// A failing case is reported and the run goes on (so that a full-count run lists its failures), up to
// this many failed cases.
constexpr std::uint64_t kMaxFailedCases = 20;
constexpr double kEnvelopeAngleRadius = 1.0;  // [m/rad]

// PLANNER_JERK_BLENDS=0: the jerk-limited chains without PlannerConfig::jerk_blends, and no follow
// stream with a jerk limit (the planner before the blends, for comparison).
bool jerk_blends_requested() {
  const char* v = std::getenv("PLANNER_JERK_BLENDS");
  return v == nullptr || std::string(v) != "0";
}

// Path-mode streams with a random jerk limit too, unless PLANNER_JERK_PATH_STREAMS=0.
bool jerk_path_streams_requested() {
  const char* v = std::getenv("PLANNER_JERK_PATH_STREAMS");
  return v == nullptr || std::string(v) != "0";
}

// PLANNER_MAX_ACCEL_EXCESS=x: a second-order path stream's flagged row on a path known since the speed
// last rose fails above x times the acceleration limit (default 1; MotionChecker::judge_braking_on_known_path).
double known_path_excess_allowed() {
  const char* v = std::getenv("PLANNER_MAX_ACCEL_EXCESS");
  return v != nullptr ? std::strtod(v, nullptr) : 1.0;
}

// Cases to run: all, or only PLANNER_CASE.
bool selected(std::uint64_t c) {
  const char* only = std::getenv("PLANNER_CASE");
  return only == nullptr || std::strtoull(only, nullptr, 10) == c;
}

std::mt19937_64 case_rng(std::uint64_t seed, std::uint64_t c, std::uint64_t kind) {
  std::seed_seq seq{seed, c, kind};
  return std::mt19937_64(seq);
}

double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo * std::pow(hi / lo, std::uniform_real_distribution<double>(0.0, 1.0)(rng));
}

// PLANNER_MAX_FLAGGED=N (replaying one case): the case fails with more than N rows flagged infeasible,
// so that a case whose flags a fix removed keeps them removed (flagged rows are allowed otherwise).
std::string flagged_over_cap(std::uint64_t flagged) {
  const char* cap = std::getenv("PLANNER_MAX_FLAGGED");
  if (cap == nullptr || flagged <= std::strtoull(cap, nullptr, 10)) return "";
  return std::to_string(flagged) + " rows flagged infeasible, PLANNER_MAX_FLAGGED=" + cap;
}

// PLANNER_TRACE=a: every row printed (PLANNER_TRACE set to anything else: the flagged cases listed).
bool trace_rows() {
  const char* v = std::getenv("PLANNER_TRACE");
  return v != nullptr && v[0] == 'a';
}

void trace_row(const char* where, int k, const PlannerOutput& out) {
  std::printf("  %s row %d %s path %u s %.9f / %.9f sdot %.6g sddot %.6g o %.6f a- %.4g a+ %.4g V+ %.6g vf %.6g "
              "j %.4g %.4g |v| %.4f |a| %.4f |j| %.4f guard %d relaxed %d infeasible %d\n",
              where, k, to_string(out.status), out.path_id, out.s, out.s_end, out.sdot, out.sddot, out.o,
              out.bounds.a_minus, out.bounds.a_plus, out.bounds.V_plus, out.v_filter, out.jerk_bounds.j_minus,
              out.jerk_bounds.j_plus, out.velocity_ratio, out.acceleration_ratio, out.jerk_ratio,
              out.length_guarded ? 1 : 0, out.jerk_relaxed ? 1 : 0, out.infeasible ? 1 : 0);
}

// Steps and judges until the planner is at rest in a resting status (or max_rows); two more rows must
// hold still. Returns "" or the first violation.
std::string run_to_rest(Planner& p, test::MotionChecker& check, int max_rows, PlannerOutput& out,
                        const std::function<void(const PlannerOutput&)>& each = {}) {
  for (int k = 0; k < max_rows; ++k) {
    p.step(out);
    if (each) each(out);
    if (trace_rows() && k < 200000) trace_row("rest", k, out);
    if (std::string why = check.add(out); !why.empty()) return "row " + std::to_string(k) + ": " + why;
    if (out.status == Status::kFinished || out.status == Status::kIdle ||
        out.status == Status::kStreamWaiting) {
      for (int j = 0; j < 2; ++j) {
        p.step(out);
        if (each) each(out);
        if (std::string why = check.add(out); !why.empty()) return "holding: " + why;
      }
      return check.ended_at_rest();
    }
  }
  return "not at rest after " + std::to_string(max_rows) + " rows (status " + to_string(out.status) + ")";
}

TEST(PlannerProperty, RandomStreamsStayWithinTheLimits) {
  const auto& args = test::property_args();
  const auto& rig = test::planner_rig();
  const Pose home = rig.kinematics.geometry().neutral_pose;
  const double v_leg = rig.kinematics.limits().velocity;
  Planner second_order(rig.kinematics, &rig.map, rig.regulation, rig.planner_config);
  const bool jerk_streams = jerk_blends_requested();
  Totals tot, second;  // all cases; those without a jerk limit
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (std::uint64_t c = 0; c < args.count; ++c) {
    if (!selected(c)) continue;
    std::mt19937_64 rng = case_rng(args.seed, c, 1);
    const StreamMode mode = u01(rng) < 0.5 ? StreamMode::kPath : StreamMode::kFollow;
    // A share of the follow streams (and of the path-mode ones when asked for) with a random jerk limit
    // (its own generator: the other cases stay those of the seed).
    std::mt19937_64 jerk_rng = case_rng(args.seed, c, 4);
    const bool jerk_mode = mode == StreamMode::kFollow || jerk_path_streams_requested();
    const double jerk = jerk_streams && jerk_mode && u01(jerk_rng) < kJerkShare
                            ? log_uniform(jerk_rng, kJerkMin, kJerkMax)
                            : 0.0;
    std::unique_ptr<test::JerkLimitedRig> jerk_rig;
    std::unique_ptr<Planner> jerk_planner;
    if (jerk > 0) {
      jerk_rig = std::make_unique<test::JerkLimitedRig>(test::jerk_limited_rig(jerk));
      jerk_rig->config.jerk_path_streams = mode == StreamMode::kPath;
      jerk_planner = std::make_unique<Planner>(jerk_rig->kinematics, &rig.map, rig.regulation, jerk_rig->config);
    }
    Planner& p = jerk > 0 ? *jerk_planner : second_order;
    const double rate = log_uniform(rng, 10.0, 1000.0);
    const double factor = log_uniform(rng, 0.1, 10.0);
    const double seconds = 0.1 + 1.4 * u01(rng);
    const double jitter = u01(rng) < 0.3 ? 0.3 * u01(rng) / rate : 0.0;  // of the sample period
    const int ending = static_cast<int>(3 * u01(rng));                   // 0 closed, 1 cut off, 2 stopped
    const bool start_moving = mode == StreamMode::kFollow && u01(rng) < 0.3;
    Pose start = home;
    if (u01(rng) < 0.5) start = test::random_pose(rng, home);
    if (!p.check_pose(start).empty()) start = home;
    ASSERT_TRUE(p.reset(start));
    test::MotionChecker check(p);
    check.judge_braking_on_known_path(mode == StreamMode::kPath && jerk == 0, known_path_excess_allowed());
    // Sum of 1-3 sines in random pose directions, peak pose speed about factor * v_leg.
    const int terms = 1 + static_cast<int>(3 * u01(rng));
    std::vector<Vec6> dir(terms);
    std::vector<double> w(terms), phase(terms), amp(terms);
    for (int j = 0; j < terms; ++j) {
      for (int k = 0; k < 6; ++k) dir[j][k] = test::unit(rng) * (k < 3 ? 1.0 : 0.3);
      dir[j] /= dir[j].norm();
      w[j] = log_uniform(rng, 0.5, 15.0);
      phase[j] = 6.283 * u01(rng);
      amp[j] = std::min(
          0.25, factor * v_leg / terms / w[j]);  // [m]: large amplitudes go outside (clipped / refused)
    }
    auto pose_at = [&](double t) {
      Pose x = start;
      for (int j = 0; j < terms; ++j)
        x += amp[j] * (std::sin(w[j] * t + phase[j]) - std::sin(phase[j])) * dir[j];
      return x;
    };
    // Samples with their arrival times: jitter, gaps, bursts, outside poses.
    struct Arrival {
      double at;
      StreamSample sample;
    };
    std::vector<Arrival> arrivals;
    double t = 0, hold_until = -1;
    const double period = 1.0 / rate;
    for (int i = 0; t < seconds; ++i, t += period) {
      if (u01(rng) < 0.002 * 1000 / rate) t += 0.05 + 0.5 * u01(rng);  // a gap
      if (u01(rng) < 0.003 * 1000 / rate)
        hold_until = t + 0.02 + 0.1 * u01(rng);  // a burst: held back, then all at once
      StreamSample s{t + jitter * test::unit(rng), pose_at(t)};
      if (!arrivals.empty() && s.time <= arrivals.back().sample.time)
        s.time = arrivals.back().sample.time + 1e-6;
      if (u01(rng) < 0.01)
        s.pose[static_cast<int>(6 * u01(rng))] += (u01(rng) < 0.5 ? -1.0 : 1.0) * 2.0;  // far outside
      const double at = std::max(t + jitter * u01(rng), hold_until);
      arrivals.push_back({at, s});
    }
    PlannerOutput out;
    std::string why;
    int rows = 0;
    // The envelope of the poses asked for: the start pose and every accepted sample, per coordinate
    // (follow mode: the clipped pose). A stream started while a move runs also owns the move's way.
    Pose lo = start, hi = start;
    double worst_outside = 0;
    const Pose neutral_pose = rig.kinematics.geometry().neutral_pose;
    auto judge_envelope = [&](const PlannerOutput& row) {
      if (start_moving) return;
      if (p.counters().neutral_detours > 0) {  // a follow detour through the neutral pose owns its way too
        lo = lo.cwiseMin(neutral_pose);
        hi = hi.cwiseMax(neutral_pose);
      }
      for (int k = 0; k < 6; ++k) {
        const double weight = k < 3 ? 1.0 : kEnvelopeAngleRadius;
        const double e = std::max(weight * (row.pose[k] - hi[k]), weight * (lo[k] - row.pose[k]));
        worst_outside = std::max(worst_outside, e);
      }
    };
    if (start_moving) {  // a move runs when the stream starts
      const auto m = p.validate_move({test::random_pose(rng, home), 0.0, 1}, start);
      if (m.ok()) p.submit(m.value);
      const int lead = 5 + static_cast<int>(200 * u01(rng));
      for (; rows < lead && why.empty(); ++rows) {
        p.step(out);
        why = check.add(out);
      }
    }
    const double t0 = rows * rig.planner_config.ts;
    const double stop_at = ending == 2 ? t0 + seconds * u01(rng) : 1e9;
    std::size_t next = 0;
    Pose last_accepted = Pose::Zero();
    bool any_accepted = false, stopped = false;
    const double run_for = arrivals.empty() ? 0.0 : arrivals.back().at;
    for (; why.empty() && rows * rig.planner_config.ts < t0 + run_for + 1e-9; ++rows) {
      const double now = rows * rig.planner_config.ts - t0;
      while (!stopped && next < arrivals.size() && arrivals[next].at <= now + 1e-9) {
        const auto checked = p.validate_sample(arrivals[next++].sample, mode);
        if (checked.ok() && p.push_sample(checked.value) == SampleResult::kAccepted) {
          last_accepted = checked.value.sample().pose;
          any_accepted = true;
          lo = lo.cwiseMin(last_accepted);
          hi = hi.cwiseMax(last_accepted);
        }
      }
      if (!stopped && rows * rig.planner_config.ts >= stop_at) {
        p.request_stop();
        stopped = true;
      }
      p.step(out);
      why = check.add(out);
      judge_envelope(out);
      if (trace_rows() || (out.infeasible && std::getenv("PLANNER_TRACE") != nullptr)) trace_row("stream", rows, out);
    }
    if (why.empty() && ending == 0) p.end_stream();
    if (why.empty() && ending == 2 && !stopped) p.request_stop();
    if (why.empty()) why = run_to_rest(p, check, 200000, out, judge_envelope);
    if (why.empty() && ending == 1 && mode == StreamMode::kFollow && any_accepted) {
      // cut off: follow mode heads for the last sample and ends there after the silence
      for (int k = 0; k < 2000 && why.empty() && out.status != Status::kFinished; ++k) {
        p.step(out);
        why = check.add(out);
        judge_envelope(out);
      }
      if (why.empty() && out.status != Status::kFinished) why = "follow stream did not end after the silence";
    }
    const bool must_end_on_sample =
        any_accepted && !stopped && ending != 2 && (ending == 0 || mode == StreamMode::kFollow);
    if (why.empty() && must_end_on_sample && (out.pose - last_accepted).cwiseAbs().maxCoeff() > 1e-9) {
      why = "ended " + std::to_string((out.pose - last_accepted).cwiseAbs().maxCoeff()) +
            " away from the last accepted sample (status " + to_string(out.status) + ")";
    }
    if (why.empty() && worst_outside > kEnvelopeTolerance) {
      why = "the commanded pose left the envelope of the poses asked for by " + std::to_string(worst_outside);
    }
    tot.worst_outside = std::max(tot.worst_outside, worst_outside);
    if (why.empty()) why = flagged_over_cap(check.stats().flagged);
    EXPECT_EQ(why, "") << "seed " << args.seed << " case " << c << ": " << to_string(mode) << " stream, "
                       << rate << " Hz, " << factor << "x, " << seconds << " s, jitter " << jitter
                       << " s, ending " << ending << (start_moving ? ", started while moving" : "")
                       << (jerk > 0 ? ", jerk limit " + std::to_string(jerk) + " m/s^3" : std::string());
    ++tot.cases;
    if (!why.empty() && ++tot.failed >= kMaxFailedCases) break;
    tot.add(check.stats(), p.counters());
    if (jerk > 0) tot.add_jerk(check.stats());
    if (jerk == 0) {
      ++second.cases;
      second.add(check.stats(), p.counters());
    }
    if (std::getenv("PLANNER_TRACE") != nullptr && check.stats().flagged > 0) {
      std::printf("case %llu: %s %.0f Hz %.2fx ending %d%s, jerk limit %g: %llu flagged, worst %.3f\n",
                  static_cast<unsigned long long>(c), to_string(mode), rate, factor, ending,
                  start_moving ? " started moving" : "", jerk,
                  static_cast<unsigned long long>(check.stats().flagged),
                  check.stats().worst_acceleration_ratio);
    }
  }
  tot.print("streams");
  second.print("streams without a jerk limit");
  if (std::getenv("PLANNER_CASE") != nullptr) {
    EXPECT_EQ(tot.cases, 1u) << "PLANNER_CASE names no case below --count";
  }
}

TEST(PlannerProperty, RandomMoveChainsStayWithinTheLimits) {
  const auto& args = test::property_args();
  const auto& rig = test::planner_rig();
  const Pose home = rig.kinematics.geometry().neutral_pose;
  Planner second_order(rig.kinematics, &rig.map, rig.regulation, rig.planner_config);
  Totals tot, second;  // all cases; those without a jerk limit
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (std::uint64_t c = 0; c < args.count; ++c) {
    if (!selected(c)) continue;
    std::mt19937_64 rng = case_rng(args.seed, c, 2);
    // (drawn from their own generator, so that the second-order cases stay those of the seed)
    std::mt19937_64 jerk_rng = case_rng(args.seed, c, 3);
    const double jerk = u01(jerk_rng) < kJerkShare ? log_uniform(jerk_rng, kJerkMin, kJerkMax) : 0.0;
    std::unique_ptr<test::JerkLimitedRig> jerk_rig;
    std::unique_ptr<Planner> jerk_planner;
    if (jerk > 0) {
      jerk_rig = std::make_unique<test::JerkLimitedRig>(test::jerk_limited_rig(jerk));
      jerk_rig->config.jerk_blends = jerk_blends_requested();
      jerk_planner =
          std::make_unique<Planner>(jerk_rig->kinematics, &rig.map, rig.regulation, jerk_rig->config);
    }
    Planner& p = jerk > 0 ? *jerk_planner : second_order;
    ASSERT_TRUE(p.reset(home));
    test::MotionChecker check(p);
    const int targets = 1 + static_cast<int>(8 * u01(rng));
    const bool rapid = u01(rng) < 0.3;  // retargets every 1-5 cycles
    PlannerOutput out;
    std::string why;
    Pose last = home;
    p.step(out);
    why = check.add(out);
    for (int t = 0; t < targets && why.empty(); ++t) {
      Pose target = test::random_pose(rng, home);
      if (u01(rng) < 0.5) {  // near the current pose
        target = out.pose;
        const double scale = 0.005 + 0.3 * u01(rng);
        for (int k = 0; k < 3; ++k) target[k] += scale * test::unit(rng);
        for (int k = 3; k < 6; ++k) target[k] += 0.3 * scale * test::unit(rng);
      }
      const double duration = u01(rng) < 0.3 ? 0.3 + 2.7 * u01(rng) : 0.0;
      const auto m = p.validate_move({target, duration, static_cast<std::uint64_t>(t + 1)}, out.pose);
      if (m.ok()) {
        p.submit(m.value);
        last = target;
      }
      if (t + 1 == targets) break;
      const int gap = rapid ? 1 + static_cast<int>(5 * u01(rng)) : 1 + static_cast<int>(600 * u01(rng));
      for (int k = 0; k < gap && why.empty(); ++k) {
        p.step(out);
        if (trace_rows()) trace_row("gap", k, out);
        why = check.add(out);
      }
    }
    if (why.empty()) why = run_to_rest(p, check, 200000, out);
    // (a target validated from the last commanded pose can still be refused at adoption a cycle later)
    if (why.empty() && out.status == Status::kFinished && p.counters().rejected_moves == 0 &&
        (out.pose - last).cwiseAbs().maxCoeff() > 1e-9) {
      why = "did not arrive at its last target";
    }
    if (why.empty() && out.status != Status::kFinished && out.status != Status::kIdle)
      why = "ended " + std::string(to_string(out.status));
    if (why.empty()) why = flagged_over_cap(check.stats().flagged);
    EXPECT_EQ(why, "") << "seed " << args.seed << " case " << c << ": chain of " << targets
                       << (rapid ? " rapid" : "") << " targets"
                       << (jerk > 0 ? ", jerk limit " + std::to_string(jerk) + " m/s^3" : std::string());
    ++tot.cases;
    if (!why.empty() && ++tot.failed >= kMaxFailedCases) break;
    if (out.status == Status::kFinished) ++tot.arrivals;
    tot.add(check.stats(), p.counters());
    if (jerk > 0) tot.add_jerk(check.stats());
    if (jerk == 0) {
      ++second.cases;
      if (out.status == Status::kFinished) ++second.arrivals;
      second.add(check.stats(), p.counters());
    }
    if (std::getenv("PLANNER_TRACE") != nullptr && check.stats().flagged > 0) {
      std::printf("case %llu: chain of %d%s, jerk limit %g: %llu flagged, worst |a| %.3f, |j| %.3f\n",
                  static_cast<unsigned long long>(c), targets, rapid ? " rapid" : "", jerk,
                  static_cast<unsigned long long>(check.stats().flagged), check.stats().worst_acceleration_ratio,
                  check.stats().worst_jerk_ratio);
    }
  }
  tot.print("move chains");
  second.print("move chains without a jerk limit");
  if (std::getenv("PLANNER_CASE") != nullptr) {
    EXPECT_EQ(tot.cases, 1u) << "PLANNER_CASE names no case below --count";
  }
  if (args.count >= 100 && std::getenv("PLANNER_CASE") == nullptr) {  // the generator's mix, over many cases
    EXPECT_GT(tot.retargets, args.count / 4);
  }
}

}  // namespace
}  // namespace stewart::planner

STEWART_PROPERTY_MAIN()
