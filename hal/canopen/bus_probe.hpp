// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// What is on a live CANopen bus, read without changing anything (for `stewartd --check-config
// --probe-bus`): heartbeats heard, and per configured drive its device type, 0x1018 identity, name
// and software version (segmented SDO), NMT state, statusword and position, compared with the config.
// Only SDO uploads are sent (no NMT command, no write), so it may run next to a working master.
// Set-up code: blocks, allocates.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hal/can/can_bus.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/canopen/nmt.hpp"

namespace stewart::canopen {

struct ProbedDrive {
  std::size_t leg = 0;
  NodeId node = 0;
  bool answered = false;  ///< 0x1000 was read
  std::uint32_t device_type = 0;
  std::array<std::optional<std::uint32_t>, 4> identity{};  ///< 0x1018:1..4, where the drive has them
  std::string name;                                        ///< 0x1008, empty when absent
  std::string software;                                    ///< 0x100A, empty when absent
  std::optional<NmtState> nmt;                             ///< from a heartbeat heard during the probe
  std::optional<std::uint16_t> statusword;
  std::optional<double> position;     ///< [m], from 0x6064 and the configured units
  std::vector<std::string> problems;  ///< what does not match the config (empty: fine)
};

struct ProbeResult {
  std::vector<ProbedDrive> drives;
  std::vector<NodeId> other_nodes;  ///< heartbeats from node ids not in the config
  bool ok() const noexcept;
};

struct ProbeHooks {
  std::function<std::chrono::steady_clock::time_point()> now;
  /// When set, the probe never blocks on the bus: with nothing pending it calls wait(deadline).
  std::function<void(std::chrono::steady_clock::time_point)> wait;
};

/// Listens for `listen` (heartbeats), then reads every configured drive. Throws CanopenError only when
/// the bus itself fails (bus-off, send error); a drive that does not answer is a problem in the result.
ProbeResult probe_bus(can::CanBus& bus, const CanopenConfig& config, std::chrono::milliseconds listen,
                      const ProbeHooks& hooks = {});

/// The table printed by --probe-bus, one line per drive and one per problem.
std::string format_probe(const ProbeResult& result);

}  // namespace stewart::canopen
