// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/service.hpp"

#include <arpa/inet.h>

#include <fmt/format.h>

#include <limits>

namespace stewart::daemon {
namespace {

using nlohmann::json;
using protocol::Command;
using protocol::ErrorCode;

json ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }


std::optional<json> refused_response(const std::optional<protocol::Error>& refused,
                                     const std::optional<std::int64_t>& id) {
  if (!refused) return std::nullopt;
  return protocol::error_response(id, refused->code, refused->message);
}

json clipped_names(std::uint8_t clipped) {
  json names = json::array();
  for (int i = 0; i < 6; ++i) {
    if ((clipped >> i) & 1) names.push_back(axis_name(i));
  }
  return names;
}

}  // namespace

json telemetry_json(const Telemetry& t) {
  json drives = json::array();
  for (std::size_t i = 0; i < kLegs; ++i) {
    drives.push_back({{"state", hal::to_string(t.drives[i])},
                      {"error_code", t.error_codes[i]},
                      {"commanded", t.legs[i]},
                      {"actual", t.actual[i]},
                      {"following_error", t.following_error[i]},
                      {"tx_errors", t.tx_errors[i]},
                      {"tpdo_missed", t.tpdo_missed[i]},
                      {"reference", hal::to_string(t.reference[i])}});
  }
  const double uptime = t.timing.cycles == 0 ? 0.0 : static_cast<double>(t.time_ns - t.timing.started_ns) * 1e-9;
  const auto& c = t.planner_counters;
  return json{
      {"power", to_string(t.power)},
      {"motion", {{"state", to_string(t.motion)}, {"input_lost", t.input_lost},
                  {"input_lost_actions", t.input_lost_actions}}},
      {"planner", planner::to_string(t.planner_status)},
      {"shutting_down", t.shutting_down},
      {"fault",
       {{"latched", t.fault != FaultReason::kNone},
        {"reason", to_string(t.fault)},
        {"drive", t.fault_drive},
        {"drive_state", t.fault_drive < 0 ? "" : hal::to_string(t.fault_drive_state)},
        {"error_code", t.fault_error_code},
        {"stop", t.fault == FaultReason::kNone ? "" : hal::to_string(t.fault_stop)},
        {"value", t.fault_value},
        {"limit", t.fault_limit},
        {"count", t.faults}}},
      {"pose", t.pose},
      {"target", {{"id", t.target_id}, {"pose", t.target}, {"reached", t.target_reached}}},
      {"path", {{"s", t.s}, {"sdot", t.sdot}, {"lambda_v", t.lambda_v}, {"kappa", t.kappa},
                {"level", to_string(t.level)}, {"velocity_ratio", t.velocity_ratio},
                {"acceleration_ratio", t.acceleration_ratio}, {"jerk_ratio", t.jerk_ratio}}},
      {"legs", {{"commanded", t.legs}, {"velocity", t.leg_velocities}, {"acceleration", t.leg_accelerations},
                {"jerk", t.leg_jerks}, {"actual", t.actual}}},
      {"drives", drives},
      {"stale_cycles", t.stale_cycles},
      {"position_reference", {{"referenced", t.referenced}, {"homing", t.homing}}},
      {"bus", {{"sync_errors", t.sync_errors}, {"emcy_warnings", t.emcy_warnings}, {"reconfiguring", t.reconfiguring}}},
      {"loop",
       {{"cycles", t.timing.cycles},
        {"overruns", t.timing.overruns},
        {"period_ms", ms(t.timing.period_ns)},
        {"uptime_s", uptime},
        {"rate_hz", uptime > 0 ? static_cast<double>(t.timing.cycles) / uptime : 0.0},
        {"lateness_ms", {{"p50", ms(t.timing.lateness_p50)}, {"p99", ms(t.timing.lateness_p99)},
                         {"max", ms(t.timing.lateness_max)}}},
        {"compute_ms", {{"p50", ms(t.timing.compute_p50)}, {"p99", ms(t.timing.compute_p99)},
                        {"max", ms(t.timing.compute_max)}}}}},
      {"stream", {{"samples", t.stream_samples}, {"rejected", t.stream_rejected}, {"timeouts", t.stream_timeouts},
                  {"last_t", t.stream_last_t}, {"mode", planner::to_string(t.stream_mode)},
                  {"lag_s", t.lag_time}, {"lag_m", t.lag_distance}, {"dropped", c.dropped_samples},
                  {"clipped", c.clipped_samples}, {"refused_lag", c.refused_lag}}},
      {"counters", {{"commands", t.commands}, {"moves", c.moves}, {"retargets", c.retargets},
                    {"rejected_moves", c.rejected_moves}, {"stops", c.stops}, {"infeasible_cycles", c.infeasible_cycles},
                    {"velocity_guard_cycles", c.velocity_guard_cycles},
                    {"acceleration_violation_cycles", c.acceleration_violation_cycles},
                    {"velocity_violation_cycles", c.velocity_violation_cycles}}},
  };
}

Service::Service(const Context& context)
    : ctx_(context), frame_(context.config->motion.frame), stream_gate_(context.config->daemon.stream_timeout) {
  const auto& d = ctx_.config->daemon;
  answer_timeout_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::max(d.enable_timeout, d.shutdown_timeout) + 2.0));
}

std::optional<json> Service::send(std::uint64_t ticket, const protocol::Request& request, LoopCommand command) {
  command.ticket = ticket;
  if (!ctx_.commands->try_push(command)) {
    return protocol::error_response(request.id, ErrorCode::kQueueFull,
                                    "the loop has not taken the previous commands yet; retry");
  }
  // Engage and park end with a move at possibly reduced limits: give them longer.
  const bool sequence = command.kind == LoopCommand::Kind::kEngage || command.kind == LoopCommand::Kind::kPark;
  pending_[ticket] = Pending{request.id, request.command,
                             std::chrono::steady_clock::now() + answer_timeout_ * (sequence ? 10 : 1),
                             command.kind == LoopCommand::Kind::kMove ? command.move.request().id : 0};
  return std::nullopt;
}

json Service::status(const protocol::Request& request) const {
  const Telemetry t = ctx_.telemetry->load();
  json response = protocol::ok_response(request.id);
  response["status"] = telemetry_json(t);
  if (ctx_.server != nullptr) {
  const auto& s = *ctx_.server;
  response["status"]["clients"] = {{"connected", s.clients_connected.load()},
                                   {"accepted", s.clients_accepted.load()},
                                   {"rejected", s.clients_rejected.load()},
                                   {"dropped", s.clients_dropped.load()},
                                   {"requests", s.requests.load()},
                                   {"errors", s.errors.load()},
                                   {"rate_limited", s.rate_limited.load()}};
  }
  response["status"]["recorder"] = {{"recording", ctx_.recorder->recording()},
                                    {"path", ctx_.recorder->path()},
                                    {"dropped_rows", t.recorder_dropped}};
  response["status"]["realtime"] = {{"sched_fifo", ctx_.realtime->fifo},
                                    {"memory_locked", ctx_.realtime->memory_locked},
                                    {"pinned", ctx_.realtime->pinned}};
  response["status"]["backend"] = ctx_.backend;
  const auto& limits = ctx_.config->rig.geometry.limits;
  response["status"]["limits"] = {{"stroke", {limits.stroke_min, limits.stroke_max}},
                                  {"velocity", limits.velocity},
                                  {"acceleration", limits.acceleration},
                                  // null: no jerk limit (infinite)
                                  {"jerk", std::isfinite(limits.jerk) ? json(limits.jerk) : json(nullptr)}};
  Pose pose;
  for (int i = 0; i < 6; ++i) pose[i] = t.pose[static_cast<std::size_t>(i)];
  const AxisVector relative = frame_.relative_from_absolute(pose);
  response["status"]["frame"] = {{"pose_neutral", std::vector<double>(relative.data(), relative.data() + 6)},
                                 {"neutral_targets", neutral_targets_},
                                 {"clipped_targets", clipped_targets_},
                                 {"clipped_axes", clipped_axes_}};
  response["status"]["inputs"] = {{"udp", udp_status()}};
  return response;
}

json Service::udp_status() const {
  const auto& config = ctx_.config->udp;
  if (ctx_.udp == nullptr) return {{"enabled", false}};
  const UdpCounters& u = *ctx_.udp;
  json malformed = json::object();
  std::uint64_t total = 0;
  for (std::size_t i = 1; i < inputs::kDecodeErrorCount; ++i) {
    const std::uint64_t n = u.malformed[i].load();
    malformed[inputs::to_string(static_cast<inputs::DecodeError>(i))] = n;
    total += n;
  }
  malformed["total"] = total;
  const std::int64_t last = u.last_target_ns.load();
  const double age = last == 0 ? -1.0
                                : std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch() -
                                                                std::chrono::nanoseconds(last))
                                      .count();
  char source[INET_ADDRSTRLEN] = "";
  const std::uint32_t v4 = u.last_source_v4.load();
  if (v4 != 0) inet_ntop(AF_INET, &v4, source, sizeof(source));
  return {{"enabled", true},
          {"bind", config.bind},
          {"port", config.port},
          {"format", inputs::to_string(config.format)},
          {"engage_park", config.engage_park},
          {"received", u.received.load()},
          {"kernel_dropped", u.kernel_dropped.load()},
          {"accepted", u.accepted.load()},
          {"clipped", u.clipped.load()},
          {"superseded", u.superseded.load()},
          {"dropped_source", u.dropped_source.load()},
          {"rate_limited", u.rate_limited.load()},
          {"out_of_order", u.out_of_order.load()},
          {"malformed", malformed},
          {"refused", {{"not_enabled", u.not_enabled.load()}, {"not_at_rest", u.not_at_rest.load()},
                       {"outside_workspace", u.outside_workspace.load()}, {"queue_full", u.queue_full.load()}}},
          {"engage", u.engage.load()},
          {"park", u.park.load()},
          {"actions_refused", u.actions_refused.load()},
          {"rate_hz", age >= 0 && age < 1.5 ? u.rate_hz.load() : 0.0},
          {"last_target_age_s", age},
          {"last_source", source}};
}

Pose Service::absolute_pose(const protocol::Request& request, std::uint8_t& clipped) {
  clipped = 0;
  if (request.frame == protocol::Frame::kAbsolute) return request.pose;
  FrameTarget target;
  if (!frame_.to_absolute(request.pose, target)) return Pose::Constant(std::numeric_limits<double>::quiet_NaN());
  ++neutral_targets_;
  clipped = target.clipped;
  if (clipped != 0) ++clipped_targets_;
  for (std::size_t i = 0; i < 6; ++i) clipped_axes_[i] += (clipped >> i) & 1u;
  return target.pose;
}

std::optional<json> Service::handle(std::uint64_t ticket, const protocol::Request& request) {
  const auto& id = request.id;
  LoopCommand command;
  switch (request.command) {
    case Command::kHello: {
      json response = protocol::ok_response(id);
      response["protocol"] = protocol::kVersion;
      response["daemon"] = "stewartd";
      response["version"] = STEWARTD_VERSION;
      response["backend"] = ctx_.backend;
      response["period_ms"] = ctx_.config->daemon.period * 1e3;
      response["rig"] = ctx_.config->rig_file;
      return response;
    }
    case Command::kStatus:
      return status(request);
    case Command::kEnable:
      command.kind = LoopCommand::Kind::kEnable;
      return send(ticket, request, command);
    case Command::kDisable:
      command.kind = LoopCommand::Kind::kDisable;
      return send(ticket, request, command);
    case Command::kReset:
      command.kind = LoopCommand::Kind::kReset;
      return send(ticket, request, command);
    case Command::kHomeDrives:
      command.kind = LoopCommand::Kind::kHomeDrives;
      return send(ticket, request, command);
    case Command::kStop:
      command.kind = LoopCommand::Kind::kStop;
      return send(ticket, request, command);
    case Command::kEngage:
    case Command::kPark: {
      const Telemetry t = ctx_.telemetry->load();
      if (t.fault != FaultReason::kNone) {
        return protocol::error_response(id, ErrorCode::kFaultLatched,
                                        fmt::format("fault latched ({}): reset first", to_string(t.fault)));
      }
      command.kind = request.command == Command::kPark ? LoopCommand::Kind::kPark : LoopCommand::Kind::kEngage;
      return send(ticket, request, command);
    }
    case Command::kHome:
    case Command::kMove: {
      const Telemetry t = ctx_.telemetry->load();
      if (auto refused = refused_response(motion_refused(t), id)) return refused;
      planner::MoveRequest move;
      std::uint8_t clipped = 0;
      move.pose = request.command == Command::kHome ? ctx_.config->motion.frame.neutral : absolute_pose(request, clipped);
      move.duration = request.command == Command::kHome ? ctx_.config->daemon.home_duration : request.duration;
      move.id = ticket;
      Pose from;
      for (int i = 0; i < 6; ++i) from[i] = t.pose[static_cast<std::size_t>(i)];
      auto checked = ctx_.planner->validate_move(move, from);
      if (!checked.ok()) return protocol::error_response(id, ErrorCode::kOutsideWorkspace, checked.reason);
      command.kind = LoopCommand::Kind::kMove;
      command.move = checked.value;
      auto refused = send(ticket, request, command);
      if (!refused) pending_[ticket].clipped = clipped;
      return refused;
    }
    case Command::kStream: {
      const Telemetry t = ctx_.telemetry->load();
      const auto now = std::chrono::steady_clock::now();
      const planner::StreamMode mode = request.mode.empty() ? ctx_.planner->config().stream_mode
                                       : request.mode == "follow"   ? planner::StreamMode::kFollow
                                                                    : planner::StreamMode::kPath;
      // A mode the planner refuses on this rig (a jerk limit) is answered with its reason before
      // anything reaches the loop.
      if (ctx_.streams != nullptr && !ctx_.streams->accepts(mode)) {
        return protocol::error_response(id, ErrorCode::kUnsupported, "stream: " + ctx_.streams->refusal(mode));
      }
      // A follow-mode stream may start while the platform moves (it blends from the current motion).
      if (auto refused = refused_response(stream_gate_.check(t, request.t, now, mode), id)) {
        return refused;
      }
      std::uint8_t clipped = 0;
      planner::StreamSample sample{request.t, absolute_pose(request, clipped)};
      auto checked = ctx_.planner->validate_sample(sample, mode);
      if (!checked.ok()) return protocol::error_response(id, ErrorCode::kOutsideWorkspace, checked.reason);
      command.kind = LoopCommand::Kind::kStreamSample;
      command.sample = checked.value;
      if (!ctx_.commands->try_push(command)) {
        return protocol::error_response(id, ErrorCode::kQueueFull, "stream: the loop's command queue is full");
      }
      stream_gate_.accepted(request.t, now);
      json response = protocol::ok_response(id);
      if (clipped != 0) response["clipped"] = clipped_names(clipped);
      return response;
    }
    case Command::kRecord: {
      json response = protocol::ok_response(id);
      if (request.record == protocol::RecordAction::kStart) {
        try {
          ctx_.recorder->start(request.path);
        } catch (const std::exception& e) {
          return protocol::error_response(id, ErrorCode::kIoError, e.what());
        }
        response["path"] = request.path;
      } else {
        const std::string path = ctx_.recorder->path();
        response["rows"] = ctx_.recorder->stop();
        response["path"] = path;
      }
      return response;
    }
    case Command::kInjectFault:
      if (ctx_.config->backend != Backend::kVirtual) {
        return protocol::error_response(id, ErrorCode::kUnsupported,
                                        "inject_fault works only on the virtual backend (simulated drives)");
      }
      command.kind = LoopCommand::Kind::kInjectFault;
      command.drive = request.drive;
      command.fault = request.fault;
      return send(ticket, request, command);
  }
  return protocol::error_response(id, ErrorCode::kInternal, "unhandled command");
}

void Service::collect(std::vector<std::pair<std::uint64_t, json>>& ready) {
  LoopAck ack;
  while (ctx_.acks->try_pop(ack)) {
    const auto it = pending_.find(ack.ticket);
    if (it == pending_.end()) continue;  // timed out already
    json response = ack.code == ErrorCode::kOk ? protocol::ok_response(it->second.id)
                                               : protocol::error_response(it->second.id, ack.code, ack.message);
    if (ack.code == ErrorCode::kOk && it->second.target_id != 0) response["target_id"] = it->second.target_id;
    if (ack.code == ErrorCode::kOk && ack.message[0] != '\0') response["note"] = ack.message;
    if (ack.code == ErrorCode::kOk && it->second.clipped != 0) response["clipped"] = clipped_names(it->second.clipped);
    ready.emplace_back(ack.ticket, std::move(response));
    pending_.erase(it);
  }
  const auto now = std::chrono::steady_clock::now();
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (now > it->second.deadline) {
      ready.emplace_back(it->first, protocol::error_response(
                                        it->second.id, ErrorCode::kTimeout,
                                        fmt::format("{}: the loop did not answer in time",
                                                    protocol::to_string(it->second.command))));
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace stewart::daemon
