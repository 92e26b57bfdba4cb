// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Network management frames (CiA 301): NMT node control, heartbeat (and boot-up), SYNC.
// Encoders and decoders are RT-safe: noexcept, no allocation.

#include <cstdint>
#include <optional>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/cob_id.hpp"

namespace stewart::canopen {

/// NMT command specifiers (byte 0 of an NMT frame).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// NMT state of a node as carried by its heartbeat (bit 7 masked off).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

const char* to_string(NmtCommand command) noexcept;
const char* to_string(NmtState state) noexcept;

struct NmtMessage {
  NmtCommand command = NmtCommand::kStart;
  NodeId node = 0;  ///< 0 = all nodes
};

/// NMT node control frame: id 0x000, 2 bytes {command, node}.
can::CanFrame encode_nmt(NmtCommand command, NodeId node) noexcept;
/// nullopt unless id 0x000, dlc 2 and a known command.
std::optional<NmtMessage> decode_nmt(const can::CanFrame& frame) noexcept;

/// Heartbeat of `node` (0x700 + node, 1 byte state). A boot-up message is a heartbeat with state 0.
can::CanFrame encode_heartbeat(NodeId node, NmtState state) noexcept;
struct Heartbeat {
  NodeId node = 0;
  NmtState state = NmtState::kBootUp;
};
/// nullopt unless id 0x701..0x77F, dlc 1 and a known state.
std::optional<Heartbeat> decode_heartbeat(const can::CanFrame& frame) noexcept;

/// SYNC: id 0x080, no data (the counter variant is not used).
can::CanFrame encode_sync() noexcept;
bool is_sync(const can::CanFrame& frame) noexcept;

}  // namespace stewart::canopen
