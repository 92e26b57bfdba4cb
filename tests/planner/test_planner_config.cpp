// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The `planner:` section: defaults, values, and errors naming file:line:key.
#include <gtest/gtest.h>

#include "stewart/planner/planner_config.hpp"

namespace stewart::planner {
namespace {

TEST(PlannerConfig, DefaultsWhenAbsentAndValuesWhenGiven) {
  const PlannerConfig d = load_planner_config(ConfigNode::parse("geometry: {}\n"));
  EXPECT_EQ(d.ts, 0.002);
  EXPECT_EQ(d.velocity_scaling, VelocityScaling::kPaper);
  const PlannerConfig c = load_planner_config(
      ConfigNode::parse("planner:\n  velocity_scaling: none\n  braking_margin: 0.7\n  stream_delay: 0.1\n"));
  EXPECT_EQ(c.velocity_scaling, VelocityScaling::kNone);
  EXPECT_EQ(c.braking_margin, 0.7);
  EXPECT_EQ(c.stream_delay, 0.1);
}

TEST(PlannerConfig, ErrorsNameFileLineAndKey) {
  try {
    load_planner_config(ConfigNode::parse("planner:\n  ts: 0.002\n  braking_margn: 0.7\n", "rig.yaml"));
    FAIL() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("braking_margn"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rig.yaml"), std::string::npos) << e.what();
  }
  try {
    load_planner_config(ConfigNode::parse("planner:\n  velocity_scaling: fast\n", "rig.yaml"));
    FAIL() << "bad enum accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("velocity_scaling"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_planner_config(ConfigNode::parse("planner:\n  braking_margin: 1.5\n")), ConfigError);
  EXPECT_THROW(load_planner_config(ConfigNode::parse("planner:\n  path_check_samples: 1\n")), ConfigError);
}

// A finite limits.jerk makes the planner jerk-limited, with the blends (moves, retargets, stops and
// follow-mode streams); absent or .inf, the second-order planner; a bad value names file:line:key.
TEST(PlannerConfig, AFiniteJerkLimitTurnsOnTheJerkLimitedPlanner) {
  const PlannerConfig j = load_planner_config(ConfigNode::parse("limits:\n  velocity: 0.2\n  jerk: 5\n", "rig.yaml"));
  EXPECT_TRUE(j.jerk_limited_moves);
  EXPECT_TRUE(j.jerk_blends);
  EXPECT_FALSE(load_planner_config(ConfigNode::parse("limits:\n  jerk: .inf\n", "rig.yaml")).jerk_limited_moves);
  EXPECT_FALSE(load_planner_config(ConfigNode::parse("limits:\n  velocity: 0.2\n", "rig.yaml")).jerk_limited_moves);
  try {
    load_planner_config(ConfigNode::parse("limits:\n  velocity: 0.2\n  jerk: -2\n", "rig.yaml"));
    FAIL() << "a negative jerk limit was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml:3: limits.jerk"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stewart::planner
