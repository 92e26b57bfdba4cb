// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The scaling filter on its own (1-D): minimum-time rest-to-rest, the converter's one-step identity,
// same-signed bounds, braking to a dropping velocity bound.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stewart/planner/scaling_filter.hpp"

namespace stewart::planner {
namespace {

constexpr double kTs = 0.002;

struct RunResult {
  int steps_to_arrive = -1;  // first step index at which s == target and sdot == 0 (and stays)
  double max_s = -1e9;
  double min_sdot = 1e9, max_sdot = -1e9;
  double min_a = 1e9, max_a = -1e9;
};

// Rest-to-rest with constant bounds and a reference sitting at the target ("as fast as allowed").
RunResult rest_to_rest(double target, double vmax, double amax, int max_steps, FilterOptions opt = {}) {
  ScalingFilter f(kTs, opt);
  FilterState st;
  RunResult r;
  int settled_since = -1;
  for (int k = 0; k < max_steps; ++k) {
    FilterInput in{target, 0.0, vmax, -amax, amax, 0.0};
    const FilterOutput out = f.step(st, in);
    r.min_a = std::min(r.min_a, out.sddot);
    r.max_a = std::max(r.max_a, out.sddot);
    st = f.integrate(st, out.sddot);
    r.max_s = std::max(r.max_s, st.s);
    r.min_sdot = std::min(r.min_sdot, st.sdot);
    r.max_sdot = std::max(r.max_sdot, st.sdot);
    const bool at = std::abs(st.s - target) < 1e-9 && std::abs(st.sdot) < 1e-9;
    if (at && settled_since < 0) settled_since = k + 1;
    if (!at) settled_since = -1;
  }
  r.steps_to_arrive = settled_since;
  return r;
}

// Continuous minimum time of a rest-to-rest move with velocity and acceleration limits [s].
double analytic_min_time(double d, double v, double a) {
  return d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

TEST(ScalingFilter, RestToRestOneMetreTakesOnePointFiveSeconds) {
  const RunResult r = rest_to_rest(1.0, 1.0, 2.0, 2000);
  ASSERT_GT(r.steps_to_arrive, 0) << "never settled at the target";
  const double t = r.steps_to_arrive * kTs;
  EXPECT_NEAR(t, 1.5, kTs + 1e-12);
  EXPECT_LE(r.max_s, 1.0 + 1e-12) << "overshoot";
  EXPECT_GE(r.min_sdot, -1e-12);
  EXPECT_LE(r.max_sdot, 1.0 + 1e-12);
  EXPECT_GE(r.min_a, -2.0 - 1e-12);
  EXPECT_LE(r.max_a, 2.0 + 1e-12);
}

TEST(ScalingFilter, RandomRestToRestIsMinimumTimeWithoutOvershoot) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dist(0.05, 3.0), vel(0.2, 2.0), acc(0.5, 5.0);
  for (int i = 0; i < 40; ++i) {
    const double d = dist(rng), v = vel(rng), a = acc(rng);
    const double t_min = analytic_min_time(d, v, a);
    const int steps = static_cast<int>(t_min / kTs) + 500;
    const RunResult r = rest_to_rest(d, v, a, steps);
    ASSERT_GT(r.steps_to_arrive, 0) << "case " << i;
    // The discrete filter needs whole samples for each phase: at most two samples beyond the
    // continuous minimum time, never less than it.
    EXPECT_GE(r.steps_to_arrive * kTs, t_min - kTs) << "case " << i;
    EXPECT_LE(r.steps_to_arrive * kTs, t_min + 2 * kTs) << "case " << i << " d=" << d << " v=" << v << " a=" << a;
    EXPECT_LE(r.max_s, d + 1e-9) << "overshoot, case " << i;
    EXPECT_LE(r.max_sdot, v + 1e-9);
    EXPECT_GE(r.min_a, -a - 1e-9);
    EXPECT_LE(r.max_a, a + 1e-9);
  }
}

TEST(ScalingFilter, BrakingMarginPlansWithTheReducedDeceleration) {
  FilterOptions opt;
  opt.braking_margin = 0.8;
  const RunResult r = rest_to_rest(1.0, 1.0, 2.0, 3000, opt);
  ASSERT_GT(r.steps_to_arrive, 0);
  // accelerate at 2 (0.5 s, 0.25), brake at 1.6 (0.625 s, 0.3125), cruise the rest (0.4375 s).
  EXPECT_NEAR(r.steps_to_arrive * kTs, 1.5625, 3 * kTs);
  EXPECT_LE(r.max_s, 1.0 + 1e-12);
}

// e_k+1 of the original system (reference moving at constant odot over the period) against
// A e~_k + B a~ of the converted one (eq 39).
TEST(ScalingFilter, ConverterOneStepIdentityHoldsNumerically) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 10000; ++i) {
    const double s = u(rng), sdot = 2 * u(rng), o = u(rng), odot = 2 * u(rng);
    double am = 3 * u(rng), ap = 3 * u(rng);
    if (am > ap) std::swap(am, ap);
    if (i % 2 == 0) {  // same-signed, positive
      am = std::abs(am), ap = am + std::abs(ap) + 0.1;
    } else {  // same-signed, negative
      ap = -std::abs(ap), am = ap - std::abs(am) - 0.1;
    }
    const Conversion c = convert_bounds(o, odot, am, ap, kTs, 0.01);
    ASSERT_NE(c.delta_a, 0.0);
    ASSERT_LT(c.a_minus, 0.0);
    ASSERT_GT(c.a_plus, 0.0);
    const double at = c.a_minus + (c.a_plus - c.a_minus) * 0.5 * (u(rng) + 1.0);  // any converted command
    const double a = at + c.delta_a;                                             // eq 30
    // original
    const double s1 = s + sdot * kTs + 0.5 * a * kTs * kTs, sdot1 = sdot + a * kTs;
    const double o1 = o + odot * kTs;
    const double e1 = s1 - o1, edot1 = sdot1 - odot;
    // converted
    const double et = s - c.o, edt = sdot - c.odot;
    const double e1t = et + edt * kTs + 0.5 * at * kTs * kTs, edot1t = edt + at * kTs;
    EXPECT_NEAR(e1, e1t, 1e-14) << "case " << i;
    EXPECT_NEAR(edot1, edot1t, 1e-13) << "case " << i;
    // The paper's eq 26 (o - da Ts^2/2, odot + da Ts) does not satisfy it: the test can fail.
    const double et_paper = s - (o - 0.5 * c.delta_a * kTs * kTs), edt_paper = sdot - (odot + c.delta_a * kTs);
    EXPECT_GT(std::abs(edt_paper + at * kTs - edot1), 1e-6 * std::abs(c.delta_a) * kTs);
    (void)et_paper;
  }
}

// Figure 3 of the paper: a- forced positive for a while. The improved filter's acceleration stays in
// [a-, a+] with continuous velocity; the conventional one leaves the interval.
TEST(ScalingFilter, SameSignedBoundsAreRespectedByTheImprovedFilter) {
  for (const bool improved : {true, false}) {
    FilterOptions opt;
    opt.convert = improved;
    opt.velocity_guard = improved;
    ScalingFilter f(kTs, opt);
    FilterState st;
    int outside = 0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kTs;
      const double o = t < 4 ? 0.5 * (1 - std::cos(M_PI * t / 4)) : 1.0;
      const double odot = t < 4 ? 0.5 * M_PI / 4 * std::sin(M_PI * t / 4) : 0.0;
      const double am = (t > 1.0 && t < 1.4) ? 0.3 : -1.0;  // forced positive interval
      const FilterOutput out = f.step(st, {o, odot, 1.0, am, 1.0, 0.0});
      if (out.sddot < am - 1e-12 || out.sddot > 1.0 + 1e-12) ++outside;
      st = f.integrate(st, out.sddot);
      ASSERT_TRUE(std::isfinite(st.s));
    }
    if (improved) {
      EXPECT_EQ(outside, 0);
    } else {
      EXPECT_GT(outside, 0) << "the conventional filter was expected to violate a- > 0";
    }
  }
}

TEST(ScalingFilter, BrakesWhenTheVelocityBoundDropsBelowTheSpeed) {
  ScalingFilter f(kTs);
  FilterState st{0.0, 1.0};  // cruising at 1
  // Reference far ahead (the surface says "accelerate"), bound drops to 0.5.
  for (int k = 0; k < 200; ++k) {
    const FilterOutput out = f.step(st, {10.0, 1.0, 0.5, -2.0, 2.0, 0.0});
    EXPECT_GE(out.sddot, -2.0 - 1e-12);
    const double before = st.sdot;
    st = f.integrate(st, out.sddot);
    if (before > 0.5 + 1e-12) {
      EXPECT_LT(st.sdot, before) << "did not brake at step " << k;
    } else {
      EXPECT_LE(st.sdot, 0.5 + 1e-12) << "step " << k;
    }
  }
  EXPECT_NEAR(st.sdot, 0.5, 1e-9);
}

TEST(ScalingFilter, InfeasibleBoundsUseTheGivenAccelerationAndAreFlagged) {
  ScalingFilter f(kTs);
  const FilterOutput out = f.step({0.0, 0.5}, {1.0, 0.5, 1.0, 0.4, 0.2, 0.3});
  EXPECT_TRUE(out.infeasible);
  EXPECT_DOUBLE_EQ(out.sddot, 0.3);
}

}  // namespace
}  // namespace stewart::planner
