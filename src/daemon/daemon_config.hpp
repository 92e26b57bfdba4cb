// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The deployment config of stewartd (config/stewartd-*.yaml): which rig file, which HAL backend, the
// CANopen bus, and the daemon's own settings. Validated once at start-up; every error names
// file:line:key (stewart::ConfigError). The loop then trusts the values.
//
//   rig: rigs/paper-rig.yaml        # relative to this file
//   hal:
//     backend: virtual              # virtual (simulated drives) | canopen (real drives)
//   canopen: {...}                  # hal/canopen/canopen_config.hpp; cycle_us follows daemon.period_ms
//   simulation: {...}               # the simulated drives (hal/virtual/simulation_config.hpp; optional,
//                                   #   read by the virtual backend and stewart-drivesim)
//   supervision: {...}              # hal/supervision_config.hpp (optional; stroke and velocity from the rig)
//   daemon:
//     socket: /run/stewartd/stewartd.sock
//     socket_mode: "0660"
//     period_ms: 2                  # must equal the rig's planner.ts
//     log_level: info               # trace | debug | info | warn | error
//     stream_timeout_ms: 100
//     enable_timeout_ms: 2000
//     shutdown_timeout_ms: 10000
//     home_duration_s: 0            # 0 = as fast as the limits allow
//     watchdog: true                # sd_notify WATCHDOG=1 from the loop's health
//     realtime: {fifo_priority: 80, lock_memory: true, cpu: 1, required: true}
//     clients: {max: 16, max_line_bytes: 4096, requests_per_second: 2000, burst: 200}
//   inputs:
//     udp: {...}                    # stewart/inputs/udp_input_config.hpp; off by default
//   motion: {...}                   # frames, park pose, input loss (daemon/motion_config.hpp)

#include <functional>
#include <string>

#include "daemon/command_server.hpp"
#include "daemon/motion_config.hpp"
#include "daemon/realtime.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/supervision_config.hpp"
#include "hal/virtual/simulation_config.hpp"
#include "stewart/config/rig_config.hpp"
#include "stewart/inputs/udp_input_config.hpp"
#include "stewart/planner/planner_config.hpp"

namespace stewart::daemon {

enum class Backend { kVirtual, kCanopen };
const char* to_string(Backend backend) noexcept;

struct DaemonSettings {
  double period = 0.002;           ///< loop period [s]
  std::string log_level = "info";
  double stream_timeout = 0.1;     ///< [s]
  double enable_timeout = 2.0;     ///< [s]
  double shutdown_timeout = 10.0;  ///< [s]
  double home_duration = 0.0;      ///< [s]; 0 = as fast as allowed
  bool watchdog = true;
  RealtimeSettings realtime;
  ServerOptions server;
};

struct DeploymentConfig {
  std::string file;      ///< this config's path
  std::string rig_file;  ///< resolved path of the rig file
  RigConfig rig;
  planner::PlannerConfig planner;
  Backend backend = Backend::kVirtual;
  canopen::CanopenConfig canopen;
  sim::SimulationConfig simulation;  ///< the simulated drives (virtual backend)
  hal::SupervisionConfig supervision;
  DaemonSettings daemon;
  inputs::UdpInputConfig udp;  ///< inputs.udp
  ConfigLocation udp_source;   ///< where inputs.udp is (errors about it found after loading)
  MotionSettings motion;
};

/// What a deployment config takes from the rig file it names. A finite limits.jerk gives a jerk-limited
/// planner (PlannerConfig::jerk_limited_moves and jerk_blends, set by load_planner_config); absent or
/// .inf, the second-order planner.
struct RigFile {
  RigConfig rig;
  planner::PlannerConfig planner;
};
/// Reads and validates the rig file at `path` (resolved from `rig_node`, whose location file errors
/// about the path name). Throws ConfigError.
RigFile load_rig_file(const ConfigNode& rig_node, const std::string& path);
using RigFileLoader = std::function<RigFile(const ConfigNode& rig_node, const std::string& path)>;

/// Loads and validates a deployment config and the rig file it names. Throws ConfigError.
/// `socket_override` (non-empty) replaces daemon.socket (the command line's --socket).
DeploymentConfig load_deployment_config(const std::string& path, const std::string& socket_override = {});
/// The same from an already parsed root (its file() names the config; a relative rig path is resolved
/// against that file's directory). `load_rig` reads the rig file; the config fuzzer passes one that
/// keeps the rig files it has loaded, since they do not change between its inputs.
DeploymentConfig load_deployment_config(const ConfigNode& root, const std::string& socket_override = {},
                                        const RigFileLoader& load_rig = load_rig_file);

}  // namespace stewart::daemon
