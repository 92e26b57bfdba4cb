// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/motion_config.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "stewart/kinematics/kinematics.hpp"

namespace stewart::daemon {
namespace {

constexpr double kParkClearance = 0.010;  // default park pose: shortest leg this far above stroke_min [m]

double shortest_leg(const Kinematics& kin, const Pose& pose) {
  LegVector l;
  kin.inverse(pose, l);
  return l.minCoeff();
}

/// The neutral pose lowered until the shortest leg is kParkClearance above stroke_min (bisection on z).
Pose default_park_pose(const Kinematics& kin, const Pose& neutral) {
  const double target = kin.limits().stroke_min + kParkClearance;
  Pose pose = neutral;
  if (shortest_leg(kin, neutral) <= target) return neutral;
  double hi = neutral[2], lo = neutral[2] - 2.0 * (kin.limits().stroke_max - kin.limits().stroke_min);
  for (int i = 0; i < 60; ++i) {
    pose[2] = 0.5 * (lo + hi);
    (shortest_leg(kin, pose) > target ? hi : lo) = pose[2];
  }
  pose[2] = hi;
  return pose;
}

std::string stroke_problem(const Kinematics& kin, const Pose& pose) {
  LegVector l;
  kin.inverse(pose, l);
  if (kin.within_stroke(l)) return {};
  return fmt::format("leg lengths {:.4f} .. {:.4f} m leave the stroke [{}, {}] m", l.minCoeff(), l.maxCoeff(),
                     kin.limits().stroke_min, kin.limits().stroke_max);
}

}  // namespace

const char* to_string(InputLostAction action) noexcept {
  switch (action) {
    case InputLostAction::kHold:
      return "hold";
    case InputLostAction::kNeutral:
      return "neutral";
    case InputLostAction::kPark:
      return "park";
  }
  return "unknown";
}

MotionSettings load_motion_settings(const std::optional<ConfigNode>& node, const RigConfig& rig) {
  const Kinematics kin(rig.geometry);
  MotionSettings m;
  m.frame.neutral = rig.geometry.neutral_pose;
  if (node) {
    node->expect_only({"frame", "park", "park_limit_fraction", "input_lost"});
    if (const auto frame = node->find("frame")) {
      m.frame = load_pivot_frame_config(*frame, rig.geometry.neutral_pose);
      if (const auto problem = stroke_problem(kin, m.frame.neutral); !problem.empty()) {
        throw frame->error_at("neutral", "the neutral pose is outside the stroke: " + problem);
      }
    }
  }
  m.park_pose = default_park_pose(kin, m.frame.neutral);
  if (!node) return m;
  if (const auto park = node->find("park")) {
    m.park_pose = load_pose_keys(*park, m.frame.neutral);
    if (const auto problem = stroke_problem(kin, m.park_pose); !problem.empty()) {
      throw park->error("the park pose is outside the stroke: " + problem);
    }
  }
  // Above 0 and at most the full limits; below 5 % a park from the far end of the stroke takes minutes.
  m.park_limit_fraction = node->get_double_in("park_limit_fraction", 0.05, 1.0, m.park_limit_fraction);
  if (const auto lost = node->find("input_lost")) {
    lost->expect_only({"hold_s", "then"});
    m.input_lost_hold = lost->get_double_in("hold_s", 0.0, 3600.0, m.input_lost_hold);
    const std::string then = lost->get_string("then", to_string(m.input_lost));
    if (then == "hold") {
      m.input_lost = InputLostAction::kHold;
    } else if (then == "neutral") {
      m.input_lost = InputLostAction::kNeutral;
    } else if (then == "park") {
      m.input_lost = InputLostAction::kPark;
    } else {
      throw lost->error_at("then", fmt::format("'{}': expected hold, neutral or park", then));
    }
  }
  return m;
}

}  // namespace stewart::daemon
