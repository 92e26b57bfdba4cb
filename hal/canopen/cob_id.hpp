// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// CANopen (CiA 301) predefined connection set: COB-ID = function code + node id. RT-safe constexpr helpers.

#include <cstdint>
#include <optional>

namespace stewart::canopen {

/// Node id of a CANopen device, 1..127.
using NodeId = std::uint8_t;

inline constexpr NodeId kMaxNodeId = 127;

namespace cob {
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcy = 0x080;       ///< + node
inline constexpr std::uint32_t kTpdo1 = 0x180;      ///< + node (drive -> master)
inline constexpr std::uint32_t kRpdo1 = 0x200;      ///< + node (master -> drive)
inline constexpr std::uint32_t kTpdo2 = 0x280;
inline constexpr std::uint32_t kRpdo2 = 0x300;
inline constexpr std::uint32_t kTpdo3 = 0x380;
inline constexpr std::uint32_t kRpdo3 = 0x400;
inline constexpr std::uint32_t kTpdo4 = 0x480;
inline constexpr std::uint32_t kRpdo4 = 0x500;
inline constexpr std::uint32_t kSdoResponse = 0x580;  ///< + node (server -> client)
inline constexpr std::uint32_t kSdoRequest = 0x600;   ///< + node (client -> server)
inline constexpr std::uint32_t kHeartbeat = 0x700;    ///< + node
}  // namespace cob

/// Kind of a received 11-bit COB-ID in the predefined connection set.
enum class CobKind : std::uint8_t { kNmt, kSync, kEmcy, kTpdo1, kRpdo1, kSdoResponse, kSdoRequest, kHeartbeat, kOther };

struct CobInfo {
  CobKind kind = CobKind::kOther;
  NodeId node = 0;  ///< 0 for NMT / SYNC / other
};

/// Classifies an 11-bit COB-ID. RT-safe.
constexpr CobInfo classify_cob_id(std::uint32_t id) noexcept {
  if (id == cob::kNmt) return {CobKind::kNmt, 0};
  if (id == cob::kSync) return {CobKind::kSync, 0};
  const auto node = static_cast<NodeId>(id & 0x7F);
  if (node == 0 || id > 0x7FF) return {CobKind::kOther, 0};
  switch (id & 0x780) {
    case cob::kEmcy: return {CobKind::kEmcy, node};
    case cob::kTpdo1: return {CobKind::kTpdo1, node};
    case cob::kRpdo1: return {CobKind::kRpdo1, node};
    case cob::kSdoResponse: return {CobKind::kSdoResponse, node};
    case cob::kSdoRequest: return {CobKind::kSdoRequest, node};
    case cob::kHeartbeat: return {CobKind::kHeartbeat, node};
    default: return {CobKind::kOther, node};
  }
}

constexpr bool valid_node_id(int node) noexcept { return node >= 1 && node <= kMaxNodeId; }

}  // namespace stewart::canopen
