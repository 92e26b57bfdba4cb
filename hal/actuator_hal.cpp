// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/actuator_hal.hpp"

namespace stewart::hal {

const char* to_string(ReferenceState state) noexcept {
  switch (state) {
    case ReferenceState::kAbsolute:
      return "absolute";
    case ReferenceState::kNotHomed:
      return "not_homed";
    case ReferenceState::kWaiting:
      return "waiting";
    case ReferenceState::kHoming:
      return "homing";
    case ReferenceState::kHomed:
      return "homed";
    case ReferenceState::kError:
      return "homing_error";
    case ReferenceState::kTimeout:
      return "homing_timeout";
  }
  return "?";
}

const char* to_string(DriveState state) noexcept {
  switch (state) {
    case DriveState::kOffline: return "offline";
    case DriveState::kDisabled: return "disabled";
    case DriveState::kEnabling: return "enabling";
    case DriveState::kEnabled: return "enabled";
    case DriveState::kQuickStop: return "quick_stop";
    case DriveState::kFault: return "fault";
  }
  return "unknown";
}

const char* to_string(LegFault fault) noexcept {
  switch (fault) {
    case LegFault::kNone:
      return "none";
    case LegFault::kDriveFault:
      return "drive_fault";
    case LegFault::kDriveLost:
      return "drive_lost";
    case LegFault::kFeedbackLate:
      return "feedback_late";
    case LegFault::kDriveRebooted:
      return "drive_rebooted";
    case LegFault::kFollowingError:
      return "following_error";
    case LegFault::kCommandOutsideStroke:
      return "command_outside_stroke";
    case LegFault::kCommandStep:
      return "command_step";
    case LegFault::kSendFailed:
      return "send_failed";
    case LegFault::kBusOff:
      return "bus_off";
    case LegFault::kEmcyWarning:
      return "emcy_warning";
    case LegFault::kEnableTimeout:
      return "enable_timeout";
  }
  return "unknown";
}

StopClass stop_class(LegFault fault) noexcept {
  switch (fault) {
    // The drive still takes RPDOs and follows: a stop on the path is possible and kinder to the rig.
    case LegFault::kNone:
    case LegFault::kFeedbackLate:
    case LegFault::kEmcyWarning:
      return StopClass::kPathStop;
    // A leg that does not follow, or commands that cannot be trusted or do not arrive.
    case LegFault::kDriveFault:
    case LegFault::kDriveLost:
    case LegFault::kDriveRebooted:
    case LegFault::kFollowingError:
    case LegFault::kCommandOutsideStroke:
    case LegFault::kCommandStep:
    case LegFault::kSendFailed:
    case LegFault::kBusOff:
    case LegFault::kEnableTimeout:
      return StopClass::kQuickStop;
  }
  return StopClass::kQuickStop;
}

const char* to_string(StopClass stop) noexcept {
  return stop == StopClass::kPathStop ? "path_stop" : "quick_stop";
}

}  // namespace stewart::hal
