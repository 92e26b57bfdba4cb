// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/rig_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace stewart::daemon {

DeploymentModel::DeploymentModel(const DeploymentConfig& config)
    : RigModel(config.rig, config.planner),
      planner(std::make_unique<planner::Planner>(kinematics, &map, regulation, planner_config)),
      streams(probe_stream_support(kinematics, &map, regulation, planner_config, config.rig.geometry.neutral_pose)) {
  // The UDP input streams its targets in follow mode (UdpReceiver::Context::mode).
  if (config.udp.enabled && !streams.accepts(planner::StreamMode::kFollow)) {
    throw ConfigError(config.udp_source, "the UDP input streams follow-mode samples, but " +
                                             streams.refusal(planner::StreamMode::kFollow) +
                                             "; switch inputs.udp off to run this rig");
  }
}

std::string check_config_report(const DeploymentConfig& config, const DeploymentModel& model) {
  std::string out;
  auto line = [&out](const std::string& text) { out += text + "\n"; };
  line(fmt::format("config            {}", config.file));
  line(fmt::format("rig               {}", config.rig_file));
  line(fmt::format("backend           {} (CAN interface {}{})", to_string(config.backend), config.canopen.interface,
                   config.backend == Backend::kVirtual ? ", in-process bus when it cannot be opened" : ""));
  const auto& lim = config.rig.geometry.limits;
  line(fmt::format("leg limits        stroke {:.4f} .. {:.4f} m, |v| <= {} m/s, |a| <= {} m/s^2, {}", lim.stroke_min,
                   lim.stroke_max, lim.velocity, lim.acceleration,
                   std::isfinite(lim.jerk) ? fmt::format("|j| <= {} m/s^3 (jerk-limited planner)", lim.jerk)
                                           : std::string("no jerk limit")));
  line(fmt::format("streams           {}", model.streams.summary()));
  const auto load = canopen::compute_bus_load(config.canopen.bus_load_input());
  line(fmt::format("bus load          {:.1f} % at {} bit/s, {} us cycle ({:.1f} % SYNC + 6 RPDO + 6 TPDO = {} bits, "
                   "{:.2f} % heartbeats; limit {:.0f} %)",
                   load.total * 100, config.canopen.bitrate, config.canopen.cycle_us, load.cyclic * 100,
                   load.cyclic_bits, load.heartbeat * 100, canopen::kMaxBusLoad * 100));
  const auto& st = model.map.stats();
  line(fmt::format("workspace grid    {} x {} x {} cells of {:.3f} m ({:.2f} s to {})", model.map.nx(), model.map.ny(),
                   model.map.nz(), model.map.grid().resolution, st.build_seconds,
                   config.rig.workspace.map_file.empty() ? "build" : "load " + config.rig.workspace.map_file));
  line(fmt::format("  reachable         {:.4f} m^3", st.region_volume[1]));
  line(fmt::format("  total-orientation {:.4f} m^3", st.region_volume[2]));
  line(fmt::format("  rated             {:.4f} m^3", st.region_volume[3]));
  if (st.reachable_touches_boundary) line("  warning: the reachable workspace touches the grid boundary (grid too small)");
  std::string percentiles;
  for (std::size_t i = 0; i < std::size(WorkspaceStats::kPercentiles); ++i) {
    percentiles += fmt::format("{}p{:g}={:.2f}", i == 0 ? "" : " ", WorkspaceStats::kPercentiles[i], st.kappa_percentile[i]);
  }
  line(fmt::format("kappa             {:.2f} .. {:.2f} (mean {:.2f}) over total-orientation; {}", st.kappa_min,
                   st.kappa_max, st.kappa_mean, percentiles));
  line(fmt::format("regulation        {}: kappa0 = {:.2f}, kappac = {:.2f}, lambda_min = {}, lambda_out = {}{}",
                   planner::to_string(config.planner.velocity_scaling), model.regulation.kappa0(),
                   model.regulation.kappac(), config.rig.regulation.lambda_min, config.rig.regulation.lambda_out,
                   model.regulation.kappa0() > st.kappa_max ? " (kappa0 above every kappa of the map: only the region "
                                                              "levels act)"
                                                            : ""));
  line(fmt::format("planner           ts = {} ms, braking margin {}, stream delay {} ms, stroke margin {} mm",
                   config.planner.ts * 1e3, config.planner.braking_margin, config.planner.stream_delay * 1e3,
                   config.planner.stroke_margin * 1e3));
  const auto& d = config.daemon;
  line(fmt::format("loop              {} ms period, SCHED_FIFO {}, mlockall {}, CPU {}", d.period * 1e3,
                   d.realtime.fifo_priority > 0 ? fmt::format("priority {}", d.realtime.fifo_priority) : "off",
                   d.realtime.lock_memory ? "on" : "off", d.realtime.cpu < 0 ? "any" : fmt::format("{}", d.realtime.cpu)));
  line(fmt::format("socket            {} (mode {:04o}), up to {} clients, {} requests/s each, lines <= {} bytes",
                   d.server.socket_path, d.server.socket_mode, d.server.max_clients, d.server.requests_per_second,
                   d.server.max_line_bytes));
  line(fmt::format("stream time-out   {} ms; enable time-out {} ms; shutdown time-out {} ms", d.stream_timeout * 1e3,
                   d.enable_timeout * 1e3, d.shutdown_timeout * 1e3));
  std::string neutral;
  const Pose& n = config.rig.geometry.neutral_pose;
  LegVector legs;
  model.kinematics.inverse(n, legs);
  line(fmt::format("neutral pose      z = {:.4f} m, legs {:.4f} m, level {}", n[2], legs[0],
                   to_string(model.map.classify(n.head<3>()))));
  const auto& m = config.motion;
  for (const auto& [key, pose] : {std::pair{"motion.frame.neutral", m.frame.neutral}, std::pair{"motion.park", m.park_pose}}) {
    if (const std::string why = model.planner->check_pose(pose); !why.empty()) {
      throw std::runtime_error(fmt::format("{}: {}", key, why));
    }
  }
  model.kinematics.inverse(m.park_pose, legs);
  line(fmt::format("motion            pivot [{:.3f}, {:.3f}, {:.3f}] m; park z = {:.4f} m (legs {:.4f} .. {:.4f} m) at "
                   "{:.0f} % of the limits; input lost: {} after {} s",
                   m.frame.pivot[0], m.frame.pivot[1], m.frame.pivot[2], m.park_pose[2], legs.minCoeff(),
                   legs.maxCoeff(), m.park_limit_fraction * 100, to_string(m.input_lost), m.input_lost_hold));
  return out;
}

}  // namespace stewart::daemon
