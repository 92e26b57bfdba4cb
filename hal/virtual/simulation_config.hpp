// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The top-level `simulation:` section of a deployment config: how the simulated drives behave. Read by
// the virtual backend (hal/backends/virtual_hal.hpp) and by stewart-drivesim; the canopen backend
// ignores it. Bus, node ids and units stay in `canopen:`, which both the simulated and the real drives
// share. Every key is optional. Parsing is set-up code (throws stewart::ConfigError, file:line:key).
//
//   simulation:
//     natural_frequency: 60    # [rad/s] servo model
//     damping: 1.0
//     max_velocity: 0.25       # [m/s], a little above the planner's limit
//     max_acceleration: 1.0    # [m/s^2]
//     following_error_limit: 0.02  # [m] factory value of 0x6065
//     initial_length: 1.5      # [m] where every leg stands at power-on; default: each drive's offset
//     vendor_id: 0x00535457    # identity the simulated drives report in 0x1018 (serial: the
//     product_code: 0x00000402 #   drive's canopen.drives[i].serial, else 0x1000 + leg)
//     revision: 0x00010000
//     home_switch: 1.55        # [m] true leg length of the home switch edge (active above it)
//     negative_limit_switch: 1.43   # [m] the negative limit switch (active below it)
//     index_phase: 0.0         # [m] index pulses at offset + index_phase + k * lead
//     power_on_counts: 0       # incremental encoders: the count at power-on, wherever the leg stands

#include <cstdint>
#include <limits>

#include "stewart/config/config_node.hpp"
#include "stewart/servo/servo_model.hpp"

namespace stewart::sim {

/// Parameters of the simulated drives, the same for all six.
struct SimulationConfig {
  ServoParams servo{60.0, 1.0, 0.25, 1.0, 4};
  double following_error_limit = 0.02;                               ///< [m] factory default of 0x6065
  double initial_length = std::numeric_limits<double>::quiet_NaN();  ///< [m]; NaN = each drive's offset
  std::uint32_t vendor_id = 0x00535457;                              ///< 0x1018:1 of the simulated drives
  std::uint32_t product_code = 0x00000402;                           ///< 0x1018:2
  std::uint32_t revision = 0x00010000;                               ///< 0x1018:3
  double home_switch = 1.55;            ///< [m] true length of the home switch edge (active above)
  double negative_limit_switch = 1.43;  ///< [m] true length of the negative limit switch (active below)
  double index_phase = 0.0;             ///< [m] index pulses at offset + index_phase + k * lead
  std::int32_t power_on_counts = 0;     ///< incremental: the count at power-on, wherever the leg stands
};

/// Parses and validates a `simulation:` section (the node passed is the section itself).
SimulationConfig parse_simulation_config(const ConfigNode& section);

}  // namespace stewart::sim
