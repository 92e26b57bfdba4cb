// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Workspace- and condition-number-aware velocity bound scaling lambda_v (paper eqs 62-66).
// Construction validates (set-up, throws); lambda_v() is noexcept and allocation-free (RT-safe).

#include <optional>

#include "stewart/workspace/workspace_config.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart {

struct RegulationConfig {
  bool enabled = true;      ///< false: lambda_v = 1 everywhere (the paper's comparison run)
  double lambda_min = 0.8;  ///< minimum safe scaling in the intermediate region (eq 63)
  double lambda_out = 0.4;  ///< fixed scaling in the outer region (eq 64); 0 < lambda_out <= lambda_min < 1
  double kappa0 = 10;       ///< normal threshold of eq 63 (the paper's value; never reached on its rig)
  double kappac = 20;       ///< critical threshold of eq 63, > kappa0
  /// When set, kappa0 / kappac are taken as this percentile of the map's kappa distribution over the
  /// total-orientation workspace (WorkspaceStats::kappa_percentile), replacing the numbers above.
  std::optional<double> kappa0_percentile;
  std::optional<double> kappac_percentile;
  ConfigLocation source;  ///< where the section was configured
};

class VelocityRegulation {
 public:
  /// Throws ConfigError (naming config.source) unless 0 < lambda_out <= lambda_min < 1 and
  /// kappa0 < kappac. Percentile thresholds need `stats` (throws when it is null).
  explicit VelocityRegulation(const RegulationConfig& config, const WorkspaceStats* stats = nullptr);

  /// lambda_kappa of eq 63: 1 for kappa <= kappa0, linear down to lambda_min at kappac, lambda_min beyond.
  double lambda_kappa(double kappa) const noexcept;

  /// lambda_v of eq 66: 1 in the rated region, lambda_kappa(kappa) in total-orientation \ rated,
  /// lambda_out in reachable \ total-orientation. Outside the reachable workspace (the platform should
  /// not be there; the map's cells are coarse) it is lambda_out as well, so motion back in stays possible.
  /// Non-finite kappa (singular) counts as kappa >= kappac.
  double lambda_v(WorkspaceLevel level, double kappa) const noexcept;

  double kappa0() const noexcept { return kappa0_; }  ///< effective threshold (after percentiles)
  double kappac() const noexcept { return kappac_; }
  const RegulationConfig& config() const noexcept { return config_; }

 private:
  RegulationConfig config_;
  double kappa0_, kappac_;
};

/// Percentile p in [0, 100] of the kappa distribution in `stats` (linear between the stored points);
/// throws std::invalid_argument when p is not one of WorkspaceStats::kPercentiles' range.
double kappa_percentile(const WorkspaceStats& stats, double p);

}  // namespace stewart
