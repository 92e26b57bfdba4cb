// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/emcy.hpp"

namespace stewart::canopen {

can::CanFrame encode_emcy(const Emcy& emcy) noexcept {
  can::CanFrame f;
  f.id = cob::kEmcy + emcy.node;
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(emcy.code & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(emcy.code >> 8);
  f.data[2] = emcy.register_;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = emcy.vendor[i];
  return f;
}

std::optional<Emcy> decode_emcy(const can::CanFrame& frame) noexcept {
  const CobInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kEmcy || frame.extended || frame.rtr || frame.error || frame.dlc != 8) return std::nullopt;
  Emcy e;
  e.node = info.node;
  e.code = static_cast<std::uint16_t>(frame.data[0] | (frame.data[1] << 8));
  e.register_ = frame.data[2];
  for (std::size_t i = 0; i < 5; ++i) e.vendor[i] = frame.data[3 + i];
  return e;
}

const char* emcy_code_name(std::uint16_t code) noexcept {
  switch (code) {
    case emcy_code::kNoError: return "no error (reset)";
    case emcy_code::kHeartbeat: return "heartbeat / life guard error";
    case emcy_code::kBusOffRecovered: return "recovered from bus-off";
    case emcy_code::kRpdoTimeout: return "RPDO time-out";
    case emcy_code::kFollowingError: return "following error";
    default: break;
  }
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code >> 8) == 0x81 ? "communication" : (code >> 8) == 0x82 ? "protocol error" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return "additional functions";
    case 0xFF: return "device specific";
    default: return "unknown error code";
  }
}

}  // namespace stewart::canopen
