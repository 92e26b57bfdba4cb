// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the command server hands to the loop thread (through an SpscQueue) and what the loop answers.
// Plain fixed-size values: targets are validated off the RT thread first (planner::PreparedMove /
// PreparedSample), so the loop only adopts them.

#include <cstdint>

#include "daemon/protocol.hpp"
#include "stewart/planner/planner.hpp"

namespace stewart::daemon {

struct LoopCommand {
  enum class Kind : std::uint8_t {
    kEnable, kDisable, kReset, kMove, kStreamSample, kStop, kInjectFault, kShutdown, kEngage, kPark,
    kHomeDrives,
  };
  Kind kind = Kind::kStop;
  std::uint64_t ticket = 0;          ///< 0: no answer wanted
  planner::PreparedMove move;        ///< kMove (home is a move to the neutral pose)
  planner::PreparedSample sample;    ///< kStreamSample
  int drive = 0;                     ///< kInjectFault
  protocol::InjectedFault fault = protocol::InjectedFault::kFault;
};

struct LoopAck {
  std::uint64_t ticket = 0;
  protocol::ErrorCode code = protocol::ErrorCode::kOk;
  const char* message = "";  ///< static string (the loop cannot format)
};

}  // namespace stewart::daemon
