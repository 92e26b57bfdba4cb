// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/bus_load.hpp"

#include <limits>

namespace stewart::canopen {

BusLoad compute_bus_load(const BusLoadInput& in) noexcept {
  BusLoad load;
  load.cyclic_bits = worst_case_frame_bits(0) +
                     in.drives * (worst_case_frame_bits(in.rpdo_bytes) + worst_case_frame_bits(in.tpdo_bytes));
  if (in.cycle_us == 0 || in.bitrate == 0) {
    load.cyclic = load.heartbeat = load.total = std::numeric_limits<double>::infinity();
    return load;
  }
  const double bits_per_us = in.bitrate * 1e-6;
  load.cyclic = load.cyclic_bits / (bits_per_us * in.cycle_us);
  const double hb_bits = worst_case_frame_bits(1);
  double hb_per_s = 0.0;
  if (in.master_heartbeat_ms > 0) hb_per_s += 1000.0 / in.master_heartbeat_ms;
  if (in.drive_heartbeat_ms > 0) hb_per_s += in.drives * 1000.0 / in.drive_heartbeat_ms;
  load.heartbeat = hb_bits * hb_per_s / in.bitrate;
  load.total = load.cyclic + load.heartbeat;
  return load;
}

}  // namespace stewart::canopen
