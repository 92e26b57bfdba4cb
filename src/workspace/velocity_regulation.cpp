// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/workspace/velocity_regulation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "stewart/config/config_error.hpp"

namespace stewart {

double kappa_percentile(const WorkspaceStats& stats, double p) {
  constexpr const double* pts = WorkspaceStats::kPercentiles;
  if (!(p >= pts[0] && p <= pts[9])) {
    throw std::invalid_argument(fmt::format("kappa percentile {} outside [{}, {}]", p, pts[0], pts[9]));
  }
  if (stats.kappa_samples == 0) throw std::invalid_argument("the workspace map has no kappa samples");
  for (int k = 0; k < 9; ++k) {
    if (p <= pts[k + 1]) {
      const double t = (p - pts[k]) / (pts[k + 1] - pts[k]);
      return stats.kappa_percentile[k] + t * (stats.kappa_percentile[k + 1] - stats.kappa_percentile[k]);
    }
  }
  return stats.kappa_percentile[9];
}

VelocityRegulation::VelocityRegulation(const RegulationConfig& config, const WorkspaceStats* stats)
    : config_(config), kappa0_(config.kappa0), kappac_(config.kappac) {
  const ConfigLocation& at = config.source;
  auto fail = [&](const std::string& msg) { return ConfigError(at.file, at.line, at.key, msg); };
  if (!(config.lambda_out > 0 && config.lambda_out <= config.lambda_min && config.lambda_min < 1)) {
    throw fail(
        fmt::format("need 0 < lambda_out <= lambda_min < 1 (eq 65), got lambda_out = {}, lambda_min = {}",
                    config.lambda_out, config.lambda_min));
  }
  if (config.kappa0_percentile || config.kappac_percentile) {
    if (stats == nullptr) throw fail("kappa percentiles need the workspace map's statistics");
    try {
      if (config.kappa0_percentile) kappa0_ = kappa_percentile(*stats, *config.kappa0_percentile);
      if (config.kappac_percentile) kappac_ = kappa_percentile(*stats, *config.kappac_percentile);
    } catch (const std::invalid_argument& e) {
      throw fail(e.what());
    }
  }
  if (!(kappa0_ >= 1 && kappa0_ < kappac_ && std::isfinite(kappac_))) {
    throw fail(fmt::format("need 1 <= kappa0 < kappac, got kappa0 = {}, kappac = {}", kappa0_, kappac_));
  }
}

double VelocityRegulation::lambda_kappa(double kappa) const noexcept {
  if (kappa <= kappa0_) return 1.0;
  if (kappa < kappac_) return 1.0 - (1.0 - config_.lambda_min) * (kappa - kappa0_) / (kappac_ - kappa0_);
  return config_.lambda_min;  // kappa >= kappac, and NaN (not <= kappa0, not < kappac)
}

double VelocityRegulation::lambda_v(WorkspaceLevel level, double kappa) const noexcept {
  if (!config_.enabled) return 1.0;
  switch (level) {
    case WorkspaceLevel::kRated:
      return 1.0;
    case WorkspaceLevel::kTotalOrientation:
      return lambda_kappa(kappa);
    case WorkspaceLevel::kReachable:
    case WorkspaceLevel::kOutside:
      break;
  }
  return config_.lambda_out;
}

}  // namespace stewart
