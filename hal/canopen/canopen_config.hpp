// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The `canopen:` config section: bus, node ids, timing of heartbeats / SDO / enable, unit conversion
// metres <-> drive counts per drive: what a real CANopen bus needs (the simulated drives have a section
// of their own, hal/virtual/simulation_config.hpp). Parsing is set-up code (allocates, throws
// stewart::ConfigError with file:line:key); the conversions are RT-safe.
//
//   canopen:
//     interface: can0            # SocketCAN interface (vcan0 in tests)
//     bitrate: 1000000           # [bit/s], for the bus-load check
//     cycle_us: 2000             # SYNC period [us]; the daemon sets it from its loop period
//     master_node_id: 127
//     master_heartbeat_ms: 20    # heartbeat the master produces
//     drive_heartbeat_ms: 20     # 0x1017 written to each drive
//     heartbeat_timeout_ms: 100  # master declares a drive lost after this
//     drive_consumer_timeout_ms: 100  # 0x1016: a drive quick-stops this long after the master's last
//     heartbeat sdo_timeout_ms: 50 sdo_retries: 2             # extra attempts after a time-out (aborts are
//     not retried) boot_timeout_ms: 3000      # wait for the boot-up message / for NMT state changes
//     enable_timeout_ms: 500     # per CiA 402 transition
//     tpdo_missing_cycles: 5     # consecutive cycles without a TPDO -> fault
//     counts_per_revolution: 131072   # defaults for every drive
//     lead: 0.01                 # [m/rev]
//     offset: 1.425              # leg length [m] at 0 counts
//     drive_objects:             # CiA 402 safety objects, the same on every drive (drive_objects.hpp)
//       abort_connection: fault  # 0x6007 on heartbeat loss: no_action | fault | disable_voltage | quick_stop
//       error_behaviour: no_change   # 0x1029:1 NMT state on a communication error: pre_operational |
//       no_change | stopped quick_stop_option: 6     # 0x605A: 0 disable, 1/2 slow/quick-stop ramp then
//       disable, 5/6 ... and stay fault_reaction_option: 2 # 0x605E: 0 disable, 1 slow-down ramp, 2
//       quick-stop ramp quick_stop_deceleration: 0.6   # [m/s^2] 0x6085; default: the leg acceleration limit
//       profile_deceleration: 0.3      # [m/s^2] 0x6084 (slow-down ramp); default: half of it
//       following_error_window: 0.02   # [m] 0x6065
//       following_error_timeout_ms: 20 # 0x6066
//       position_limit_margin: 0.0005  # [m] 0x607D = stroke shortened by this at both ends
//       max_velocity: 0.24             # [m/s] 0x607F (counts/s), 0x6080 (rpm); default: 1.2 x the leg limit
//     position_reference:        # what 0x6064 means at start-up (docs/canopen.md "Position reference")
//       encoder: absolute        # absolute: plausibility check at start-up | incremental: CiA 402 homing
//       homing:                  # incremental only; `home-drives` runs it, motion is refused until done
//         method: 19             # 0x6098: 1 / 17 negative limit switch (+ index / edge), 3 / 19 positive
//                                #   home switch (+ index / edge), 35 / 37 the current position
//         switch_speed: 0.02     # [m/s] 0x6099:1, search for the switch
//         zero_speed: 0.005      # [m/s] 0x6099:2, search for the edge / index pulse
//         acceleration: 0.1      # [m/s^2] 0x609A
//         home_position: 1.5     # [m] leg length at the reference found -> 0x607C; per drive override
//         timeout_s: 60          # per drive, from the start to homing attained
//         sequence: together     # together | one_at_a_time
//     identity: {vendor_id: 0x...., product_code: 0x...., revision: 0x....}  # 0x1018:1..3, checked at boot
//     sdo:                       # extra typed writes to every drive, after the standard ones, read back
//       - {index: 0x2010, sub: 0, type: u16, value: 300}          # types i8 u8 i16 u16 i32 u32 string
//       - {index: 0x1010, sub: 1, type: u32, value: 0x65766173, verify: false}   # write-only objects
//     drives:                    # exactly 6, leg 0..5; each may override the three above
//       - {node_id: 1, serial: 0x1234}    # serial: 0x1018:4 of this leg's drive, checked at boot
//       - {node_id: 2, home_position: 1.5012}   # this leg's reference (homing.home_position)
//       - {node_id: 2, offset: 1.4251, sdo: [...]}   # sdo: written to this drive after the common list
//       ...
//
// The leg limits (stroke, velocity, acceleration) come from the rig file: the daemon copies them into
// `limits` and checks the drive objects against them with check_drive_objects().

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hal/canopen/bus_load.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/cia402/drive_units.hpp"
#include "stewart/config/config_node.hpp"
#include "stewart/kinematics/geometry.hpp"
#include "stewart/types.hpp"

namespace stewart::canopen {

/// The profile's position units (hal/cia402/drive_units.hpp), per drive in the CANopen config.
using cia402::DriveUnits;

/// Data type of an extra SDO write (CiA 301 basic types; string = VISIBLE_STRING, segmented when long).
enum class SdoType : std::uint8_t { kI8, kU8, kI16, kU16, kI32, kU32, kString };
const char* to_string(SdoType type) noexcept;

/// One entry of a `sdo:` list: written after the standard configuration, then read back (unless
/// verify is false, for write-only objects such as 0x1010 store parameters).
struct SdoWrite {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  SdoType type = SdoType::kU32;
  std::vector<std::uint8_t> bytes;  ///< the value, little-endian (numbers) or the characters (string)
  bool verify = true;
  std::string text;    ///< the value as it appears in the config (messages)
  std::string source;  ///< "file:line" of the entry (messages)
};

/// 0x6007 abort connection option code: what a drive does when it loses the master's heartbeat.
enum class AbortConnection : std::int16_t { kNoAction = 0, kFault = 1, kDisableVoltage = 2, kQuickStop = 3 };
/// 0x1029:1 error behaviour: the NMT state a drive goes to on a communication error.
enum class ErrorBehaviour : std::uint8_t { kPreOperational = 0, kNoChange = 1, kStopped = 2 };

/// The `drive_objects:` section: CiA 402 objects the master writes to every drive (and reads back),
/// in SI units; NaN = derived from the leg limits (see drive_objects.hpp for the values written).
struct DriveObjectSettings {
  AbortConnection abort_connection = AbortConnection::kFault;
  ErrorBehaviour error_behaviour = ErrorBehaviour::kNoChange;
  std::int16_t quick_stop_option = 6;      ///< 0x605A: quick-stop ramp, stay in quick stop active
  std::int16_t fault_reaction_option = 2;  ///< 0x605E: quick-stop ramp, then fault
  double quick_stop_deceleration = std::numeric_limits<double>::quiet_NaN();  ///< [m/s^2] 0x6085
  double profile_deceleration = std::numeric_limits<double>::quiet_NaN();     ///< [m/s^2] 0x6084
  double following_error_window = 0.02;                                       ///< [m] 0x6065
  std::uint16_t following_error_timeout_ms = 20;                              ///< [ms] 0x6066
  double position_limit_margin = 0.0005;  ///< [m] 0x607D: stroke shortened by this at both ends
  double max_velocity = std::numeric_limits<double>::quiet_NaN();  ///< [m/s] 0x607F / 0x6080
};

/// Expected 0x1018 identity; an unset field is not checked.
struct IdentityConfig {
  std::optional<std::uint32_t> vendor_id;     ///< 0x1018:1
  std::optional<std::uint32_t> product_code;  ///< 0x1018:2
  std::optional<std::uint32_t> revision;      ///< 0x1018:3
};

/// What the drive's position (0x6064) refers to at start-up.
enum class EncoderKind : std::uint8_t {
  kAbsolute,     ///< valid at power-on: checked for plausibility (stroke, FK, workspace) before enable
  kIncremental,  ///< arbitrary at power-on: CiA 402 homing (mode 6) before any motion
};
const char* to_string(EncoderKind kind) noexcept;

/// CiA 402 homing methods (0x6098) the master and the simulated drives support.
namespace homing_method {
inline constexpr std::int8_t kNegativeLimitIndex = 1;  ///< negative limit switch, then the index pulse
inline constexpr std::int8_t kHomeSwitchIndex =
    3;  ///< positive home switch edge, then the index pulse below it
inline constexpr std::int8_t kNegativeLimitEdge = 17;   ///< the negative limit switch edge
inline constexpr std::int8_t kHomeSwitchEdge = 19;      ///< the positive home switch edge
inline constexpr std::int8_t kCurrentPositionOld = 35;  ///< the current position (CiA 402 before 2.0)
inline constexpr std::int8_t kCurrentPosition = 37;     ///< the current position
}  // namespace homing_method
/// True for the methods above. RT-safe.
bool supported_homing_method(std::int8_t method) noexcept;

/// The `position_reference.homing` settings, SI units (written as 0x6098, 0x6099, 0x609A, 0x607C).
struct HomingSettings {
  std::int8_t method = homing_method::kHomeSwitchEdge;
  double switch_speed = 0.02;  ///< [m/s] 0x6099:1
  double zero_speed = 0.005;   ///< [m/s] 0x6099:2
  double acceleration = 0.1;   ///< [m/s^2] 0x609A
  double home_position = 1.5;  ///< [m] leg length at the reference found (0x607C); per drive override
  double timeout = 60.0;       ///< [s] per drive
  bool one_at_a_time = false;  ///< sequence: one leg after the other instead of all six together
};

struct PositionReferenceConfig {
  EncoderKind encoder = EncoderKind::kAbsolute;
  HomingSettings homing;
};

struct DriveConfig {
  NodeId node_id = 1;
  DriveUnits units;
  std::optional<double> home_position;  ///< [m] overrides homing.home_position for this leg
  std::optional<std::uint32_t> serial;  ///< expected 0x1018:4 of this leg's drive
  std::vector<SdoWrite> sdo;            ///< extra writes to this drive only (after the common list)
};

struct CanopenConfig {
  std::string interface = "can0";
  std::uint32_t bitrate = 1'000'000;  ///< [bit/s]
  std::uint32_t cycle_us = 2000;      ///< [us]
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
  DriveObjectSettings objects;
  IdentityConfig identity;
  PositionReferenceConfig reference;
  std::vector<SdoWrite> sdo;  ///< extra writes to every drive
  /// The rig's leg limits (the daemon copies them from the rig file); the defaults are the paper rig's.
  LegLimits limits{1.425, 2.1, 0.2, 0.6, 0.0};
  /// How far the planner keeps its targets from the stroke ends [m] (planner.stroke_margin).
  double command_margin = 0.001;

  /// The default: nodes 1..6 with the default units.
  CanopenConfig();

  BusLoadInput bus_load_input() const noexcept;
  /// [m] the leg length drive `leg` reports at its homing reference.
  double home_position(std::size_t leg) const noexcept {
    return drives[leg].home_position.value_or(reference.homing.home_position);
  }
};

/// 0x60C2 encoding of a period: seconds = value * 10^exponent, value 1..255, exponent -6..-3.
struct InterpolationPeriod {
  std::uint8_t value = 2;
  std::int8_t exponent = -3;
};
/// The exact encoding of `cycle_us`, or false when none exists (e.g. 2001 us). RT-safe.
bool interpolation_period(std::uint32_t cycle_us, InterpolationPeriod& out) noexcept;

/// An integer scalar in [lo, hi], decimal or 0x hex (as CANopen indices and codes are written); the
/// error names the node. Shared with the simulated drives' section.
std::int64_t integer_of(const ConfigNode& node, std::int64_t lo, std::int64_t hi);
/// integer_of() over the whole 32-bit unsigned range.
std::uint32_t u32_of(const ConfigNode& node);

/// Parses and validates a `canopen:` section (the node passed is the section itself). Rejects unknown
/// keys, duplicate node ids, the master's id on a drive, time-outs that cannot work (a consumer time-out
/// not above the producer period), and a configuration whose bus load exceeds 90 %.
CanopenConfig parse_canopen_config(const ConfigNode& section);

/// Checks the drive objects against `config.limits` and `config.command_margin` (call after setting
/// them): software limits inside the stroke but outside what the planner commands, velocity cap not
/// below the leg limit, decelerations positive. Errors name the `drive_objects` key of `section`.
void check_drive_objects(const CanopenConfig& config, const ConfigNode& section);

}  // namespace stewart::canopen
