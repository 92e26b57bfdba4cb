// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/pdo.hpp"

namespace stewart::canopen {

namespace {
can::CanFrame pdo_frame(std::uint32_t id, std::uint16_t word, std::int32_t position) noexcept {
  can::CanFrame f;
  f.id = id;
  f.dlc = 6;
  const auto p = static_cast<std::uint32_t>(position);
  f.data[0] = static_cast<std::uint8_t>(word & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(word >> 8);
  for (int i = 0; i < 4; ++i) f.data[2 + i] = static_cast<std::uint8_t>(p >> (8 * i));
  return f;
}

bool plain_6(const can::CanFrame& f) noexcept { return f.dlc == 6 && !f.extended && !f.rtr && !f.error; }
std::uint16_t word_of(const can::CanFrame& f) noexcept { return static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8)); }
std::int32_t position_of(const can::CanFrame& f) noexcept {
  std::uint32_t p = 0;
  for (int i = 0; i < 4; ++i) p |= static_cast<std::uint32_t>(f.data[2 + i]) << (8 * i);
  return static_cast<std::int32_t>(p);
}
}  // namespace

can::CanFrame encode_rpdo(NodeId node, const RxPdo& pdo) noexcept {
  return pdo_frame(cob::kRpdo1 + node, pdo.controlword, pdo.target_position);
}

std::optional<RxPdo> decode_rpdo(const can::CanFrame& frame) noexcept {
  if (classify_cob_id(frame.id).kind != CobKind::kRpdo1 || !plain_6(frame)) return std::nullopt;
  return RxPdo{word_of(frame), position_of(frame)};
}

can::CanFrame encode_tpdo(NodeId node, const TxPdo& pdo) noexcept {
  return pdo_frame(cob::kTpdo1 + node, pdo.statusword, pdo.actual_position);
}

std::optional<TxPdo> decode_tpdo(const can::CanFrame& frame) noexcept {
  if (classify_cob_id(frame.id).kind != CobKind::kTpdo1 || !plain_6(frame)) return std::nullopt;
  return TxPdo{word_of(frame), position_of(frame)};
}

}  // namespace stewart::canopen
