// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/can_error.hpp"

#include <linux/can/error.h>

#include <algorithm>

namespace stewart::can {

ErrorFrameInfo decode_error_frame(const CanFrame& frame) noexcept {
  ErrorFrameInfo info;
  if (!frame.error) return info;
  const std::uint32_t cls = frame.id;
  const auto& d = frame.data;
  if ((cls & CAN_ERR_CNT) != 0U) {
    info.has_counters = true;
    info.tec = d[6];
    info.rec = d[7];
  }
  info.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0U;
  info.no_ack = (cls & CAN_ERR_ACK) != 0U;
  info.bus_error = (cls & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) != 0U;
  if ((cls & CAN_ERR_CRTL) != 0U) {
    const std::uint8_t c = d[1];
    info.rx_overflow = (c & CAN_ERR_CRTL_RX_OVERFLOW) != 0U;
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      info.state_changed = true;
      info.state = BusState::kErrorPassive;
    } else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0U) {
      info.state_changed = true;
      info.state = BusState::kErrorWarning;
    } else if ((c & CAN_ERR_CRTL_ACTIVE) != 0U) {
      info.state_changed = true;
      info.state = BusState::kErrorActive;
    }
  }
  if ((cls & CAN_ERR_RESTARTED) != 0U) {
    info.state_changed = true;
    info.state = BusState::kErrorActive;
  }
  if ((cls & CAN_ERR_BUSOFF) != 0U) {  // bus-off outranks anything else in the same frame
    info.state_changed = true;
    info.state = BusState::kBusOff;
  }
  return info;
}

CanFrame make_state_error_frame(BusState state, std::uint16_t tec, std::uint16_t rec) noexcept {
  CanFrame f;
  f.error = true;
  f.dlc = CAN_ERR_DLC;
  f.id = CAN_ERR_CNT;
  f.data[6] = static_cast<std::uint8_t>(std::min<std::uint16_t>(tec, 255));
  f.data[7] = static_cast<std::uint8_t>(std::min<std::uint16_t>(rec, 255));
  switch (state) {
    case BusState::kErrorActive:
      f.id |= CAN_ERR_CRTL | CAN_ERR_RESTARTED;
      f.data[1] = CAN_ERR_CRTL_ACTIVE;
      break;
    case BusState::kErrorWarning:
      f.id |= CAN_ERR_CRTL;
      f.data[1] = CAN_ERR_CRTL_TX_WARNING;
      break;
    case BusState::kErrorPassive:
      f.id |= CAN_ERR_CRTL;
      f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
      break;
    case BusState::kBusOff:
      f.id |= CAN_ERR_BUSOFF;
      break;
    case BusState::kUnknown:
      break;
  }
  return f;
}

}  // namespace stewart::can
