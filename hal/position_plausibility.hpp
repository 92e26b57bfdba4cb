// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The start-up check of the six lengths absolute encoders report (canopen.position_reference.encoder:
// absolute), after the drives are configured and before anything is enabled: every length within the
// stroke, the forward kinematics of the six converging to a pose, that pose within the joint limits
// and inside the workspace map. A drive on the wrong leg, a wrong encoder offset or a faulty encoder
// shows here, before the planner would start from a pose the platform is not in. Set-up code
// (allocates the message); docs/canopen.md "Position reference".

#include <string>

#include "stewart/kinematics/kinematics.hpp"
#include "stewart/types.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart::hal {

struct PlausibilityResult {
  bool ok = true;
  int leg = -1;              ///< the leg named in the message (-1: ok)
  std::string message;       ///< what was wrong, with the figures; empty when ok
  Pose pose = Pose::Zero();  ///< the FK pose when it converged
};

/// `lengths` [m] as read from 0x6064; FK starts at `seed` (the neutral pose). `map` may be null (no
/// workspace check). The message names the leg: the one outside the stroke, else the one with the
/// largest FK residual, else the one farthest from its length at the seed.
PlausibilityResult check_absolute_positions(const LegVector& lengths, const Kinematics& kinematics,
                                            const WorkspaceMap* map, const Pose& seed);

}  // namespace stewart::hal
