#include "daemon/service.hpp"

#include <fmt/format.h>

#include <limits>

namespace stewart::daemon {
namespace {

using nlohmann::json;
using protocol::Command;
using protocol::ErrorCode;

json ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

json array6(const std::array<double, 6>& a) { return json(std::vector<double>(a.begin(), a.end())); }

/// Motion commands need enabled drives and no latched fault (the loop checks again when it adopts them).
std::optional<json> motion_refused(const Telemetry& t, const std::optional<std::int64_t>& id) {
  if (t.fault != FaultReason::kNone) {
    return protocol::error_response(id, ErrorCode::kFaultLatched,
                                    fmt::format("fault latched ({}): reset first", to_string(t.fault)));
  }
  if (t.power != PowerState::kEnabled) {
    return protocol::error_response(id, ErrorCode::kNotEnabled,
                                    fmt::format("the drives are {}: enable first", to_string(t.power)));
  }
  if (t.motion == MotionState::kEngaging || t.motion == MotionState::kParking) {
    return protocol::error_response(id, ErrorCode::kBadState,
                                    fmt::format("the platform is {}: wait until it is engaged", to_string(t.motion)));
  }
  return std::nullopt;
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
                      {"actual", t.actual[i]}});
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
        {"count", t.faults}}},
      {"pose", array6(t.pose)},
      {"target", {{"id", t.target_id}, {"pose", array6(t.target)}, {"reached", t.target_reached}}},
      {"path", {{"s", t.s}, {"sdot", t.sdot}, {"lambda_v", t.lambda_v}, {"kappa", t.kappa},
                {"level", to_string(t.level)}, {"velocity_ratio", t.velocity_ratio},
                {"acceleration_ratio", t.acceleration_ratio}}},
      {"legs", {{"commanded", array6(t.legs)}, {"velocity", array6(t.leg_velocities)},
                {"acceleration", array6(t.leg_accelerations)}, {"actual", array6(t.actual)}}},
      {"drives", drives},
      {"stale_cycles", t.stale_cycles},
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
                  {"last_t", t.stream_last_t}}},
      {"counters", {{"commands", t.commands}, {"moves", c.moves}, {"retargets", c.retargets},
                    {"rejected_moves", c.rejected_moves}, {"stops", c.stops}, {"infeasible_cycles", c.infeasible_cycles},
                    {"velocity_guard_cycles", c.velocity_guard_cycles},
                    {"acceleration_violation_cycles", c.acceleration_violation_cycles},
                    {"velocity_violation_cycles", c.velocity_violation_cycles}}},
  };
}

Service::Service(const Context& context) : ctx_(context), frame_(context.config->motion.frame) {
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
                                  {"acceleration", limits.acceleration}};
  Pose pose;
  for (int i = 0; i < 6; ++i) pose[i] = t.pose[static_cast<std::size_t>(i)];
  const AxisVector relative = frame_.relative_from_absolute(pose);
  response["status"]["frame"] = {{"pose_neutral", std::vector<double>(relative.data(), relative.data() + 6)},
                                 {"neutral_targets", neutral_targets_},
                                 {"clipped_targets", clipped_targets_},
                                 {"clipped_axes", clipped_axes_}};
  return response;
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
      if (auto refused = motion_refused(t, id)) return refused;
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
      if (auto refused = motion_refused(t, id)) return refused;
      // Samples closer together than the stream time-out belong to one stream and need increasing t;
      // after a time-out a new stream may start its clock anew.
      const auto now = std::chrono::steady_clock::now();
      const bool same_stream =
          stream_seen_ && now - last_stream_wall_ < std::chrono::duration<double>(ctx_.config->daemon.stream_timeout);
      const bool at_rest = t.sdot == 0.0 && (t.planner_status == planner::Status::kIdle ||
                                             t.planner_status == planner::Status::kFinished ||
                                             t.planner_status == planner::Status::kStreamWaiting);
      if (!same_stream && !at_rest) {
        return protocol::error_response(
            id, ErrorCode::kBadState,
            fmt::format("stream: a new stream starts at rest, but the platform is {} (a move is running, or the "
                        "previous stream timed out after {} ms without samples and is coming to rest)",
                        planner::to_string(t.planner_status), ctx_.config->daemon.stream_timeout * 1e3));
      }
      if (same_stream && request.t <= last_stream_t_) {
        return protocol::error_response(
            id, ErrorCode::kStreamOrder,
            fmt::format("stream: t = {} s is not after the previous sample's t = {} s", request.t, last_stream_t_));
      }
      std::uint8_t clipped = 0;
      planner::StreamSample sample{request.t, absolute_pose(request, clipped)};
      auto checked = ctx_.planner->validate_sample(sample);
      if (!checked.ok()) return protocol::error_response(id, ErrorCode::kOutsideWorkspace, checked.reason);
      command.kind = LoopCommand::Kind::kStreamSample;
      command.sample = checked.value;
      if (!ctx_.commands->try_push(command)) {
        return protocol::error_response(id, ErrorCode::kQueueFull, "stream: the loop's command queue is full");
      }
      last_stream_t_ = request.t;
      last_stream_wall_ = now;
      stream_seen_ = true;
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
