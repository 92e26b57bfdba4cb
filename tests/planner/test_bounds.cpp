// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Bounds generator against its definition: on random T', T'', sdot, every path acceleration inside
// [a-, a+] keeps every leg in limits and every one just outside breaks one; v+ and va+ are tight.
#include <gtest/gtest.h>

#include <random>

#include "stewart/planner/bounds.hpp"

namespace stewart::planner {
namespace {

constexpr double kV = 0.2, kA = 0.6;

LegVector random_vec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  LegVector v;
  for (int i = 0; i < 6; ++i) v[i] = u(rng);
  return v;
}

TEST(Bounds, AccelerationBoundsAreExactlyTheFeasibleInterval) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> sd(0.0, 1.0);
  int feasible_cases = 0, infeasible_cases = 0;
  for (int i = 0; i < 20000; ++i) {
    const LegVector dT = random_vec(rng, 1.0), ddT = random_vec(rng, 2.0);
    const double sdot = sd(rng);
    const PathBounds b = compute_bounds(dT, ddT, sdot, kV, kA);
    if (b.feasible()) {
      ++feasible_cases;
      for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        const double a = b.a_minus + f * (b.a_plus - b.a_minus);
        EXPECT_LE(acceleration_ratio(dT, ddT, sdot, a, kA), 1.0 + 1e-9) << "case " << i;
      }
      const double w = 1e-6 * (1.0 + std::abs(b.a_plus) + std::abs(b.a_minus));
      EXPECT_GT(acceleration_ratio(dT, ddT, sdot, b.a_plus + w, kA), 1.0) << "a+ not tight, case " << i;
      EXPECT_GT(acceleration_ratio(dT, ddT, sdot, b.a_minus - w, kA), 1.0) << "a- not tight, case " << i;
    } else {
      ++infeasible_cases;
      const double a = least_violation_acceleration(dT, ddT, sdot);
      const double best = acceleration_ratio(dT, ddT, sdot, a, kA);
      EXPECT_GT(best, 1.0);
      // No acceleration on a fine grid around it does better.
      for (int k = -200; k <= 200; ++k) {
        const double a2 = a + k * 1e-3 * (1.0 + std::abs(a));
        EXPECT_GE(acceleration_ratio(dT, ddT, sdot, a2, kA), best - 1e-12) << "case " << i << " k " << k;
      }
    }
  }
  EXPECT_GT(feasible_cases, 100);
  EXPECT_GT(infeasible_cases, 100);
}

TEST(Bounds, VelocityBoundsAreTight) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 10000; ++i) {
    const LegVector dT = random_vec(rng, 1.0), ddT = random_vec(rng, 2.0);
    const PathBounds b = compute_bounds(dT, ddT, 0.0, kV, kA);
    EXPECT_NEAR((dT * b.v_plus).cwiseAbs().maxCoeff(), kV, 1e-12);
    // At va+ zero path acceleration is still feasible; 1 % above it is not.
    const PathBounds at = compute_bounds(dT, ddT, b.va_plus, kV, kA);
    EXPECT_LE(at.a_minus, 1e-9);
    EXPECT_GE(at.a_plus, -1e-9);
    EXPECT_LE(acceleration_ratio(dT, ddT, b.va_plus, 0.0, kA), 1.0 + 1e-9);
    EXPECT_GT(acceleration_ratio(dT, ddT, 1.01 * b.va_plus, 0.0, kA), 1.0);
    EXPECT_DOUBLE_EQ(b.V_plus, std::min(b.v_plus, b.va_plus));
  }
}

TEST(Bounds, ZeroTangentLegsAreBoundedOnlyThroughVaPlus) {
  LegVector dT = LegVector::Zero(), ddT = LegVector::Zero();
  dT[0] = 0.5;
  ddT[3] = 1.2;  // a leg that does not move with s but curves
  const PathBounds b = compute_bounds(dT, ddT, 0.3, kV, kA);
  EXPECT_NEAR(b.v_plus, kV / 0.5, 1e-12);
  EXPECT_NEAR(b.va_plus, std::sqrt(kA / 1.2), 1e-12);
  EXPECT_NEAR(b.a_plus, kA / 0.5, 1e-12);
  EXPECT_NEAR(b.a_minus, -kA / 0.5, 1e-12);
}

}  // namespace
}  // namespace stewart::planner
