// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// lambda_v (eqs 62-66): every branch, the boundaries of eq 63, validation, percentile thresholds.
#include "support/error_of.hpp"
#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include "stewart/config/config_error.hpp"
#include "stewart/workspace/velocity_regulation.hpp"

namespace stewart {
namespace {

RegulationConfig paper() {
  RegulationConfig c;
  c.lambda_min = 0.8;
  c.lambda_out = 0.4;
  c.kappa0 = 10;
  c.kappac = 20;
  c.source = {"rig.yaml", 30, "regulation"};
  return c;
}

std::string error_of(const std::function<void()>& f) { return test::error_of<ConfigError>(f); }

TEST(VelocityRegulation, Eq63LambdaKappaBranchesAndBoundaries) {
  const VelocityRegulation reg(paper());
  EXPECT_EQ(reg.lambda_kappa(1.0), 1.0);
  EXPECT_EQ(reg.lambda_kappa(10.0), 1.0);                  // kappa == kappa0: first branch
  EXPECT_NEAR(reg.lambda_kappa(10.0 + 1e-9), 1.0, 1e-10);  // continuous at kappa0
  EXPECT_LT(reg.lambda_kappa(10.0 + 1e-9), 1.0);
  EXPECT_DOUBLE_EQ(reg.lambda_kappa(15.0), 0.9);  // midpoint: 1 - 0.2 * 0.5
  EXPECT_DOUBLE_EQ(reg.lambda_kappa(12.5), 0.95);
  EXPECT_NEAR(reg.lambda_kappa(20.0 - 1e-9), 0.8, 1e-10);  // continuous at kappac
  EXPECT_GT(reg.lambda_kappa(20.0 - 1e-9), 0.8);
  EXPECT_EQ(reg.lambda_kappa(20.0), 0.8);  // kappa == kappac: third branch
  EXPECT_EQ(reg.lambda_kappa(1e6), 0.8);
  EXPECT_EQ(reg.lambda_kappa(std::numeric_limits<double>::infinity()), 0.8);
  EXPECT_EQ(reg.lambda_kappa(std::numeric_limits<double>::quiet_NaN()), 0.8);
}

TEST(VelocityRegulation, Eq66LambdaVPerRegion) {
  const VelocityRegulation reg(paper());
  for (double kappa : {1.0, 15.0, 50.0}) {
    EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kRated, kappa), 1.0);  // eq 62, whatever kappa
    EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kTotalOrientation, kappa), reg.lambda_kappa(kappa));
    EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kReachable, kappa), 0.4);  // eq 64
    EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kOutside, kappa), 0.4);
  }
  EXPECT_DOUBLE_EQ(reg.lambda_v(WorkspaceLevel::kTotalOrientation, 15.0), 0.9);
}

TEST(VelocityRegulation, DisabledIsOneEverywhere) {
  RegulationConfig c = paper();
  c.enabled = false;
  const VelocityRegulation reg(c);
  for (auto level : {WorkspaceLevel::kOutside, WorkspaceLevel::kReachable, WorkspaceLevel::kTotalOrientation,
                     WorkspaceLevel::kRated}) {
    EXPECT_EQ(reg.lambda_v(level, 50.0), 1.0);
  }
}

TEST(VelocityRegulation, RejectsInvalidParameters) {
  RegulationConfig c = paper();
  c.lambda_out = 0.9;
  EXPECT_EQ(error_of([&] { VelocityRegulation{c}; }),
            "rig.yaml:30: regulation: need 0 < lambda_out <= lambda_min < 1 (eq 65), got lambda_out = 0.9, "
            "lambda_min = 0.8");
  c = paper();
  c.lambda_min = 1.0;
  EXPECT_NE(error_of([&] { VelocityRegulation{c}; }), "(no error)");
  c = paper();
  c.lambda_out = 0;
  EXPECT_NE(error_of([&] { VelocityRegulation{c}; }), "(no error)");
  c = paper();
  c.kappac = 10;
  EXPECT_EQ(error_of([&] { VelocityRegulation{c}; }),
            "rig.yaml:30: regulation: need 1 <= kappa0 < kappac, got kappa0 = 10, kappac = 10");
  c = paper();
  c.lambda_out = c.lambda_min;  // equality allowed by eq 65
  EXPECT_EQ(error_of([&] { VelocityRegulation{c}; }), "(no error)");
}

TEST(VelocityRegulation, PercentileThresholdsFromTheMapStatistics) {
  WorkspaceStats s;
  const double values[10] = {2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.1, 3.2, 3.3, 3.4};
  std::copy(values, values + 10, s.kappa_percentile);
  s.kappa_samples = 1000;
  EXPECT_DOUBLE_EQ(kappa_percentile(s, 50), 2.9);
  EXPECT_DOUBLE_EQ(kappa_percentile(s, 1), 2.5);
  EXPECT_DOUBLE_EQ(kappa_percentile(s, 100), 3.4);
  EXPECT_NEAR(kappa_percentile(s, 62.5), 2.95, 1e-12);
  EXPECT_THROW(kappa_percentile(s, 0.5), std::invalid_argument);

  RegulationConfig c = paper();
  c.kappa0_percentile = 50;
  c.kappac_percentile = 99;
  EXPECT_NE(error_of([&] { VelocityRegulation{c}; }).find("need the workspace map's statistics"),
            std::string::npos);
  const VelocityRegulation reg(c, &s);
  EXPECT_DOUBLE_EQ(reg.kappa0(), 2.9);
  EXPECT_DOUBLE_EQ(reg.kappac(), 3.3);
  EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kTotalOrientation, 2.8), 1.0);
  EXPECT_DOUBLE_EQ(reg.lambda_v(WorkspaceLevel::kTotalOrientation, 3.1), 0.9);
  EXPECT_EQ(reg.lambda_v(WorkspaceLevel::kTotalOrientation, 3.35), 0.8);
}

}  // namespace
}  // namespace stewart
