// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/can_bus.hpp"

namespace stewart::can {

const char* to_string(BusState state) noexcept {
  switch (state) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kErrorWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
    case BusState::kUnknown: return "unknown";
  }
  return "unknown";
}

}  // namespace stewart::can
