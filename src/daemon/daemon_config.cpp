// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/daemon_config.hpp"

#include <cmath>
#include <filesystem>
#include <utility>

#include <fmt/format.h>

namespace stewart::daemon {
namespace {

void parse_daemon(const ConfigNode& node, DaemonSettings& d) {
  node.expect_only({"socket", "socket_mode", "period_ms", "log_level", "stream_timeout_ms", "enable_timeout_ms",
                    "shutdown_timeout_ms", "home_duration_s", "watchdog", "realtime", "clients"});
  d.server.socket_path = node.get_string("socket", d.server.socket_path);
  d.server.socket_source = node.has("socket")
                               ? node.at("socket").location()
                               : ConfigLocation{node.file(), node.line(), node.key_path() + ".socket"};
  if (d.server.socket_path.empty() || d.server.socket_path.size() > 100) {
    throw node.error_at("socket", "must be a path of 1..100 bytes (the Unix socket address limit is 107)");
  }
  const std::string mode = node.get_string("socket_mode", "0660");
  std::size_t used = 0;
  unsigned long bits = 0;
  try {
    bits = std::stoul(mode, &used, 8);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != mode.size() || bits > 0777 || (bits & 0600) != 0600) {
    throw node.error_at("socket_mode", fmt::format("'{}' is not an octal mode like \"0660\" that lets the owner "
                                                   "read and write", mode));
  }
  d.server.socket_mode = static_cast<mode_t>(bits);
  d.period = node.get_double_in("period_ms", 0.25, 100.0, 2.0) * 1e-3;
  d.log_level = node.get_string("log_level", "info");
  if (d.log_level != "trace" && d.log_level != "debug" && d.log_level != "info" && d.log_level != "warn" &&
      d.log_level != "error") {
    throw node.error_at("log_level", fmt::format("'{}': expected trace, debug, info, warn or error", d.log_level));
  }
  d.stream_timeout = node.get_double_in("stream_timeout_ms", 1.0, 10000.0, 100.0) * 1e-3;
  d.enable_timeout = node.get_double_in("enable_timeout_ms", 10.0, 60000.0, 2000.0) * 1e-3;
  d.shutdown_timeout = node.get_double_in("shutdown_timeout_ms", 10.0, 120000.0, 10000.0) * 1e-3;
  d.home_duration = node.get_double_in("home_duration_s", 0.0, 600.0, 0.0);
  d.watchdog = node.get_bool("watchdog", true);
  if (const auto rt = node.find("realtime")) {
    rt->expect_only({"fifo_priority", "lock_memory", "cpu", "required"});
    d.realtime.required = rt->get_bool("required", false);
    d.realtime.fifo_priority = rt->get_int("fifo_priority", 0);
    if (d.realtime.fifo_priority < 0 || d.realtime.fifo_priority > 99) {
      throw rt->error_at("fifo_priority", "must be 0 (off) or a SCHED_FIFO priority 1..99");
    }
    d.realtime.lock_memory = rt->get_bool("lock_memory", false);
    d.realtime.cpu = rt->get_int("cpu", -1);
    if (d.realtime.cpu < -1 || d.realtime.cpu > 1023) throw rt->error_at("cpu", "must be -1 (any) or a CPU index");
  }
  if (const auto clients = node.find("clients")) {
    clients->expect_only({"max", "max_line_bytes", "requests_per_second", "burst", "stall_timeout_ms"});
    const int max = clients->get_int("max", 16);
    if (max < 1 || max > 1000) throw clients->error_at("max", "must be 1..1000");
    d.server.max_clients = static_cast<std::size_t>(max);
    const int line = clients->get_int("max_line_bytes", 4096);
    if (line < 256 || line > 1 << 20) throw clients->error_at("max_line_bytes", "must be 256..1048576");
    d.server.max_line_bytes = static_cast<std::size_t>(line);
    d.server.requests_per_second = clients->get_double_in("requests_per_second", 1.0, 1e6, 2000.0);
    d.server.request_burst = clients->get_double_in("burst", 1.0, 1e6, 200.0);
    d.server.stall_timeout = std::chrono::milliseconds(clients->get_int("stall_timeout_ms", 10000));
    if (d.server.stall_timeout.count() < 100 || d.server.stall_timeout.count() > 3600000) {
      throw clients->error_at("stall_timeout_ms", "must be 100..3600000");
    }
  }
}

}  // namespace

const char* to_string(Backend backend) noexcept {
  switch (backend) {
    case Backend::kVirtual: return "virtual";
    case Backend::kCanopen: return "canopen";
  }
  return "?";
}

DeploymentConfig load_deployment_config(const std::string& path, const std::string& socket_override) {
  return load_deployment_config(ConfigNode::load_file(path), socket_override);
}

RigFile load_rig_file(const ConfigNode& rig_node, const std::string& path) {
  const ConfigNode rig_root = rig_node.load_named_file(path);
  // (a finite limits.jerk gives the jerk-limited planner: load_planner_config sets its options; the
  // daemon takes streams only in the modes its planner accepts, stream_support.hpp)
  RigFile rig{load_rig_config(rig_root), planner::load_planner_config(rig_root)};
  return rig;
}

DeploymentConfig load_deployment_config(const ConfigNode& root, const std::string& socket_override,
                                        const RigFileLoader& load_rig) {
  const std::string& path = root.file();
  root.expect_only({"rig", "hal", "canopen", "simulation", "supervision", "daemon", "inputs", "motion"});
  DeploymentConfig config;
  config.file = path;

  const ConfigNode rig_node = root.at("rig");
  std::filesystem::path rig = rig_node.as_string();
  if (rig.is_relative()) rig = std::filesystem::path(path).parent_path() / rig;
  config.rig_file = rig.lexically_normal().string();
  RigFile rig_file = load_rig(rig_node, config.rig_file);
  config.rig = std::move(rig_file.rig);
  config.planner = std::move(rig_file.planner);
  config.motion = load_motion_settings(root.find("motion"), config.rig);

  const ConfigNode hal = root.at("hal");
  hal.expect_only({"backend"});
  const std::string backend = hal.get_string("backend");
  if (backend == "virtual") {
    config.backend = Backend::kVirtual;
  } else if (backend == "canopen") {
    config.backend = Backend::kCanopen;
  } else {
    throw hal.error_at("backend", fmt::format("'{}': expected virtual or canopen", backend));
  }

  if (const auto daemon = root.find("daemon")) parse_daemon(*daemon, config.daemon);
  if (config.daemon.server.socket_source.file.empty())
    config.daemon.server.socket_source = {path, 0, "daemon.socket"};
  if (!socket_override.empty()) {
    config.daemon.server.socket_path = socket_override;
    config.daemon.server.socket_source = {};  // from the command line: errors name the path only
  }
  if (const auto inputs = root.find("inputs")) {
    inputs->expect_only({"udp"});
    if (const auto udp = inputs->find("udp")) {
      config.udp = inputs::parse_udp_input_config(*udp);
      config.udp_source = udp->location();
    }
  }

  // One period for everything: the planner's ts, the loop and the CANopen SYNC.
  if (std::abs(config.planner.ts - config.daemon.period) > 1e-9) {
    const auto daemon = root.find("daemon");
    const std::string message = fmt::format("daemon.period_ms = {} ms but the rig file {} plans with planner.ts = "
                                            "{} s; they must be equal",
                                            config.daemon.period * 1e3, config.rig_file, config.planner.ts);
    throw daemon && daemon->has("period_ms") ? daemon->error_at("period_ms", message) : root.error(message);
  }
  const ConfigNode canopen = root.at("canopen");
  if (canopen.has("cycle_us")) {
    throw canopen.error_at("cycle_us", "is set by stewartd from daemon.period_ms; remove it here");
  }
  config.canopen = canopen::parse_canopen_config(canopen);
  if (const auto simulation = root.find("simulation")) config.simulation = sim::parse_simulation_config(*simulation);
  const auto supervision = root.find("supervision");
  config.supervision = hal::parse_supervision_config(
      supervision ? *supervision : ConfigNode::parse("{}", path + " (supervision defaults)"), config.rig.geometry.limits);
  config.canopen.cycle_us = static_cast<std::uint32_t>(std::lround(config.daemon.period * 1e6));
  config.canopen.limits = config.rig.geometry.limits;
  config.canopen.command_margin = config.planner.stroke_margin;
  canopen::check_drive_objects(config.canopen, canopen);
  const canopen::BusLoad load = canopen::compute_bus_load(config.canopen.bus_load_input());
  if (load.total > canopen::kMaxBusLoad) {
    throw canopen.error(fmt::format("bus load at a {} us cycle would be {:.1f} % (limit {:.0f} %)",
                                    config.canopen.cycle_us, load.total * 100, canopen::kMaxBusLoad * 100));
  }
  return config;
}

}  // namespace stewart::daemon
