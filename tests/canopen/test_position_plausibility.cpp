// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Absolute encoders: the six lengths the master reads at start-up (over the virtual bus) are checked
// before anything is enabled: a leg outside the stroke, lengths without a forward-kinematics solution,
// a pose outside the workspace are refused with the leg and the figures; poses the platform can have
// pass. A wrong encoder offset in one drive is the hostile case over the bus (the drive reports a
// length the leg does not have). Six in-stroke lengths of the paper rig always gave FK convergence from
// the neutral pose (the 64 combinations of the stroke ends tried): the FK-failure branch is driven with
// the stroke widened beyond what the geometry can reach.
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

test::CanopenRigConfig rig_config() {
  test::CanopenRigConfig c = CanopenRig::default_config();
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
  // Two legs at the top, four at the bottom (drives on the wrong legs after a swap, or two encoders off):
  // FK gives a pose 0.76 m aside, pitched 27 deg, far outside the workspace.
  LegVector tilted;
  tilted << l.stroke_max, l.stroke_max, l.stroke_min, l.stroke_min, l.stroke_min, l.stroke_min;
  const auto a = check(tilted);
  std::printf("%s\n", a.message.c_str());
  ASSERT_FALSE(a.ok);
  EXPECT_NE(a.message.find("outside the workspace"), std::string::npos) << a.message;
  EXPECT_NE(a.message.find(fmt::format("leg {}:", a.leg)), std::string::npos) << a.message;
  EXPECT_NE(a.message.find("-26.79"), std::string::npos) << "the pose's figures: " << a.message;
  // Four at the top, two at the bottom: 0.85 m to the other side.
  LegVector other;
  other << l.stroke_min, l.stroke_min, l.stroke_max, l.stroke_max, l.stroke_max, l.stroke_max;
  const auto b = check(other);
  std::printf("%s\n", b.message.c_str());
  EXPECT_FALSE(b.ok);
  // Not finite: refused, never trusted.
  LegVector nan = LegVector::Constant(1.7);
  nan[5] = std::nan("");
  const auto c = check(nan);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.leg, 5);
  // Poses the platform can have pass: all legs at the bottom of the stroke, or one leg 0.2 m longer.
  EXPECT_TRUE(check(LegVector::Constant(l.stroke_min)).ok);
  LegVector one_long = LegVector::Constant(1.7625);
  one_long[2] += 0.2;
  EXPECT_TRUE(check(one_long).ok);
}

// Six lengths within the stroke that no pose has: with the stroke of the paper rig widened to 0.5..20 m,
// leg 0 far longer than the others (at their neutral length, ~1.76 m) breaks the triangle inequality
// between leg 0 and its neighbour, whose joints are within a metre of leg 0's. FK cannot converge, and
// the check refuses with the FK status, its iterations and the residual, naming a leg.
TEST(AbsolutePlausibility, LengthsWithoutAForwardKinematicsSolutionAreRefused) {
  RigGeometry wide = test::paper_rig().geometry;
  wide.limits.stroke_min = 0.5;
  wide.limits.stroke_max = 20.0;
  const Kinematics kinematics(wide);
  for (const double long_leg : {4.0, 6.0, 15.0}) {
    LegVector lengths;
    kinematics.inverse(wide.neutral_pose, lengths);
    lengths[0] = long_leg;
    ASSERT_TRUE(kinematics.within_stroke(lengths)) << "the lengths must pass the stroke check to reach FK";
    const auto r = hal::check_absolute_positions(lengths, kinematics, nullptr, wide.neutral_pose);
    std::printf("%s\n", r.message.c_str());
    ASSERT_FALSE(r.ok) << long_leg;
    EXPECT_EQ(r.leg, 0) << "the largest residual is on the long leg: " << r.message;
    EXPECT_NE(r.message.find(fmt::format("leg {}: the six lengths [{:.4f}, ", r.leg, long_leg)),
              std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("have no forward-kinematics solution"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("iterations from the neutral pose, largest residual"), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find(fmt::format("on leg {})", r.leg)), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("refusing to enable"), std::string::npos) << r.message;
  }
}
