// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Neutral-relative frames about a pivot point (stewart/kinematics/pivot_frame.hpp): round trips on random
// frames and targets (count and seed from the command line), the platform's leg lengths against an
// independent construction with Eigen transforms, a pure roll about a pivot 1 m above the centre in
// closed form, scale and limits with hostile inputs, the config loader's errors, and no allocation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "kinematics/paper_rig.hpp"
#include "stewart/kinematics/pivot_frame.hpp"
#include "support/allocation_counter.hpp"
#include "support/property_args.hpp"

namespace stewart {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A random frame: neutral near the rig's (tilted up to 10 deg), pivot up to 1.5 m away, scales of
/// either sign from 0.1 to 10.
PivotFrameConfig random_frame(std::mt19937_64& rng) {
  PivotFrameConfig c;
  c.neutral = test::random_pose(rng, test::paper_rig().geometry.neutral_pose);
  c.pivot = Vec3(0.5 * test::unit(rng), 0.5 * test::unit(rng), 1.5 * test::unit(rng));
  for (int i = 0; i < 6; ++i) {
    const double magnitude = std::pow(10.0, test::unit(rng));
    c.scale[i] = test::unit(rng) < 0 ? -magnitude : magnitude;
  }
  return c;
}

/// Random relative motion: +-0.3 m, roll and yaw +-60 deg, pitch +-60 deg (away from the Euler singularity).
AxisVector random_relative(std::mt19937_64& rng) {
  AxisVector v;
  for (int i = 0; i < 3; ++i) v[i] = 0.3 * test::unit(rng);
  for (int i = 3; i < 6; ++i) v[i] = (kPi / 3) * test::unit(rng);
  return v;
}

/// The same transform built independently: base <- neutral <- pivot <- relative motion <- centre.
Eigen::Isometry3d expected_centre(const PivotFrameConfig& c, const AxisVector& v) {
  auto rot = [](double roll, double pitch, double yaw) {
    return Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                           Eigen::AngleAxisd(roll, Vec3::UnitX()));
  };
  Eigen::Isometry3d neutral = Eigen::Isometry3d::Identity();
  neutral.translate(c.neutral.head<3>()).rotate(rot(c.neutral[3], c.neutral[4], c.neutral[5]));
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.translate(Vec3(v.head<3>())).rotate(rot(v[3], v[4], v[5]));
  return neutral * Eigen::Translation3d(c.pivot) * motion * Eigen::Translation3d(-c.pivot);
}

double angle_error(const Pose& a, const Pose& b) {
  // Compare orientations by their rotation matrices (Euler angles wrap).
  return (rotation_matrix(a) - rotation_matrix(b)).cwiseAbs().maxCoeff();
}

TEST(PivotFrameProperty, RoundTripsAndIndependentConstruction) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  const Kinematics kin(test::paper_rig().geometry);
  double worst_relative = 0, worst_absolute = 0, worst_legs = 0;
  for (std::uint64_t n = 0; n < args.count; ++n) {
    const PivotFrameConfig config = random_frame(rng);
    const PivotFrame frame(config);
    const AxisVector v = random_relative(rng);

    // relative -> absolute -> relative
    const Pose x = frame.absolute_from_relative(v);
    const AxisVector back = frame.relative_from_absolute(x);
    const double e_rel = (back - v).cwiseAbs().maxCoeff();
    ASSERT_LT(e_rel, 1e-12) << "seed " << args.seed << " case " << n;
    worst_relative = std::max(worst_relative, e_rel);

    // The centre where the independent construction puts it; the pivot where the relative motion says.
    const Eigen::Isometry3d T = expected_centre(config, v);
    ASSERT_LT((x.head<3>() - T.translation()).cwiseAbs().maxCoeff(), 1e-12)
        << "seed " << args.seed << " case " << n;
    ASSERT_LT((rotation_matrix(x) - T.linear()).cwiseAbs().maxCoeff(), 1e-12)
        << "seed " << args.seed << " case " << n;
    const Vec3 pivot_now = x.head<3>() + rotation_matrix(x) * config.pivot;
    const Vec3 pivot_expected =
        config.neutral.head<3>() + rotation_matrix(config.neutral) * (config.pivot + v.head<3>());
    ASSERT_LT((pivot_now - pivot_expected).cwiseAbs().maxCoeff(), 1e-12)
        << "seed " << args.seed << " case " << n;

    // Against the kinematics: the six leg lengths of the pose equal those of the transformed joints.
    LegVector l;
    kin.inverse(x, l);
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double expected = (T * kin.geometry().platform_joints[i] - kin.geometry().base_joints[i]).norm();
      const double e = std::abs(l[static_cast<Eigen::Index>(i)] - expected);
      ASSERT_LT(e, 1e-12) << "seed " << args.seed << " case " << n << " leg " << i;
      worst_legs = std::max(worst_legs, e);
    }

    // absolute -> relative -> absolute, from a random absolute pose
    const Pose y = test::random_pose(rng, config.neutral);
    const Pose y_back = frame.absolute_from_relative(frame.relative_from_absolute(y));
    const double e_abs =
        std::max((y_back.head<3>() - y.head<3>()).cwiseAbs().maxCoeff(), angle_error(y_back, y));
    ASSERT_LT(e_abs, 1e-12) << "seed " << args.seed << " case " << n;
    worst_absolute = std::max(worst_absolute, e_abs);

    // input units: to_absolute(to_input(x)) == x with unlimited axes
    FrameTarget target;
    ASSERT_TRUE(frame.to_absolute(frame.to_input(x), target));
    ASSERT_EQ(target.clipped, 0);
    ASSERT_LT((target.pose.head<3>() - x.head<3>()).cwiseAbs().maxCoeff(), 1e-12);
    ASSERT_LT(angle_error(target.pose, x), 1e-12);
  }
  std::printf("pivot frame round trips, %llu cases: worst relative %.1e, absolute %.1e, legs %.1e\n",
              static_cast<unsigned long long>(args.count), worst_relative, worst_absolute, worst_legs);
}

TEST(PivotFrameProperty, LimitsClipAndHostileInputsAreRefused) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed + 1);
  const double kHostile[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e308, -1e308};
  for (std::uint64_t n = 0; n < args.count; ++n) {
    PivotFrameConfig config = random_frame(rng);
    for (int i = 0; i < 6; ++i) {
      config.min[i] = -(i < 3 ? 0.2 : 0.3) * (0.05 + std::abs(test::unit(rng)));
      config.max[i] = (i < 3 ? 0.2 : 0.3) * (0.05 + std::abs(test::unit(rng)));
    }
    const PivotFrame frame(config);
    AxisVector input;
    for (int i = 0; i < 6; ++i) input[i] = 0.5 * test::unit(rng) / std::abs(config.scale[i]);
    FrameTarget out;
    ASSERT_TRUE(frame.to_absolute(input, out));
    for (int i = 0; i < 6; ++i) {
      const double scaled = input[i] * config.scale[i];
      const bool outside = scaled < config.min[i] || scaled > config.max[i];
      ASSERT_EQ((out.clipped >> i) & 1, outside ? 1 : 0)
          << "seed " << args.seed << " case " << n << " axis " << i;
      ASSERT_GE(out.axes[i], config.min[i]);
      ASSERT_LE(out.axes[i], config.max[i]);
      if (!outside) {
        ASSERT_EQ(out.axes[i], scaled);
      }
    }
    ASSERT_LT((frame.relative_from_absolute(out.pose) - out.axes).cwiseAbs().maxCoeff(), 1e-12);
    // One hostile value anywhere: refused, `out` untouched.
    AxisVector bad = input;
    const int axis = static_cast<int>(rng() % 6);
    bad[axis] = kHostile[rng() % std::size(kHostile)];
    const FrameTarget before = out;
    config.scale[axis] = 10.0;  // 1e308 * 10 overflows to infinity
    const PivotFrame loud(config);
    const bool accepted = loud.to_absolute(bad, out);
    if (std::isfinite(bad[axis])) {
      // Finite but huge (overflowing once scaled): clipped to the limit like any value beyond it.
      ASSERT_TRUE(accepted);
      ASSERT_EQ((out.clipped >> axis) & 1, 1);
      ASSERT_EQ(out.axes[axis], bad[axis] > 0 ? config.max[axis] : config.min[axis]);
    } else {
      ASSERT_FALSE(accepted) << "axis " << axis << " value " << bad[axis];
      ASSERT_EQ(out.pose, before.pose);
      ASSERT_EQ(out.clipped, before.clipped);
    }
  }
}

TEST(PivotFrame, PureRollAboutAPivotOneMetreAboveTheCentre) {
  // Neutral at z = 1.58 m, pivot 1 m above the centre. A roll phi about the pivot keeps the pivot at
  // (0, 0, 2.58) and puts the centre, 1 m below it along the tilted platform z axis, at
  // (0, sin phi, 2.58 - cos phi), with the platform rolled by phi.
  PivotFrameConfig config;
  config.neutral = test::paper_rig().geometry.neutral_pose;
  config.pivot = Vec3(0, 0, 1.0);
  const PivotFrame frame(config);
  for (double deg : {-20.0, -5.0, 1.0, 10.0, 30.0}) {
    const double phi = deg * kPi / 180;
    AxisVector v = AxisVector::Zero();
    v[axis_index(Axis::kRoll)] = phi;
    const Pose x = frame.absolute_from_relative(v);
    EXPECT_NEAR(x[0], 0.0, 1e-15) << deg;
    EXPECT_NEAR(x[1], std::sin(phi), 1e-15) << deg;
    EXPECT_NEAR(x[2], 1.58 + 1.0 - std::cos(phi), 1e-15) << deg;
    EXPECT_NEAR(x[3], phi, 1e-15) << deg;
    EXPECT_NEAR(x[4], 0.0, 1e-15) << deg;
    EXPECT_NEAR(x[5], 0.0, 1e-15) << deg;
  }
  // A pure pitch theta: the centre goes to (-sin theta, 0, 2.58 - cos theta).
  AxisVector v = AxisVector::Zero();
  v[axis_index(Axis::kPitch)] = 0.2;
  const Pose x = frame.absolute_from_relative(v);
  EXPECT_NEAR(x[0], -std::sin(0.2), 1e-15);
  EXPECT_NEAR(x[2], 2.58 - std::cos(0.2), 1e-15);
  // A pivot at the centre: rotation leaves the centre where it is.
  config.pivot = Vec3::Zero();
  const Pose y = PivotFrame(config).absolute_from_relative(v);
  EXPECT_NEAR((y.head<3>() - config.neutral.head<3>()).norm(), 0.0, 1e-15);
  // Heave is along the neutral platform's z: with a neutral yawed 90 deg, surge goes along base y.
  config.neutral[5] = kPi / 2;
  AxisVector surge = AxisVector::Zero();
  surge[axis_index(Axis::kSurge)] = 0.1;
  const Pose z = PivotFrame(config).absolute_from_relative(surge);
  EXPECT_NEAR(z[0], 0.0, 1e-15);
  EXPECT_NEAR(z[1], 0.1, 1e-15);
}

TEST(PivotFrame, ConversionAllocatesNothing) {
  PivotFrameConfig config;
  config.neutral = test::paper_rig().geometry.neutral_pose;
  config.pivot = Vec3(0.1, 0, 0.9);
  config.min.setConstant(-0.1);
  config.max.setConstant(0.1);
  const PivotFrame frame(config);
  FrameTarget out;
  AxisVector v;
  v << 0.05, -0.2, 0.01, 0.02, 0.3, -0.01;
  test::AllocationGuard guard;
  bool ok = true;
  for (int k = 0; k < 100; ++k) {
    ok = frame.to_absolute(v, out) && ok;
    v = frame.to_input(out.pose) * 0.99;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(ok);
}

TEST(PivotFrame, BadConfigsAreRefused) {
  PivotFrameConfig config;
  config.scale[2] = 0;
  EXPECT_THROW(PivotFrame{config}, std::invalid_argument);
  config.scale[2] = 1;
  config.min[4] = 0.1;  // neutral outside
  EXPECT_THROW(PivotFrame{config}, std::invalid_argument);
}

std::string load_error(const std::string& yaml) {
  try {
    load_pivot_frame_config(ConfigNode::parse(yaml, "frame.yaml").at("frame"), Pose::Zero());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PivotFrameConfigLoader, ReadsEveryKey) {
  const PivotFrameConfig c =
      load_pivot_frame_config(ConfigNode::parse("frame:\n"
                                                "  neutral: {z: 1.5, pitch_deg: 2}\n"
                                                "  pivot: [0.1, 0, 1.0]\n"
                                                "  axes:\n"
                                                "    surge: {scale: -2, limits: [-0.1, 0.15]}\n"
                                                "    yaw: {limits_deg: [-20, 30]}\n",
                                                "frame.yaml")
                                  .at("frame"),
                              test::paper_rig().geometry.neutral_pose);
  EXPECT_DOUBLE_EQ(c.neutral[2], 1.5);
  EXPECT_DOUBLE_EQ(c.neutral[4], 2 * kPi / 180);
  EXPECT_DOUBLE_EQ(c.neutral[0], 0.0);
  EXPECT_EQ(c.pivot, Vec3(0.1, 0, 1.0));
  EXPECT_DOUBLE_EQ(c.scale[0], -2);
  EXPECT_DOUBLE_EQ(c.min[0], -0.1);
  EXPECT_DOUBLE_EQ(c.max[0], 0.15);
  EXPECT_DOUBLE_EQ(c.scale[5], 1);
  EXPECT_NEAR(c.max[5], 30 * kPi / 180, 1e-15);
  EXPECT_GT(c.max[3], 1e8);  // absent axis: no limit of its own
}

TEST(PivotFrameConfigLoader, ErrorsNameFileLineAndKey) {
  EXPECT_NE(load_error("frame:\n  axes:\n    roll: {limits: [-1, 1]}\n").find("frame.yaml:3"),
            std::string::npos);
  EXPECT_NE(load_error("frame:\n  axes:\n    roll: {limits: [-1, 1]}\n").find("limits"), std::string::npos);
  EXPECT_NE(load_error("frame:\n  axes:\n    heave: {scale: 0}\n").find("frame.axes.heave.scale"),
            std::string::npos);
  EXPECT_NE(load_error("frame:\n  axes:\n    heave: {limits: [0.1, 0.2]}\n").find("min <= 0 <= max"),
            std::string::npos);
  EXPECT_NE(load_error("frame:\n  pivot: [0, 1]\n").find("frame.pivot"), std::string::npos);
  EXPECT_NE(load_error("frame:\n  axes:\n    swya: {scale: 1}\n").find("swya"), std::string::npos);
  EXPECT_NE(load_error("frame:\n  neutral: {z: .nan}\n").find("frame.neutral.z"), std::string::npos);
  EXPECT_EQ(load_error("frame:\n  axes:\n    sway: {scale: -1, limits: [-0.1, 0.1]}\n"), "");
}

}  // namespace
}  // namespace stewart

STEWART_PROPERTY_MAIN()
