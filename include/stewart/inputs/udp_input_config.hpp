// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The `inputs.udp` section of the deployment config (docs/inputs.md): where stewartd listens for
// motion-software packets, from whom it takes them, how fast, and in which format. Off by default.
//
//   inputs:
//     udp:
//       enabled: true
//       bind: 127.0.0.1          # default; 0.0.0.0 or :: for a LAN (and the systemd drop-in)
//       port: 4123
//       allow: [127.0.0.1]       # source addresses / networks; others are dropped and counted
//       max_rate_hz: 1000        # packets above this rate are dropped and counted
//       engage_park: false       # the start / stop strings may engage / park
//       format: axis             # axis | json | dof
//       axis: {...}              # stewart/inputs/axis_format.hpp; only for format: axis

#include <cstdint>
#include <string>
#include <vector>

#include "stewart/config/config_node.hpp"
#include "stewart/inputs/axis_format.hpp"
#include "stewart/inputs/ip_network.hpp"

namespace stewart::inputs {

enum class PacketFormat : std::uint8_t { kAxis, kJson, kDof };
const char* to_string(PacketFormat format) noexcept;

struct UdpInputConfig {
  bool enabled = false;
  std::string bind = "127.0.0.1";
  std::uint16_t port = 0;        ///< required when enabled
  std::vector<IpNetwork> allow;  ///< default: the bind address's loopback (127.0.0.1/32, ::1/128)
  double max_rate_hz = 1000.0;   ///< sustained packet budget [1/s]
  double burst = 100.0;          ///< token bucket depth [packets]: a 0.1 s receiver stall at 1 kHz
  /// Kernel receive buffer asked for (SO_RCVBUF) [KiB]; the kernel caps it at net.core.rmem_max. 256 KiB
  /// holds ~1000 small packets while the receiver thread is not scheduled. What overflows it is
  /// dropped by the kernel and counted (status inputs.udp.kernel_dropped).
  int receive_buffer_kib = 256;
  bool engage_park = false;
  PacketFormat format = PacketFormat::kAxis;
  AxisFormat axis;
};

/// Parses `inputs.udp` (the node of the `udp` key). Throws ConfigError with file:line:key.
UdpInputConfig parse_udp_input_config(const ConfigNode& node);

}  // namespace stewart::inputs
