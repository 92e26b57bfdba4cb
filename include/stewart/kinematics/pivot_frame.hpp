// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Neutral-relative targets about a pivot point, as motion-simulator software sends them, and the
// absolute pose of the platform centre that the planner takes.
//
// Axes (an AxisVector, in the order of a pose vector): surge, sway, heave [m] along x, y, z and roll,
// pitch, yaw [rad] about x, y, z of the platform frame at the neutral pose, all describing the motion
// of the pivot (centre of rotation, e.g. near the occupant's head). The pivot is an offset c from the
// platform centre in the platform frame. With the neutral pose (p0, R0) and the relative motion
// (d, Rr), Rr = Rz(yaw) Ry(pitch) Rx(roll) (the convention of stewart/types.hpp):
//
//   pivot frame at neutral   F0 = (p0 + R0 c, R0)
//   pivot frame at target    F  = F0 * (d, Rr)        = (p0 + R0 (c + d), R0 Rr)
//   platform centre          R  = R0 Rr,   p = p0 + R0 (d + c - Rr c)
//
// and back: Rr = R0^T R, d = R0^T (p - p0) - c + Rr c. A pure rotation about the pivot leaves the pivot
// where it is and swings the centre on a sphere of radius |c| around it.
//
// Input axes are first multiplied by a per-axis scale (a negative scale flips a sender's sign
// convention), then clipped to per-axis limits [min, max] (in m or rad, after scaling).
//
// Set-up (the constructor, the config loader) may throw; every other member is noexcept, allocation
// free and safe on the RT thread.

#include <array>
#include <cstdint>

#include "stewart/config/config_node.hpp"
#include "stewart/kinematics/motion_axis.hpp"
#include "stewart/types.hpp"

namespace stewart {

/// [surge, sway, heave [m], roll, pitch, yaw [rad]] of the pivot relative to the neutral pose, indexed
/// by axis_index(Axis).
using AxisVector = Vec6;

struct PivotFrameConfig {
  Pose neutral = Pose::Zero();                  ///< absolute pose of the platform centre at neutral [m, rad]
  Vec3 pivot = Vec3::Zero();                    ///< pivot in the platform frame, from the platform centre [m]
  AxisVector scale = AxisVector::Ones();        ///< scaled axis = scale * input axis (non-zero, finite)
  AxisVector min = AxisVector::Constant(-1e9);  ///< per-axis lower limit after scaling [m, rad], <= 0
  AxisVector max = AxisVector::Constant(1e9);   ///< per-axis upper limit after scaling [m, rad], >= 0
};

/// The result of converting input axes: the absolute pose and which axes were clipped.
struct FrameTarget {
  Pose pose = Pose::Zero();              ///< absolute pose of the platform centre [m, rad]
  AxisVector axes = AxisVector::Zero();  ///< the scaled and clipped relative axes actually used
  std::uint8_t clipped = 0;              ///< bit i set: axis i was outside its limits and was clipped
};

class PivotFrame {
 public:
  /// Set-up: checks the config (finite values, non-zero scales, min <= 0 <= max); throws
  /// std::invalid_argument naming the bad value otherwise.
  explicit PivotFrame(const PivotFrameConfig& config);

  const PivotFrameConfig& config() const noexcept { return config_; }

  /// Pure geometry (no scale, no limits): the relative pivot motion -> absolute pose of the centre.
  Pose absolute_from_relative(const AxisVector& relative) const noexcept;
  /// Pure geometry: absolute pose of the centre -> relative pivot motion. Inverse of the above for
  /// |relative pitch| < 90 deg; yaw and roll come back in (-pi, pi].
  AxisVector relative_from_absolute(const Pose& absolute) const noexcept;

  /// Input axes (sender units) -> scaled, clipped to the limits -> absolute pose. False when an input
  /// is not finite (then `out` is left as it was).
  bool to_absolute(const AxisVector& input, FrameTarget& out) const noexcept;
  /// Absolute pose -> input axes (relative_from_absolute divided by the scale; no clipping).
  AxisVector to_input(const Pose& absolute) const noexcept;

 private:
  PivotFrameConfig config_;
  Mat3 r0_;  // rotation of the neutral pose
};

/// A pose written as {x, y, z [m], roll_deg, pitch_deg, yaw_deg} (every key optional: absent ones keep
/// `fallback`'s value). Throws ConfigError at file:line:key.
Pose load_pose_keys(const ConfigNode& node, const Pose& fallback);

/// Loads the frame section of a deployment config (all keys optional):
///
///   neutral: {x: 0, y: 0, z: 1.58, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}   # default: `fallback_neutral`
///   pivot: [0, 0, 1.0]                   # [m], platform frame, from the platform centre
///   axes:                                # per axis: scale (default 1) and limits (default none)
///     surge: {scale: 1.0, limits: [-0.15, 0.15]}        # [m] after scaling
///     roll:  {scale: 1.0, limits_deg: [-12, 12]}        # [deg] after scaling
///
/// Keys of `neutral` that are absent keep the value of `fallback_neutral` (normally the rig's). Throws
/// ConfigError at file:line:key.
PivotFrameConfig load_pivot_frame_config(const ConfigNode& node, const Pose& fallback_neutral);

}  // namespace stewart
