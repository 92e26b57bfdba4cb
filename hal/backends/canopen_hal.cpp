// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/backends/canopen_hal.hpp"

namespace stewart::hal {

CanopenHal::CanopenHal(const canopen::CanopenConfig& config) : MasterHal("canopen:" + config.interface) {
  bus_ = std::make_unique<can::SocketCanBus>(config.interface);
  init_master(*bus_, config);
}

}  // namespace stewart::hal
