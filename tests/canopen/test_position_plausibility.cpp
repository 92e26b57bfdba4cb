// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Absolute encoders: the six lengths the master reads at start-up (over the virtual bus) are checked
// before anything is enabled: a leg outside the stroke, lengths without a forward-kinematics solution,
// a pose outside the workspace are refused with the leg and the figures; the paper rig's neutral pose
// passes. A wrong encoder offset in one drive is the hostile case (the drive reports a length the leg
// does not have).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "hal/position_plausibility.hpp"
#include "kinematics/paper_rig.hpp"
#include "rig.hpp"

using namespace stewart;
using stewart::test::CanopenRig;

namespace {
struct Model {
  Kinematics kinematics;
  WorkspaceMap map;
};

/// The paper rig and a coarse workspace map of it (5 cm cells: enough for inside / outside, fast to build).
const Model& model() {
  static const Model m = [] {
    const RigConfig& rig = test::paper_rig();
    Kinematics kinematics(rig.geometry);
    WorkspaceConfig workspace = rig.workspace;
    workspace.grid.resolution = std::max(workspace.grid.resolution, 0.05);
    workspace.map_file.clear();
    WorkspaceMap map = WorkspaceMap::build(kinematics, workspace);
    return Model{kinematics, std::move(map)};
  }();
  return m;
}

canopen::CanopenConfig rig_config() {
  canopen::CanopenConfig c = CanopenRig::default_config();
  c.limits = test::paper_rig().geometry.limits;
  LegVector neutral;
  model().kinematics.inverse(test::paper_rig().geometry.neutral_pose, neutral);
  c.simulation.initial_length = neutral.mean();
  return c;
}

hal::PlausibilityResult check(const LegVector& lengths) {
  return hal::check_absolute_positions(lengths, model().kinematics, &model().map,
                                       test::paper_rig().geometry.neutral_pose);
}

/// Boots the master with drives whose own unit offsets may differ from the master's (a wrong encoder
/// offset), then checks what the master read.
hal::PlausibilityResult boot_and_check(const canopen::CanopenConfig& drives) {
  CanopenRig rig(rig_config(), drives);
  rig.boot();
  EXPECT_EQ(rig.master().reference(0), hal::ReferenceState::kAbsolute);
  return check(rig.actual());
}
}  // namespace

TEST(AbsolutePlausibility, TheNeutralPoseFromTheBusPasses) {
  const auto r = boot_and_check(rig_config());
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.pose[2], test::paper_rig().geometry.neutral_pose[2], 0.05);
}

TEST(AbsolutePlausibility, ALegOutsideTheStrokeIsRefusedWithTheLegAndTheFigures) {
  canopen::CanopenConfig drives = rig_config();
  drives.drives[3].units.offset -= 0.4;  // its encoder reads 0.4 m long
  const auto r = boot_and_check(drives);
  std::printf("%s\n", r.message.c_str());
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.leg, 3);
  EXPECT_NE(r.message.find("leg 3: absolute position 2."), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("outside the stroke 1.4250 .. 2.1000 m"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("refusing to enable"), std::string::npos) << r.message;
}

TEST(AbsolutePlausibility, LengthsGivingAPoseOutsideTheWorkspaceAreRefused) {
  const LegLimits& l = test::paper_rig().geometry.limits;
  // Every leg at the top of the stroke: the platform 1.95 m up, above the workspace.
  const auto a = check(LegVector::Constant(l.stroke_max));
  std::printf("%s\n", a.message.c_str());
  ASSERT_FALSE(a.ok);
  EXPECT_NE(a.message.find("outside the workspace"), std::string::npos) << a.message;
  EXPECT_NE(a.message.find(fmt::format("leg {}:", a.leg)), std::string::npos) << a.message;
  // Two legs at the top, four at the bottom (drives on the wrong legs after a swap): tilted 27 deg,
  // 0.76 m aside, outside.
  LegVector tilted;
  tilted << l.stroke_max, l.stroke_max, l.stroke_min, l.stroke_min, l.stroke_min, l.stroke_min;
  const auto b = check(tilted);
  std::printf("%s\n", b.message.c_str());
  ASSERT_FALSE(b.ok);
  EXPECT_GE(b.leg, 0);
  // Not finite: refused, never trusted.
  LegVector nan = LegVector::Constant(1.7);
  nan[5] = std::nan("");
  const auto c = check(nan);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.leg, 5);
  // Every leg at its neutral length, or all at the bottom of the stroke: plausible.
  EXPECT_TRUE(check(LegVector::Constant(l.stroke_min)).ok);
}
