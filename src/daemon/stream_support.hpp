// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Which stream modes (path, follow) the planner takes on this rig. The daemon does not know the
// planner's rules for that: it asks a planner of the same configuration once at start-up, by pushing
// one sample at rest at the neutral pose per mode, and keeps what push_sample() answered. A stream
// request of a refused mode (socket) is then answered with that reason, and an input that only
// streams (inputs.udp) is a start-up error, so that nothing moves on samples the planner would drop.
// Set-up only (allocates); the answers are read-only afterwards.

#include <string>

#include "stewart/planner/planner.hpp"

namespace stewart::daemon {

struct StreamSupport {
  planner::SampleResult path = planner::SampleResult::kAccepted;
  planner::SampleResult follow = planner::SampleResult::kAccepted;
  double jerk_limit = 0;  ///< the planner's leg jerk limit [m/s^3] (infinity: none), for the reason text

  planner::SampleResult result(planner::StreamMode mode) const noexcept {
    return mode == planner::StreamMode::kFollow ? follow : path;
  }
  bool accepts(planner::StreamMode mode) const noexcept {
    return result(mode) == planner::SampleResult::kAccepted;
  }
  /// Empty when `mode` is accepted; otherwise why not, with the planner's result name.
  std::string refusal(planner::StreamMode mode) const;
  /// One line for --check-config: the accepted modes, and the reason for each refused one.
  std::string summary() const;
};

/// Asks a fresh planner over the daemon's models and config for each mode. Throws std::runtime_error
/// when that planner cannot be reset at `neutral` or the sample there is not valid.
StreamSupport probe_stream_support(const Kinematics& kinematics, const WorkspaceMap* map,
                                   const VelocityRegulation& regulation, const planner::PlannerConfig& config,
                                   const Pose& neutral);

}  // namespace stewart::daemon
