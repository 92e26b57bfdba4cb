#pragma once
// The `canopen:` config section: bus, node ids, timing of heartbeats / SDO / enable, unit conversion
// metres <-> drive counts per drive, and the parameters of the simulated drives. Parsing is set-up
// code (allocates, throws stewart::ConfigError with file:line:key); the conversions are RT-safe.
//
//   canopen:
//     interface: can0            # SocketCAN interface (vcan0 in tests)
//     bitrate: 1000000           # [bit/s], for the bus-load check
//     cycle_us: 2000             # SYNC period [us]; the daemon sets it from its loop period
//     master_node_id: 127
//     master_heartbeat_ms: 20    # heartbeat the master produces
//     drive_heartbeat_ms: 20     # 0x1017 written to each drive
//     heartbeat_timeout_ms: 100  # master declares a drive lost after this
//     drive_consumer_timeout_ms: 100  # 0x1016: a drive quick-stops this long after the master's last heartbeat
//     sdo_timeout_ms: 50
//     sdo_retries: 2             # extra attempts after a time-out (aborts are not retried)
//     boot_timeout_ms: 3000      # wait for the boot-up message / for NMT state changes
//     enable_timeout_ms: 500     # per CiA 402 transition
//     tpdo_missing_cycles: 5     # consecutive cycles without a TPDO -> fault
//     counts_per_revolution: 131072   # defaults for every drive
//     lead: 0.01                 # [m/rev]
//     offset: 1.425              # leg length [m] at 0 counts
//     drives:                    # exactly 6, leg 0..5; each may override the three above
//       - {node_id: 1}
//       - {node_id: 2, offset: 1.4251}
//       ...
//     simulation:                # only for the simulated drives (hal/virtual, stewart-drivesim)
//       natural_frequency: 60    # [rad/s]
//       damping: 1.0
//       max_velocity: 0.25       # [m/s], a little above the planner's limit
//       max_acceleration: 1.0    # [m/s^2]
//       following_error_limit: 0.02  # [m]
//       initial_length: 1.5      # [m]; default: each drive's offset

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "hal/canopen/bus_load.hpp"
#include "hal/canopen/cob_id.hpp"
#include "stewart/config/config_node.hpp"
#include "stewart/servo/servo_model.hpp"
#include "stewart/types.hpp"

namespace stewart::canopen {

/// Linear map between leg length [m] and drive position [counts]: counts = (length - offset) / lead * cpr.
struct DriveUnits {
  double counts_per_revolution = 131072.0;  ///< encoder counts per motor revolution [counts/rev]
  double lead = 0.01;                       ///< spindle lead [m/rev]
  double offset = 1.425;                    ///< leg length at 0 counts [m]

  double counts_per_metre() const noexcept { return counts_per_revolution / lead; }
  /// Rounds to the nearest count; false when the result is not finite or outside int32. RT-safe.
  bool to_counts(double length_m, std::int32_t& counts) const noexcept {
    const double c = std::round((length_m - offset) * counts_per_metre());
    if (!std::isfinite(c) || c < std::numeric_limits<std::int32_t>::min() ||
        c > std::numeric_limits<std::int32_t>::max()) {
      return false;
    }
    counts = static_cast<std::int32_t>(c);
    return true;
  }
  double to_metres(std::int32_t counts) const noexcept { return offset + counts / counts_per_metre(); }
};

struct DriveConfig {
  NodeId node_id = 1;
  DriveUnits units;
};

/// Parameters of a simulated drive (hal/virtual).
struct SimulationConfig {
  ServoParams servo{60.0, 1.0, 0.25, 1.0, 4};
  double following_error_limit = 0.02;  ///< [m]
  double initial_length = std::numeric_limits<double>::quiet_NaN();  ///< [m]; NaN = each drive's offset
};

struct CanopenConfig {
  std::string interface = "can0";
  std::uint32_t bitrate = 1'000'000;          ///< [bit/s]
  std::uint32_t cycle_us = 2000;              ///< [us]
  NodeId master_node_id = 127;
  std::uint16_t master_heartbeat_ms = 20;
  std::uint16_t drive_heartbeat_ms = 20;
  std::uint16_t heartbeat_timeout_ms = 100;
  std::uint16_t drive_consumer_timeout_ms = 100;
  std::uint32_t sdo_timeout_ms = 50;
  std::uint32_t sdo_retries = 2;
  std::uint32_t boot_timeout_ms = 3000;
  std::uint32_t enable_timeout_ms = 500;
  std::uint32_t tpdo_missing_cycles = 5;
  std::array<DriveConfig, kLegs> drives{};
  SimulationConfig simulation;

  /// The default: nodes 1..6 with the default units.
  CanopenConfig();

  BusLoadInput bus_load_input() const noexcept;
};

/// 0x60C2 encoding of a period: seconds = value * 10^exponent, value 1..255, exponent -6..-3.
struct InterpolationPeriod {
  std::uint8_t value = 2;
  std::int8_t exponent = -3;
};
/// The exact encoding of `cycle_us`, or false when none exists (e.g. 2001 us). RT-safe.
bool interpolation_period(std::uint32_t cycle_us, InterpolationPeriod& out) noexcept;

/// Parses and validates a `canopen:` section (the node passed is the section itself). Rejects unknown
/// keys, duplicate node ids, the master's id on a drive, time-outs that cannot work (a consumer time-out
/// not above the producer period), and a configuration whose bus load exceeds 90 %.
CanopenConfig parse_canopen_config(const ConfigNode& section);

}  // namespace stewart::canopen
