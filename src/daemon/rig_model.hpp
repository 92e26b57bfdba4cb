// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Everything the planner needs, built once at start-up from the deployment config: kinematics, the
// workspace map (built, or loaded from workspace.map_file), the velocity regulation and the planner.
// Set-up only (allocates, throws ConfigError / std::runtime_error with the reason).

#include <memory>

#include "daemon/daemon_config.hpp"
#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/planner.hpp"
#include "stewart/workspace/velocity_regulation.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart::daemon {

struct RigModel {
  explicit RigModel(const DeploymentConfig& config);
  Kinematics kinematics;
  WorkspaceMap map;
  VelocityRegulation regulation;
  std::unique_ptr<planner::Planner> planner;
};

/// The --check-config report: the derived figures (bus load, workspace volume per level, kappa
/// distribution and the thresholds in effect, timing). Non-RT.
std::string check_config_report(const DeploymentConfig& config, const RigModel& model);

}  // namespace stewart::daemon
