// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The `motion:` section of the deployment config: how a motion simulator is operated. The frame of
// neutral-relative targets (stewart/kinematics/pivot_frame.hpp), the park pose for boarding and
// power-off, the reduced limits used to park, and what happens when the input goes silent.
//
//   motion:
//     frame:                          # neutral pose, pivot, per-axis scale and limits (pivot_frame.hpp)
//       pivot: [0, 0, 1.0]
//       axes: {heave: {limits: [-0.12, 0.12]}, roll: {limits_deg: [-10, 10]}}
//     park: {z: 1.45}                 # x y z [m] roll_deg pitch_deg yaw_deg; absent keys: the neutral's
//     park_limit_fraction: 0.3        # park at this fraction of the leg velocity and acceleration limits
//     input_lost: {hold_s: 2.0, then: neutral}   # keep the last target this long, then hold | neutral | park
//
// Every key is optional (input_lost defaults to hold: the platform stays at the last sample). Without `park`,
// the park pose is the neutral pose lowered until the shortest leg is 10 mm above stroke_min. Set-up only:
// throws ConfigError at file:line:key.

#include <optional>

#include "stewart/config/config_node.hpp"
#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/pivot_frame.hpp"

namespace stewart::daemon {

/// What the controller does once the input has been silent for `input_lost_hold` while engaged.
enum class InputLostAction : std::uint8_t {
  kHold,     ///< stay at the last target
  kNeutral,  ///< move to the neutral pose (full limits)
  kPark,     ///< park: move to the park pose at the reduced limits, then disable
};
const char* to_string(InputLostAction action) noexcept;

struct MotionSettings {
  PivotFrameConfig frame;                               ///< frame.neutral is also the home / engage pose
  Pose park_pose = Pose::Zero();                        ///< absolute [m, rad]
  double park_limit_fraction = 0.3;                     ///< (0, 1]
  double input_lost_hold = 2.0;                         ///< [s]
  InputLostAction input_lost = InputLostAction::kHold;  ///< default: nothing moves unless asked
};

/// Loads `motion:` (absent: every default, from the rig's neutral pose). Checks that the neutral and
/// park poses lie inside the stroke.
MotionSettings load_motion_settings(const std::optional<ConfigNode>& node, const RigConfig& rig);

}  // namespace stewart::daemon
