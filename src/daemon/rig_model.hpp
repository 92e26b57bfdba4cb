// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The deployment's rig models (stewart/rig/rig_model.hpp: kinematics, workspace map, velocity
// regulation) and the planner over them, built once at start-up. Set-up only (allocates, throws
// ConfigError / std::runtime_error with the reason). Not copyable: the planner refers to the models.

#include <memory>

#include "daemon/daemon_config.hpp"
#include "daemon/stream_support.hpp"
#include "stewart/planner/planner.hpp"
#include "stewart/rig/rig_model.hpp"

namespace stewart::daemon {

struct DeploymentModel : RigModel {
  explicit DeploymentModel(const DeploymentConfig& config);
  DeploymentModel(const DeploymentModel&) = delete;
  DeploymentModel& operator=(const DeploymentModel&) = delete;
  std::unique_ptr<planner::Planner> planner;
  /// The stream modes this planner takes (asked once). An enabled inputs.udp needs follow mode: the
  /// constructor throws a ConfigError naming inputs.udp when the planner refuses it.
  StreamSupport streams;
};

/// The --check-config report: the derived figures (bus load, workspace volume per level, kappa
/// distribution and the thresholds in effect, timing). Non-RT.
std::string check_config_report(const DeploymentConfig& config, const DeploymentModel& model);

}  // namespace stewart::daemon
