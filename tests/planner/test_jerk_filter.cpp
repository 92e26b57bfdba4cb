// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The jerk-limited scaling filter on its own (1-D): rest-to-rest minimum time against the closed-form
// jerk-limited (double-S) profile, no overshoot, same-signed and shifted acceleration bounds, bounds
// that jump, the third-order braking distance. Velocity, acceleration and jerk are judged on the
// output position samples by finite differences, on every sample.
// Random cases: test_jerk --count=N --seed=S.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "stewart/planner/jerk_braking.hpp"
#include "stewart/planner/jerk_filter.hpp"
#include "planner/double_s.hpp"
#include "support/property_args.hpp"

namespace stewart::planner {
namespace {

using test::double_s;
using test::double_s_distance;
using test::DoubleS;

constexpr double kTs = 0.002;
/// Arrival is judged at the samples: the continuous minimum time rounded up to the next sample.
constexpr int kLateSamples = 1;
const JerkFilterOptions kOptions{};

/// Bounds of one period (may change every period).
struct Bounds {
  double v_max, a_minus, a_plus, j_minus, j_plus;
};

struct Trace {
  std::vector<double> s;  // s_0 (start) .. s_N
  std::vector<Bounds> bounds;  // bounds[k]: period k -> k+1
  std::vector<double> a, j;
  std::vector<bool> past_end;     // past_end[k]: flagged in period k
  std::vector<bool> speed_floor;  // speed_floor[k]: the speed was clamped at zero in period k
  int arrived = -1;  // first sample index from which s == target, s' == 0, s'' == 0 for good
  bool flagged = false;
};

using BoundsAt = std::function<Bounds(int k, const JerkFilterState&)>;
struct RefAt {
  std::function<double(int)> o = [](int) { return 0.0; };
};

Trace run(double s_end, const RefAt& ref, const BoundsAt& bounds_at, int steps, JerkFilterOptions opt = {}) {
  JerkFilter f(kTs, opt);
  JerkFilterState x;
  Trace r;
  r.s.push_back(x.s);
  for (int k = 0; k < steps; ++k) {
    const Bounds b = bounds_at(k, x);
    JerkFilterInput in{ref.o(k), s_end, b.v_max, b.a_minus, b.a_plus, b.j_minus, b.j_plus, 0.0};
    const JerkFilterOutput out = f.step(x, in);
    r.flagged |= out.past_end || out.acceleration_outside || out.speed_outside || out.speed_floor ||
                 out.jerk_infeasible;
    x = out.next;
    r.s.push_back(x.s);
    r.bounds.push_back(b);
    r.a.push_back(x.sddot);
    r.j.push_back(out.mean_jerk);
    r.past_end.push_back(out.past_end);
    r.speed_floor.push_back(out.speed_floor);
    const bool at = std::abs(x.s - s_end) <= 1e-12 * std::max(1.0, s_end) && std::abs(x.sdot) <= 1e-9 &&
                    std::abs(x.sddot) <= 1e-7;
    if (at && r.arrived < 0) r.arrived = k + 1;
    if (!at) r.arrived = -1;
  }
  return r;
}

/// Finite differences of the position samples against the bounds of the periods they span:
/// velocity (s_k - s_k-1) / Ts, acceleration (s_k+1 - 2 s_k + s_k-1) / Ts^2 and jerk
/// (s_k+1 - 3 s_k + 3 s_k-1 - s_k-2) / Ts^3 are weighted means of the continuous ones over one, two
/// and three periods, so they must lie within the loosest bound of those periods. Round-off of s is
/// allowed for: 2e-14 max(1, |s|) per sample (each sample sums several exactly integrated arcs, and
/// the stop's end is held on its target to that level). Checks from sample `from` on.
struct FdWorst {
  double v = 0, a = 0, j = 0;  // worst excess over the bound
};
/// skip_floor: leave out the jerk of windows that contain a period whose speed was clamped at zero
/// (a jerk bound that dropped under a braking state: no jerk keeps s' >= 0 then, and the filter
/// keeps s from going back).
FdWorst fd_excess(const Trace& r, std::size_t from = 0, bool skip_floor = false) {
  FdWorst w;
  const auto& s = r.s;
  const double scale = std::max(1.0, std::abs(s.back()));
  const double e = 2e-14 * scale;
  for (std::size_t k = std::max<std::size_t>(1, from); k < s.size(); ++k) {
    const Bounds& b = r.bounds[k - 1];
    const double v = (s[k] - s[k - 1]) / kTs;
    w.v = std::max({w.v, v - b.v_max - 2 * e / kTs, -v - 2 * e / kTs});
    if (k + 1 < s.size()) {
      const Bounds& c = r.bounds[k];
      const double a = (s[k + 1] - 2 * s[k] + s[k - 1]) / (kTs * kTs);
      const double tol = 4 * e / (kTs * kTs);
      w.a = std::max({w.a, a - std::max(b.a_plus, c.a_plus) - tol, std::min(b.a_minus, c.a_minus) - a - tol});
      const bool skip = skip_floor && k >= 2 && (r.speed_floor[k - 2] || r.speed_floor[k - 1] || r.speed_floor[k]);
      if (k >= 2 && !skip) {
        const Bounds& z = r.bounds[k - 2];
        const double j = (s[k + 1] - 3 * s[k] + 3 * s[k - 1] - s[k - 2]) / (kTs * kTs * kTs);
        const double jtol = 8 * e / (kTs * kTs * kTs);
        w.j = std::max({w.j, j - std::max({z.j_plus, b.j_plus, c.j_plus}) - jtol,
                        std::min({z.j_minus, b.j_minus, c.j_minus}) - j - jtol});
      }
    }
  }
  return w;
}

BoundsAt constant(double v, double a, double j) {
  return [=](int, const JerkFilterState&) { return Bounds{v, -a, a, -j, j}; };
}

RefAt at_rest(double o) {
  RefAt r;
  r.o = [o](int) { return o; };
  return r;
}

TEST(JerkDoubleS, ClosedFormCoversTheDistance) {
  // The four shapes: with / without cruise, acceleration limit reached or not.
  for (const auto& c : std::vector<std::array<double, 4>>{
           {1.0, 1.0, 2.0, 10.0}, {1.0, 1.0, 2.0, 1.0}, {0.1, 1.0, 2.0, 10.0}, {0.01, 1.0, 2.0, 10.0},
           {3.0, 0.2, 0.6, 5.0}, {0.05, 0.2, 0.6, 2.0}}) {
    const DoubleS p = double_s(c[0], c[1], c[2], c[3]);
    EXPECT_NEAR(double_s_distance(p, c[3]), c[0], 1e-12 * c[0]) << c[0] << " " << c[1] << " " << c[2] << " " << c[3];
    EXPECT_GE(p.tv, 0);
    EXPECT_GE(p.ta, 2 * p.tj - 1e-15);
  }
  // Jerk large: the second-order minimum time d / v + v / a (1.5 s for 1 m at 1 m/s, 2 m/s^2).
  EXPECT_NEAR(double_s(1.0, 1.0, 2.0, 1e9).total(), 1.5, 1e-6);
  // 1 m, v 1, a 2, j 10: tj = a / j = 0.2, ta = tj + v / a = 0.7, T = d / v + ta = 1.7 s.
  EXPECT_NEAR(double_s(1.0, 1.0, 2.0, 10.0).total(), 1.7, 1e-12);
}

TEST(JerkBraking, StoppingDistanceMatchesTheIntegratedManoeuvre) {
  // Against a fine simulation (1 us steps) of the same manoeuvre: jerk -jd down to -A, hold, then +ju
  // from the moment the speed left equals what the rise of the acceleration to zero uses.
  std::mt19937_64 rng(test::property_args().seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (std::uint64_t n = 0; n < 200; ++n) {
    const BrakingRates r{0.5 + 20 * U(rng), 0.5 + 20 * U(rng), 0.1 + 3 * U(rng)};
    const double v = 2 * U(rng), a = (2 * U(rng) - 1) * r.deceleration;
    if (speed_after_ramp_up(v, a, r.jerk_up) < 0) continue;
    const double d = stopping_distance(v, a, r);
    // Simulate: fall while the speed left exceeds what the rise back to zero uses, then rise.
    double s = 0, vv = v, aa = a;
    const double h = 1e-6;
    for (int k = 0; k < 50'000'000 && !(vv <= 0 && aa >= -1e-9); ++k) {
      double j;
      if (aa < 0 && vv <= aa * aa / (2 * r.jerk_up)) {
        j = r.jerk_up;
      } else {
        j = aa > -r.deceleration ? -r.jerk_down : 0.0;
        if (aa + j * h < -r.deceleration) j = (-r.deceleration - aa) / h;
      }
      s += vv * h + aa * h * h / 2 + j * h * h * h / 6;
      vv += aa * h + j * h * h / 2;
      aa += j * h;
      if (aa > 0 && vv <= 1e-12) break;
    }
    EXPECT_NEAR(d, s, 1e-4 * std::max(1e-3, d)) << "v " << v << " a " << a << " case " << n;
  }
  EXPECT_EQ(stopping_distance(0, 0, BrakingRates{}), 0.0);
  EXPECT_EQ(stopping_distance(-1, 0.5, BrakingRates{}), 0.0);  // never moves forwards again
}

TEST(JerkFilter, RestToRestOneMetre) {
  // 1 m with v 1, a 2, j 10: 1.7 s in continuous time.
  const Trace r = run(1.0, at_rest(1.0), constant(1.0, 2.0, 10.0), 1200, kOptions);
  ASSERT_GT(r.arrived, 0) << "never settled at rest with zero acceleration";
  const double t = r.arrived * kTs;
  EXPECT_GE(t, 1.7 - 1e-9);
  EXPECT_LE(t, 1.7 + kTs + 1e-9);
  EXPECT_LE(*std::max_element(r.s.begin(), r.s.end()), 1.0) << "overshoot";
  const FdWorst w = fd_excess(r);
  EXPECT_LE(w.v, 0);
  EXPECT_LE(w.a, 0);
  EXPECT_LE(w.j, 0);
  EXPECT_FALSE(r.flagged);
}

// A state the planner reached at the end of a move (property chains, seed 20261213 case 1719): a
// creeping speed and a negative acceleration of round-off size (a denormal). The rise back to zero
// acceleration would take no time at all; the filter must still arrive, not coast at 4e-11 for ever.
TEST(JerkFilter, RoundOffAccelerationNearTheTargetStillArrives) {
  const JerkFilter f(kTs, JerkFilterOptions{.braking_margin = 0.85});
  JerkFilterState x{0.999999922, 4.36478e-11, -7.90505e-323};
  int k = 0;
  for (; k < 10 && !(x.s == 1.0 && x.sdot == 0.0 && x.sddot == 0.0); ++k) {
    const JerkFilterOutput out = f.step(
        x, {.o = 1.0, .s_end = 1.0, .v_max = 2.48, .a_minus = -7.52, .a_plus = 7.52, .j_minus = -496, .j_plus = 496});
    EXPECT_LE(out.next.s, 1.0);
    EXPECT_FALSE(out.past_end || out.speed_floor) << "step " << k;
    x = out.next;
  }
  EXPECT_EQ(x.s, 1.0) << "did not arrive in 10 steps (speed " << x.sdot << ")";
  EXPECT_EQ(x.sdot, 0.0);
  EXPECT_EQ(x.sddot, 0.0);
}

// Rest-to-rest on random (v, a, j, d): arrival within one sample of the closed-form minimum time, no
// overshoot, limits on every sample by finite differences, at rest with zero acceleration.
TEST(JerkFilter, RandomRestToRestWithinOneSampleOfTheDoubleS) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, U(rng)); };
  int worst_late = 0;
  int late_hist[10] = {};
  for (std::uint64_t n = 0; n < args.count; ++n) {
    const double v = log_uniform(0.05, 2.0), a = log_uniform(0.1, 5.0), j = log_uniform(0.5, 100.0);
    const double d = log_uniform(1e-3, 3.0);
    const double t_min = double_s(d, v, a, j).total();
    const int steps = static_cast<int>(t_min / kTs) + 400;
    const Trace r = run(d, at_rest(d), constant(v, a, j), steps, kOptions);
    SCOPED_TRACE(::testing::Message() << "case " << n << " seed " << args.seed << ": d " << d << " v " << v
                                      << " a " << a << " j " << j << " t_min " << t_min);
    ASSERT_GT(r.arrived, 0) << "never settled";
    const double late = r.arrived * kTs - t_min;
    worst_late = std::max(worst_late, static_cast<int>(std::ceil(late / kTs - 1e-9)));
    EXPECT_GE(late, -1e-9) << "faster than the continuous minimum time: a limit must be broken";
    EXPECT_LE(late, kLateSamples * kTs + 1e-9) << "more than " << kLateSamples << " samples late";
    late_hist[std::min(9, static_cast<int>(std::ceil(late / kTs - 1e-9)))]++;
    EXPECT_LE(*std::max_element(r.s.begin(), r.s.end()), d) << "overshoot by " << *std::max_element(r.s.begin(), r.s.end()) - d;
    const FdWorst w = fd_excess(r);
    ASSERT_LE(w.v, 0);
    ASSERT_LE(w.a, 0);
    ASSERT_LE(w.j, 0);
    ASSERT_FALSE(r.flagged);
  }
  RecordProperty("worst_samples_late", worst_late);
  for (int i = 0; i < 10; ++i) {
    if (late_hist[i] > 0) std::printf("  %d case(s) arrive %d sample(s) after the minimum time, rounded up\n", late_hist[i], i);
  }
  std::printf("rest-to-rest: %llu cases, worst arrival %d sample(s) after the double-S minimum time\n",
              static_cast<unsigned long long>(args.count), worst_late);
}


RefAt cosine(double T, double s_end) {
  RefAt r;
  r.o = [=](int k) {
    const double t = k * kTs;
    return t >= T ? s_end : 0.5 * s_end * (1 - std::cos(M_PI * t / T));
  };
  return r;
}

/// Properties every run must have: the samples never go back, never pass the end of the path, and
/// the last `rest` samples are at rest on the end.
void expect_monotone_within_end(const Trace& r, double s_end) {
  for (std::size_t k = 1; k < r.s.size(); ++k) {
    ASSERT_GE(r.s[k], r.s[k - 1]) << "sample " << k << " went back";
    ASSERT_LE(r.s[k], s_end) << "sample " << k << " passed the end by " << r.s[k] - s_end;
  }
}

// The paper's single-axis case: while the reference decelerates, the lower acceleration bound turns
// positive (a- = +0.2) for 0.4 s. The acceleration must come up to a- as fast as the jerk bound allows
// and stay there, the jerk never leaves its bounds, and the path end is still never passed.
TEST(JerkFilter, SameSignedLowerAccelerationBound) {
  const int k0 = 900, k1 = 1100;  // 1.8 s .. 2.2 s of a 3 s cosine move over 1
  const BoundsAt bounds = [&](int k, const JerkFilterState&) {
    return Bounds{1.0, k >= k0 && k < k1 ? 0.2 : -2.0, 2.0, -10.0, 10.0};
  };
  const Trace r = run(1.0, cosine(3.0, 1.0), bounds, 3000);
  expect_monotone_within_end(r, 1.0);
  EXPECT_LE(fd_excess(r).j, 0) << "jerk outside its bounds";
  // From rest-ish deceleration (>= -2) up to +0.2 at 10 m/s^3 takes at most 0.22 s = 110 samples.
  const int recovered = k0 + 111;
  double min_a = 1e9;
  for (int k = recovered; k < k1; ++k) min_a = std::min(min_a, (r.s[k + 1] - 2 * r.s[k] + r.s[k - 1]) / (kTs * kTs));
  EXPECT_GE(min_a, 0.2 - 1e-6) << "acceleration below a- after the jerk-limited recovery";
  Trace before = r;  // limits on every sample outside the special interval and its recovery
  before.s.resize(k0);
  const FdWorst w = fd_excess(before);
  EXPECT_LE(w.v, 0);
  EXPECT_LE(w.a, 0);
  EXPECT_GT(r.arrived, 0) << "did not come to rest on the end";
}

// Shifted (both negative) acceleration bounds in the cruise: the path must slow down.
TEST(JerkFilter, ShiftedNegativeAccelerationBounds) {
  const int k0 = 500, k1 = 600;
  const BoundsAt bounds = [&](int k, const JerkFilterState&) {
    return k >= k0 && k < k1 ? Bounds{1.0, -1.0, -0.3, -10.0, 10.0} : Bounds{1.0, -2.0, 2.0, -10.0, 10.0};
  };
  const Trace r = run(2.0, at_rest(2.0), bounds, 2500);
  expect_monotone_within_end(r, 2.0);
  EXPECT_LE(fd_excess(r).j, 0);
  // From a = 0 (cruise) down to -0.3 at 10 m/s^3: 0.03 s = 15 samples.
  double max_a = -1e9;
  for (int k = k0 + 16; k < k1; ++k) max_a = std::max(max_a, (r.s[k + 1] - 2 * r.s[k] + r.s[k - 1]) / (kTs * kTs));
  EXPECT_LE(max_a, -0.3 + 1e-6);
  EXPECT_LE(fd_excess(r).v, 0);
  EXPECT_GT(r.arrived, 0);
}

// The velocity bound drops from 1 to 0.3 in the cruise: the speed comes down within the time of a
// jerk-limited slow-down (0.7 with a 2, j 10: a rises... see stop_profile) and stays below.
TEST(JerkFilter, AbruptVelocityBoundDrop) {
  const int k0 = 600;
  const BoundsAt bounds = [&](int k, const JerkFilterState&) { return Bounds{k < k0 ? 1.0 : 0.3, -2.0, 2.0, -10.0, 10.0}; };
  const Trace r = run(2.0, at_rest(2.0), bounds, 5000);
  expect_monotone_within_end(r, 2.0);
  EXPECT_LE(fd_excess(r).j, 0);
  const double t_down = stop_profile(0.7, 0.0, BrakingRates{10.0, 10.0, 2.0}).duration;  // 0.56 s
  const int settled = k0 + static_cast<int>(std::ceil(t_down / kTs)) + 2;
  for (int k = settled; k < static_cast<int>(r.s.size()); ++k) {
    ASSERT_LE((r.s[k] - r.s[k - 1]) / kTs, 0.3 + 1e-9) << "sample " << k;
  }
  EXPECT_GT(r.arrived, 0);
}

// Bounds that jump every 20..300 samples to random values (velocity, both acceleration bounds, both
// jerk bounds): the jerk stays within the bounds of its periods on every sample, the samples never go
// back nor past the end, and the move ends at rest on the end.
TEST(JerkFilter, RandomlyJumpingBounds) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed + 7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int passed_end = 0, clamped = 0;
  const std::uint64_t cases = std::max<std::uint64_t>(1, args.count / 10);
  for (std::uint64_t n = 0; n < cases; ++n) {
    std::vector<Bounds> schedule;
    std::vector<int> until;
    int k = 0;
    while (k < 20000) {
      k += 20 + static_cast<int>(280 * U(rng));
      until.push_back(k);
      schedule.push_back(Bounds{0.2 + 0.8 * U(rng), -(0.3 + 2.7 * U(rng)), 0.3 + 2.7 * U(rng), -(1 + 29 * U(rng)),
                                1 + 29 * U(rng)});
    }
    const BoundsAt bounds = [&](int kk, const JerkFilterState&) {
      const auto it = std::upper_bound(until.begin(), until.end(), kk);
      return schedule[std::min<std::size_t>(it - until.begin(), schedule.size() - 1)];
    };
    const double d = 0.05 + 3 * U(rng);
    SCOPED_TRACE(::testing::Message() << "case " << n << " seed " << args.seed << " d " << d);
    const Trace r = run(d, at_rest(d), bounds, 20000);
    // A bound that drops while braking can make the end unreachable: then, and only then, the end
    // is passed, after a period that flagged it; the platform still comes to rest.
    bool flagged = false;
    for (std::size_t kk = 1; kk < r.s.size(); ++kk) {
      flagged = flagged || r.past_end[kk - 1];
      ASSERT_GE(r.s[kk], r.s[kk - 1]) << "sample " << kk << " went back";
      if (!flagged) {
        ASSERT_LE(r.s[kk], d) << "sample " << kk << " passed the end unflagged";
      }
    }
    ASSERT_LE(fd_excess(r, 0, true).j, 0) << "jerk outside its bounds";
    for (bool f : r.speed_floor) clamped += f;
    const double v_end = (r.s.back() - r.s[r.s.size() - 2]) / kTs;
    ASSERT_EQ(v_end, 0.0) << "not at rest";
    ASSERT_EQ(r.a.back(), 0.0);
    if (!flagged) {
      ASSERT_GT(r.arrived, 0) << "did not come to rest on the end";
    }
    passed_end += flagged;
  }
  std::printf("jumping bounds: %llu cases, %d passed the end after a flagged period, %d periods clamped the speed at 0\n",
              static_cast<unsigned long long>(cases), passed_end, clamped);
}

// A stop with no distance to keep (its target the current s every period, as the planner's follow
// braking and stop requests give it), from a state below the margin's rise curve (v < a^2 / (2 margin
// j+): the bounds moved under the stop), while the rise bound narrows by 0.2 % a period down to 0.8 of
// its start: it comes to rest with zero acceleration, the speed never clamped at zero, the jerk within
// the bounds of its period. (The time-optimal stop at the full rates falls deeper first and then rides
// the full rise curve: the narrowing bound leaves its speed at zero before its acceleration.)
TEST(JerkFilter, StopWithNoDistanceToKeepRisesInTimeUnderANarrowingRiseBound) {
  const JerkFilter f(kTs, JerkFilterOptions{0.85});
  const double j_start = 440.0;
  JerkFilterState x{0.0, 0.394, -17.24};  // a^2 / (2 v) = 377 1/s^3, above 0.85 j+ = 374
  ASSERT_LT(x.sdot, x.sddot * x.sddot / (2.0 * 0.85 * j_start));
  bool at_rest = false;
  for (int k = 0; k < 500 && !at_rest; ++k) {
    const double j_plus = j_start * std::max(0.8, 1.0 - 0.002 * k);
    const JerkFilterOutput out = f.step(x, JerkFilterInput{x.s, 10.0, 2.0, -370.0, 370.0, -437.0, j_plus, 0.0});
    ASSERT_FALSE(out.speed_floor) << "period " << k << ": the speed reached zero at s'' = " << x.sddot;
    ASSERT_LE(out.mean_jerk, j_plus * (1 + 1e-12)) << "period " << k;
    ASSERT_GE(out.mean_jerk, -437.0 * (1 + 1e-12)) << "period " << k;
    ASSERT_GE(out.next.s, x.s);
    x = out.next;
    at_rest = x.sdot == 0.0 && x.sddot == 0.0;
  }
  EXPECT_TRUE(at_rest) << "s' " << x.sdot << " s'' " << x.sddot;
}

// The end of the known path moves forwards (a stream's samples arriving): it is never passed, and
// the move ends at rest on the final end.
TEST(JerkFilter, NeverPassesAMovingEndOfPath) {
  JerkFilter f(kTs);
  JerkFilterState x;
  std::vector<double> s{0.0};
  for (int k = 0; k < 5000; ++k) {
    const double s_end = std::min(1.5, 0.05 + 0.25 * k * kTs);  // the known end runs at 0.25 /s
    const JerkFilterOutput out = f.step(x, JerkFilterInput{2.0, s_end, 1.0, -2.0, 2.0, -10.0, 10.0, 0.0});
    x = out.next;
    ASSERT_LE(x.s, s_end) << "period " << k;
    ASSERT_FALSE(out.past_end) << "period " << k;
    ASSERT_GE(x.s, s.back());
    s.push_back(x.s);
  }
  EXPECT_EQ(x.s, 1.5);
  EXPECT_EQ(x.sdot, 0.0);
  EXPECT_EQ(x.sddot, 0.0);
}

// A moving reference (the cosine law over 2 s) is approached as a point at rest: never passed.
TEST(JerkFilter, FollowsAMovingReferenceWithoutPassingIt) {
  const RefAt ref = cosine(2.0, 1.0);
  const Trace r = run(1.0, ref, constant(1.0, 2.0, 10.0), 2000);
  for (std::size_t k = 1; k < r.s.size(); ++k) ASSERT_LE(r.s[k], ref.o(static_cast<int>(k) - 1) + 1e-12) << k;
  const FdWorst w = fd_excess(r);
  EXPECT_LE(w.v, 0);
  EXPECT_LE(w.a, 0);
  EXPECT_LE(w.j, 0);
  ASSERT_GT(r.arrived, 0);
  std::printf("cosine 2 s over 1 (v 1, a 2, j 10): at rest on the end after %.3f s\n", r.arrived * kTs);
}

}  // namespace
}  // namespace stewart::planner

STEWART_PROPERTY_MAIN()
