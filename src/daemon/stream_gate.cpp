// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/stream_gate.hpp"

#include <fmt/format.h>

namespace stewart::daemon {

std::optional<protocol::Error> motion_refused(const Telemetry& t) {
  using protocol::ErrorCode;
  if (t.fault != FaultReason::kNone) {
    return protocol::Error{ErrorCode::kFaultLatched,
                           fmt::format("fault latched ({}): reset first", to_string(t.fault))};
  }
  if (t.power != PowerState::kEnabled) {
    return protocol::Error{ErrorCode::kNotEnabled,
                           fmt::format("the drives are {}: enable first", to_string(t.power))};
  }
  if (t.motion == MotionState::kEngaging || t.motion == MotionState::kParking) {
    return protocol::Error{ErrorCode::kBadState,
                           fmt::format("the platform is {}: wait until it is engaged", to_string(t.motion))};
  }
  return std::nullopt;
}

std::optional<protocol::Error> StreamGate::check(const Telemetry& t, double sample_t, Clock::time_point now,
                                                 planner::StreamMode mode) const {
  using protocol::ErrorCode;
  if (auto refused = motion_refused(t)) return refused;
  const bool same = same_stream(now);
  const bool at_rest = t.sdot == 0.0 && (t.planner_status == planner::Status::kIdle ||
                                         t.planner_status == planner::Status::kFinished ||
                                         t.planner_status == planner::Status::kStreamWaiting);
  if (!same && !at_rest && mode == planner::StreamMode::kPath) {
    return protocol::Error{
        ErrorCode::kBadState,
        fmt::format("stream: a new stream starts at rest, but the platform is {} (a move is running, or the "
                    "previous stream timed out after {} ms without samples and is coming to rest)",
                    planner::to_string(t.planner_status), timeout_.count() * 1e3)};
  }
  if (same && sample_t <= last_t_) {
    return protocol::Error{
        ErrorCode::kStreamOrder,
        fmt::format("stream: t = {} s is not after the previous sample's t = {} s", sample_t, last_t_)};
  }
  return std::nullopt;
}

}  // namespace stewart::daemon
