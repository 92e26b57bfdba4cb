// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The two process data objects stewartd uses per drive (docs/design.md, bus budget): one 6-byte RPDO
// (controlword 0x6040 + target position 0x607A) and one 6-byte TPDO (statusword 0x6041 + actual
// position 0x6064), both synchronous (transmission type 1). RT-safe: noexcept, no allocation.

#include <cstdint>
#include <optional>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/cob_id.hpp"

namespace stewart::canopen {

/// A PDO mapping entry: index << 16 | sub << 8 | length in bits.
constexpr std::uint32_t mapping_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

inline constexpr std::uint32_t kMapControlword = mapping_entry(0x6040, 0, 16);
inline constexpr std::uint32_t kMapTargetPosition = mapping_entry(0x607A, 0, 32);
inline constexpr std::uint32_t kMapStatusword = mapping_entry(0x6041, 0, 16);
inline constexpr std::uint32_t kMapActualPosition = mapping_entry(0x6064, 0, 32);
/// COB-ID bit 31: the PDO does not exist / is not valid.
inline constexpr std::uint32_t kPdoInvalid = 0x80000000u;
/// Transmission type 1: synchronous, every SYNC.
inline constexpr std::uint8_t kSyncEveryCycle = 1;

struct RxPdo {  ///< master -> drive
  std::uint16_t controlword = 0;
  std::int32_t target_position = 0;  ///< [counts]
};
struct TxPdo {  ///< drive -> master
  std::uint16_t statusword = 0;
  std::int32_t actual_position = 0;  ///< [counts]
};

can::CanFrame encode_rpdo(NodeId node, const RxPdo& pdo) noexcept;
/// nullopt unless id 0x200 + node (any node 1..127) and dlc 6.
std::optional<RxPdo> decode_rpdo(const can::CanFrame& frame) noexcept;
can::CanFrame encode_tpdo(NodeId node, const TxPdo& pdo) noexcept;
/// nullopt unless id 0x180 + node and dlc 6.
std::optional<TxPdo> decode_tpdo(const can::CanFrame& frame) noexcept;

}  // namespace stewart::canopen
