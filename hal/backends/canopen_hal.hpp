// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Backend `canopen`: the CiA 402 master on the SocketCAN interface named in the config (canopen.interface,
// can0 on the rig), in front of the six real drives.

#include <memory>

#include "hal/backends/master_hal.hpp"
#include "hal/can/socketcan_bus.hpp"

namespace stewart::hal {

class CanopenHal final : public MasterHal {
 public:
  /// Set-up: opens the interface (throws SocketCanError saying what is missing) and builds the master
  /// (throws CanopenError when the bus load is too high).
  explicit CanopenHal(const canopen::CanopenConfig& config);
  ~CanopenHal() override { stop_worker(); }  // before the bus goes

 private:
  std::unique_ptr<can::SocketCanBus> bus_;
};

}  // namespace stewart::hal
