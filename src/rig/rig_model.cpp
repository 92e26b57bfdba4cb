// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/rig/rig_model.hpp"

#include <utility>

#include "stewart/config/config_node.hpp"

namespace stewart {

RigModel::RigModel(RigConfig rig_config, planner::PlannerConfig planner, const std::string& map_file)
    : RigModel(std::move(rig_config), std::move(planner),
               [&map_file](const Kinematics& kin, const WorkspaceConfig& workspace) {
                 return WorkspaceMap::create(kin, workspace, map_file);
               }) {}

RigModel::RigModel(RigConfig rig_config, planner::PlannerConfig planner, const MapSource& map_source)
    : rig(std::move(rig_config)),
      planner_config(std::move(planner)),
      kinematics(rig.geometry),
      map(map_source(kinematics, rig.workspace)),
      regulation(rig.regulation, &map.stats()) {}

RigModel RigModel::load_file(const std::string& path, const std::string& map_file) {
  const ConfigNode root = ConfigNode::load_file(path);
  return RigModel(load_rig_config(root), planner::load_planner_config(root), map_file);
}

}  // namespace stewart
