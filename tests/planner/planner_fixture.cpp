// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "planner/planner_fixture.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

namespace stewart::test {

namespace {

// Building the paper rig's map takes about a second (over a minute under ASan) and every gtest case runs
// in its own process under ctest, so the first process saves it next to the test binaries and the others
// load it (WorkspaceMap::load checks the fingerprint; anything wrong with the file means a rebuild).
WorkspaceMap cached_map(const Kinematics& kin, const WorkspaceConfig& cfg) {
  const std::string path = std::string(STEWART_TEST_CACHE_DIR) + "/paper-rig-test.map";
  try {
    return WorkspaceMap::load(path, kin, cfg);
  } catch (const std::exception&) {
  }
  WorkspaceMap map = WorkspaceMap::build(kin, cfg);
  const std::string tmp = path + "." + std::to_string(::getpid());
  try {
    map.save(tmp);
    std::rename(tmp.c_str(), path.c_str());  // atomic: a concurrent reader sees the old or the new file
  } catch (const std::exception&) {
    std::remove(tmp.c_str());
  }
  return map;
}

}  // namespace

const RigModel& planner_rig() {
  static const RigModel rig(
      paper_rig(), planner::load_planner_config(ConfigNode::load_file(paper_rig_path())), cached_map);
  return rig;
}

JerkLimitedRig jerk_limited_rig(double jerk) {
  RigGeometry geometry = planner_rig().kinematics.geometry();
  geometry.limits.jerk = jerk;
  planner::PlannerConfig config = planner_rig().planner_config;
  config.jerk_limited_moves = true;
  return {Kinematics(geometry), config};
}

planner::PreparedMove prepared_move(const planner::Planner& p, const Pose& from, const Pose& target,
                                    double duration) {
  const auto checked = p.validate_move({target, duration, 1}, from);
  EXPECT_TRUE(checked.ok()) << checked.reason;
  return checked.value;
}

}  // namespace stewart::test
