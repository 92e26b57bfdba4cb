// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// A rig's models, built once from its rig file: the geometry and limits, the kinematics, the workspace
// map (loaded or built), the velocity regulation over the map's statistics and the planner section.
// Every program that plans (stewartd, stewart-plan, the experiments, the tests) gets them here.
// Set-up only: allocates, and throws ConfigError (file:line:key) / std::runtime_error with the reason.

#include <functional>
#include <string>

#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/planner_config.hpp"
#include "stewart/workspace/velocity_regulation.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart {

struct RigModel {
  /// How the workspace map is obtained for the rig's kinematics and workspace section.
  using MapSource = std::function<WorkspaceMap(const Kinematics&, const WorkspaceConfig&)>;

  /// The map from WorkspaceMap::create: `map_file` when not empty (a command-line override), else the
  /// configured workspace.map_file, else built.
  RigModel(RigConfig rig, planner::PlannerConfig planner_config, const std::string& map_file = {});
  /// The map from `map_source` (e.g. a test's cache of a built map).
  RigModel(RigConfig rig, planner::PlannerConfig planner_config, const MapSource& map_source);

  /// Loads the rig file at `path` (geometry, limits, workspace, regulation, planner sections).
  static RigModel load_file(const std::string& path, const std::string& map_file = {});

  RigConfig rig;
  planner::PlannerConfig planner_config;
  Kinematics kinematics;
  WorkspaceMap map;
  VelocityRegulation regulation;  ///< thresholds resolved against map.stats() (percentiles)
};

}  // namespace stewart
