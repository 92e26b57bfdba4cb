// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/pivot_frame.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "stewart/kinematics/kinematics.hpp"

namespace stewart {
namespace {

constexpr double kDeg = 0.017453292519943295;

Pose rotation_pose(const AxisVector& v) noexcept {
  Pose x = Pose::Zero();
  x.tail<3>() = v.tail<3>();
  return x;
}

}  // namespace

PivotFrame::PivotFrame(const PivotFrameConfig& config) : config_(config) {
  if (!config.neutral.allFinite()) throw std::invalid_argument("pivot frame: neutral pose is not finite");
  if (!config.pivot.allFinite()) throw std::invalid_argument("pivot frame: pivot is not finite");
  for (int i = 0; i < 6; ++i) {
    const double s = config.scale[i], lo = config.min[i], hi = config.max[i];
    if (!std::isfinite(s) || s == 0.0) {
      throw std::invalid_argument(
          fmt::format("pivot frame: {} scale {} must be finite and non-zero", axis_name(i), s));
    }
    if (!(lo <= 0.0 && hi >= 0.0) || std::isnan(lo) || std::isnan(hi)) {
      throw std::invalid_argument(fmt::format(
          "pivot frame: {} limits [{}, {}] must contain 0 (the neutral pose)", axis_name(i), lo, hi));
    }
  }
  r0_ = rotation_matrix(config.neutral);
}

Pose PivotFrame::absolute_from_relative(const AxisVector& relative) const noexcept {
  const Mat3 rr = rotation_matrix(rotation_pose(relative));
  const Vec3& c = config_.pivot;
  const Vec3 d = relative.head<3>();
  const Vec3 p = config_.neutral.head<3>() + r0_ * (d + c - rr * c);
  return pose_from(p, r0_ * rr);
}

AxisVector PivotFrame::relative_from_absolute(const Pose& absolute) const noexcept {
  const Mat3 rr = r0_.transpose() * rotation_matrix(absolute);
  const Vec3& c = config_.pivot;
  const Vec3 d = r0_.transpose() * (absolute.head<3>() - config_.neutral.head<3>()) - c + rr * c;
  return pose_from(d, rr);
}

bool PivotFrame::to_absolute(const AxisVector& input, FrameTarget& out) const noexcept {
  if (!input.allFinite()) return false;
  std::uint8_t clipped = 0;
  AxisVector axes;
  for (int i = 0; i < 6; ++i) {
    const double v = input[i] * config_.scale[i];  // may overflow to +-inf: clipped like any large value
    axes[i] = std::clamp(v, config_.min[i], config_.max[i]);
    if (axes[i] != v) clipped = static_cast<std::uint8_t>(clipped | (1u << i));
  }
  out.axes = axes;
  out.clipped = clipped;
  out.pose = absolute_from_relative(axes);
  return true;
}

AxisVector PivotFrame::to_input(const Pose& absolute) const noexcept {
  return relative_from_absolute(absolute).cwiseQuotient(config_.scale);
}

Pose load_pose_keys(const ConfigNode& node, const Pose& fallback) {
  node.expect_only({"x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"});
  Pose pose;
  pose[0] = node.get_double_in("x", -10, 10, fallback[0]);
  pose[1] = node.get_double_in("y", -10, 10, fallback[1]);
  pose[2] = node.get_double_in("z", -10, 10, fallback[2]);
  pose[3] = node.get_double_in("roll_deg", -90, 90, fallback[3] / kDeg) * kDeg;
  pose[4] = node.get_double_in("pitch_deg", -89, 89, fallback[4] / kDeg) * kDeg;
  pose[5] = node.get_double_in("yaw_deg", -180, 180, fallback[5] / kDeg) * kDeg;
  return pose;
}

PivotFrameConfig load_pivot_frame_config(const ConfigNode& node, const Pose& fallback_neutral) {
  node.expect_only({"neutral", "pivot", "axes"});
  PivotFrameConfig config;
  config.neutral = fallback_neutral;
  if (const auto neutral = node.find("neutral")) config.neutral = load_pose_keys(*neutral, fallback_neutral);
  if (const auto pivot = node.find("pivot")) {
    const auto v = pivot->as_doubles(3);
    for (double x : v) {
      if (std::abs(x) > 10) throw pivot->error(fmt::format("pivot offset {} m is beyond 10 m", x));
    }
    config.pivot = Vec3(v[0], v[1], v[2]);
  }
  if (const auto axes = node.find("axes")) {
    axes->expect_only({"surge", "sway", "heave", "roll", "pitch", "yaw"});
    for (int i = 0; i < 6; ++i) {
      const auto axis = axes->find(axis_name(i));
      if (!axis) continue;
      const bool angle = i >= 3;
      const char* limits_key = angle ? "limits_deg" : "limits";
      if (angle) {
        axis->expect_only({"scale", "limits_deg"});
      } else {
        axis->expect_only({"scale", "limits"});
      }
      const double scale = axis->get_double_in("scale", -1e6, 1e6, 1.0);
      if (scale == 0.0) throw axis->error_at("scale", "must not be 0 (a negative scale flips the axis)");
      config.scale[i] = scale;
      if (const auto limits = axis->find(limits_key)) {
        const auto v = limits->as_doubles(2);
        if (!(v[0] <= 0.0 && v[1] >= 0.0 && v[0] < v[1])) {
          throw limits->error(
              fmt::format("expected [min, max] with min <= 0 <= max and min < max (the neutral "
                          "pose must be inside), got [{}, {}]",
                          v[0], v[1]));
        }
        const double unit = angle ? kDeg : 1.0;
        if (angle && (v[0] < -180 || v[1] > 180))
          throw limits->error("angle limits must lie within [-180, 180] deg");
        config.min[i] = v[0] * unit;
        config.max[i] = v[1] * unit;
      }
    }
  }
  return config;
}

}  // namespace stewart
