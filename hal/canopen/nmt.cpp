// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/nmt.hpp"

namespace stewart::canopen {

const char* to_string(NmtCommand command) noexcept {
  switch (command) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kEnterPreOperational: return "enter pre-operational";
    case NmtCommand::kResetNode: return "reset node";
    case NmtCommand::kResetCommunication: return "reset communication";
  }
  return "unknown NMT command";
}

const char* to_string(NmtState state) noexcept {
  switch (state) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown NMT state";
}

can::CanFrame encode_nmt(NmtCommand command, NodeId node) noexcept {
  can::CanFrame f;
  f.id = cob::kNmt;
  f.dlc = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

std::optional<NmtMessage> decode_nmt(const can::CanFrame& frame) noexcept {
  if (frame.id != cob::kNmt || frame.extended || frame.rtr || frame.error || frame.dlc != 2) return std::nullopt;
  switch (frame.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82:
      return NmtMessage{static_cast<NmtCommand>(frame.data[0]), frame.data[1]};
    default: return std::nullopt;
  }
}

can::CanFrame encode_heartbeat(NodeId node, NmtState state) noexcept {
  can::CanFrame f;
  f.id = cob::kHeartbeat + node;
  f.dlc = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const can::CanFrame& frame) noexcept {
  const CobInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kHeartbeat || frame.extended || frame.rtr || frame.error || frame.dlc != 1) {
    return std::nullopt;
  }
  const auto s = static_cast<std::uint8_t>(frame.data[0] & 0x7F);
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F: return Heartbeat{info.node, static_cast<NmtState>(s)};
    default: return std::nullopt;
  }
}

can::CanFrame encode_sync() noexcept {
  can::CanFrame f;
  f.id = cob::kSync;
  f.dlc = 0;
  return f;
}

bool is_sync(const can::CanFrame& frame) noexcept {
  return frame.id == cob::kSync && !frame.extended && !frame.rtr && !frame.error && frame.dlc <= 1;
}

}  // namespace stewart::canopen
