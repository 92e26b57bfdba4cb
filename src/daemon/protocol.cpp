// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace stewart::daemon::protocol {
namespace {

using nlohmann::json;

struct CommandName {
  const char* name;
  Command command;
};
constexpr std::array<CommandName, 14> kCommandNames{{
    {"hello", Command::kHello}, {"status", Command::kStatus}, {"enable", Command::kEnable},
    {"disable", Command::kDisable}, {"reset", Command::kReset}, {"home", Command::kHome},
    {"move", Command::kMove}, {"stream", Command::kStream}, {"stop", Command::kStop},
    {"record", Command::kRecord}, {"inject_fault", Command::kInjectFault}, {"engage", Command::kEngage},
    {"park", Command::kPark}, {"home_drives", Command::kHomeDrives},
}};

const char* type_name(const json& value) {
  if (value.is_number()) return "number";
  return value.type_name();
}

// Thrown inside the parser only; parse_request() turns it into an Error.
struct Reject {
  ErrorCode code;
  std::string message;
};

[[noreturn]] void reject(ErrorCode code, std::string message) { throw Reject{code, std::move(message)}; }

void expect_fields(const json& object, const char* command, std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : object.items()) {
    bool known = key == "cmd" || key == "id";
    for (const char* name : allowed) known = known || key == name;
    if (!known) {
      std::string list = "cmd, id";
      for (const char* name : allowed) list += fmt::format(", {}", name);
      reject(ErrorCode::kUnknownField, fmt::format("{}: unknown field '{}' (allowed: {})", command, key, list));
    }
  }
}

const json& require(const json& object, const char* command, const char* field) {
  const auto it = object.find(field);
  if (it == object.end()) reject(ErrorCode::kMissingField, fmt::format("{}: missing field '{}'", command, field));
  return *it;
}

double number(const json& value, const std::string& where, double lo, double hi) {
  if (!value.is_number()) {
    reject(ErrorCode::kWrongType, fmt::format("{}: expected a number, got {}", where, type_name(value)));
  }
  const double x = value.get<double>();
  if (!std::isfinite(x)) reject(ErrorCode::kNotFinite, fmt::format("{}: value is not finite", where));
  if (x < lo || x > hi) {
    reject(ErrorCode::kOutOfRange, fmt::format("{}: {} is outside [{}, {}]", where, x, lo, hi));
  }
  return x;
}

Frame frame_field(const json& object, const char* command) {
  const auto it = object.find("frame");
  if (it == object.end()) return Frame::kAbsolute;
  if (!it->is_string()) {
    reject(ErrorCode::kWrongType, fmt::format("{}: frame: expected \"absolute\" or \"neutral\", got {}", command,
                                              type_name(*it)));
  }
  const auto name = it->get<std::string>();
  if (name == "absolute") return Frame::kAbsolute;
  if (name == "neutral") return Frame::kNeutral;
  reject(ErrorCode::kOutOfRange,
         fmt::format("{}: frame: expected \"absolute\" or \"neutral\", got \"{}\"", command, name));
}

Pose pose_field(const json& object, const char* command, Frame frame, const Limits& limits) {
  static constexpr std::array<const char*, 6> kAbsolute{"x", "y", "z", "roll", "pitch", "yaw"};
  static constexpr std::array<const char*, 6> kNeutral{"surge", "sway", "heave", "roll", "pitch", "yaw"};
  const auto& names = frame == Frame::kNeutral ? kNeutral : kAbsolute;
  const std::string layout = fmt::format("[{}]", fmt::join(names, ", "));
  const json& value = require(object, command, "pose");
  if (!value.is_array()) {
    reject(ErrorCode::kWrongType, fmt::format("{}: pose: expected an array of 6 numbers {} (frame {}), got {}",
                                              command, layout, to_string(frame), type_name(value)));
  }
  if (value.size() != 6) {
    reject(ErrorCode::kWrongType, fmt::format("{}: pose: expected 6 numbers {} (frame {}), got {}", command, layout,
                                              to_string(frame), value.size()));
  }
  Pose pose;
  for (int i = 0; i < 6; ++i) {
    const double bound = i < 3 ? limits.max_abs_position : limits.max_abs_angle;
    pose[i] = number(value[static_cast<std::size_t>(i)], fmt::format("{}: pose[{}] ({})", command, i, names[i]),
                     -bound, bound);
  }
  return pose;
}

std::string string_field(const json& object, const char* command, const char* field) {
  const json& value = require(object, command, field);
  if (!value.is_string()) {
    reject(ErrorCode::kWrongType, fmt::format("{}: {}: expected a string, got {}", command, field, type_name(value)));
  }
  return value.get<std::string>();
}

std::optional<std::int64_t> read_id(const json& object) {
  const auto it = object.find("id");
  if (it == object.end()) return std::nullopt;
  if (it->is_number_unsigned()) {
    const auto u = it->get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      reject(ErrorCode::kOutOfRange, "id: must fit in a signed 64-bit integer");
    }
    return static_cast<std::int64_t>(u);
  }
  if (it->is_number_integer()) return it->get<std::int64_t>();
  reject(ErrorCode::kWrongType, fmt::format("id: expected an integer, got {}", type_name(*it)));
}

Request parse_object(const json& object, const Limits& limits, std::optional<std::int64_t> id) {
  Request request;
  request.id = id;
  const json& cmd = require(object, "request", "cmd");
  if (!cmd.is_string()) reject(ErrorCode::kWrongType, fmt::format("cmd: expected a string, got {}", type_name(cmd)));
  const auto name = cmd.get<std::string>();
  const CommandName* found = nullptr;
  for (const auto& entry : kCommandNames) {
    if (name == entry.name) found = &entry;
  }
  if (found == nullptr) {
    std::string list;
    for (const auto& entry : kCommandNames) list += fmt::format("{}{}", list.empty() ? "" : ", ", entry.name);
    reject(ErrorCode::kUnknownCommand, fmt::format("unknown command '{}' (known: {})", name, list));
  }
  request.command = found->command;
  const char* c = found->name;
  switch (request.command) {
    case Command::kHello:
    case Command::kStatus:
    case Command::kEnable:
    case Command::kDisable:
    case Command::kReset:
    case Command::kHome:
    case Command::kStop:
    case Command::kEngage:
    case Command::kPark:
    case Command::kHomeDrives:
      expect_fields(object, c, {});
      break;
    case Command::kMove:
      expect_fields(object, c, {"pose", "duration", "frame"});
      request.frame = frame_field(object, c);
      request.pose = pose_field(object, c, request.frame, limits);
      if (object.contains("duration")) {
        request.duration = number(object["duration"], fmt::format("{}: duration", c), 0.0, limits.max_duration);
      }
      break;
    case Command::kStream:
      expect_fields(object, c, {"t", "pose", "mode", "frame"});
      request.t = number(require(object, c, "t"), fmt::format("{}: t", c), -limits.max_abs_time, limits.max_abs_time);
      request.frame = frame_field(object, c);
      request.pose = pose_field(object, c, request.frame, limits);
      if (object.contains("mode")) {
        request.mode = string_field(object, c, "mode");
        if (request.mode != "path" && request.mode != "follow") {
          reject(ErrorCode::kOutOfRange,
                 fmt::format("{}: mode: expected \"path\" or \"follow\", got '{}'", c, request.mode));
        }
      }
      break;
    case Command::kRecord: {
      expect_fields(object, c, {"action", "path"});
      const std::string action = string_field(object, c, "action");
      if (action == "start") {
        request.record = RecordAction::kStart;
        request.path = string_field(object, c, "path");
        if (request.path.empty() || request.path.front() != '/') {
          reject(ErrorCode::kOutOfRange, fmt::format("{}: path: must be an absolute path, got '{}'", c, request.path));
        }
        if (request.path.size() > limits.max_path_bytes || request.path.find('\0') != std::string::npos) {
          reject(ErrorCode::kOutOfRange,
                 fmt::format("{}: path: longer than {} bytes or contains NUL", c, limits.max_path_bytes));
        }
      } else if (action == "stop") {
        request.record = RecordAction::kStop;
        if (object.contains("path")) reject(ErrorCode::kUnknownField, "record: 'path' is only taken by action start");
      } else {
        reject(ErrorCode::kOutOfRange, fmt::format("{}: action: expected 'start' or 'stop', got '{}'", c, action));
      }
      break;
    }
    case Command::kInjectFault: {
      expect_fields(object, c, {"drive", "kind"});
      const json& drive = require(object, c, "drive");
      if (!drive.is_number_integer()) {
        reject(ErrorCode::kWrongType, fmt::format("{}: drive: expected an integer 0..5, got {}", c, type_name(drive)));
      }
      const auto index = drive.get<std::int64_t>();
      if (index < 0 || index >= static_cast<std::int64_t>(kLegs)) {
        reject(ErrorCode::kOutOfRange, fmt::format("{}: drive: {} is outside 0..5", c, index));
      }
      request.drive = static_cast<int>(index);
      const std::string kind = string_field(object, c, "kind");
      if (kind == "fault") {
        request.fault = InjectedFault::kFault;
      } else if (kind == "no_heartbeat") {
        request.fault = InjectedFault::kNoHeartbeat;
      } else if (kind == "silent") {
        request.fault = InjectedFault::kSilent;
      } else if (kind == "reboot") {
        request.fault = InjectedFault::kReboot;
      } else if (kind == "can_warning") {
        request.fault = InjectedFault::kCanWarning;
      } else {
        reject(ErrorCode::kOutOfRange,
               fmt::format("{}: kind: expected 'fault', 'no_heartbeat', 'silent', 'reboot' or 'can_warning', got '{}'",
                           c, kind));
      }
      break;
    }
  }
  return request;
}

}  // namespace

const char* to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kMalformedJson: return "malformed_json";
    case ErrorCode::kNotAnObject: return "not_an_object";
    case ErrorCode::kUnknownCommand: return "unknown_command";
    case ErrorCode::kMissingField: return "missing_field";
    case ErrorCode::kWrongType: return "wrong_type";
    case ErrorCode::kNotFinite: return "not_finite";
    case ErrorCode::kOutOfRange: return "out_of_range";
    case ErrorCode::kUnknownField: return "unknown_field";
    case ErrorCode::kLineTooLong: return "line_too_long";
    case ErrorCode::kRateLimited: return "rate_limited";
    case ErrorCode::kQueueFull: return "queue_full";
    case ErrorCode::kOutsideWorkspace: return "outside_workspace";
    case ErrorCode::kNotEnabled: return "not_enabled";
    case ErrorCode::kFaultLatched: return "fault_latched";
    case ErrorCode::kBadState: return "bad_state";
    case ErrorCode::kStreamOrder: return "stream_order";
    case ErrorCode::kIoError: return "io_error";
    case ErrorCode::kUnsupported: return "unsupported";
    case ErrorCode::kTimeout: return "timeout";
    case ErrorCode::kPlannerRejected: return "planner_rejected";
    case ErrorCode::kShuttingDown: return "shutting_down";
    case ErrorCode::kInternal: return "internal";
    case ErrorCode::kNotHomed: return "not_homed";
  }
  return "unknown";
}

const char* to_string(Command command) noexcept {
  for (const auto& entry : kCommandNames) {
    if (entry.command == command) return entry.name;
  }
  return "unknown";
}

const char* to_string(Frame frame) noexcept { return frame == Frame::kNeutral ? "neutral" : "absolute"; }

const char* to_string(InjectedFault kind) noexcept {
  switch (kind) {
    case InjectedFault::kFault: return "fault";
    case InjectedFault::kNoHeartbeat: return "no_heartbeat";
    case InjectedFault::kSilent: return "silent";
    case InjectedFault::kReboot: return "reboot";
    case InjectedFault::kCanWarning: return "can_warning";
  }
  return "unknown";
}

namespace {

/// Parser callback that refuses a key repeated within one object (the library would keep the last).
class DuplicateKeyCheck {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        open_.emplace_back();
        break;
      case json::parse_event_t::object_end:
        open_.pop_back();
        break;
      case json::parse_event_t::key: {
        auto& keys = open_.back();
        const std::string& key = parsed.get_ref<const std::string&>();
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
          reject(ErrorCode::kMalformedJson,
                 fmt::format("malformed JSON: key '{}' appears twice in one object", key));
        }
        keys.push_back(key);
        break;
      }
      default:
        break;
    }
    return true;
  }

 private:
  std::vector<std::vector<std::string>> open_;  // keys of each object being parsed, innermost last
};

/// Both entry points: parse, map JSON errors, validate. `datagram`: a stream sample without framing.
ParseResult parse_line(std::string_view line, const Limits& limits, bool datagram) {
  ParseResult result;
  // The JSON library ends its input at a NUL byte; the whole line must be the one JSON value.
  if (const auto nul = line.find('\0'); nul != std::string_view::npos) {
    result.error = {ErrorCode::kMalformedJson, fmt::format("malformed JSON at byte {}: NUL byte", nul + 1)};
    return result;
  }
  json object;
  try {
    DuplicateKeyCheck check;
    object = json::parse(
        line.begin(), line.end(),
        [&check](int depth, json::parse_event_t event, json& parsed) { return check(depth, event, parsed); });
  } catch (const Reject& r) {
    result.error = {r.code, r.message};
    return result;
  } catch (const json::parse_error& e) {
    // JSON has no NaN or infinity; a client that sends them gets the non-finite error, not a syntax one.
    for (const char* word : {"NaN", "nan", "Infinity", "inf"}) {
      if (line.find(word) != std::string_view::npos) {
        result.error = {ErrorCode::kNotFinite,
                        fmt::format("malformed JSON at byte {}: NaN and Infinity are not valid numbers", e.byte)};
        return result;
      }
    }
    // e.byte is 1-based; the library's own what() is long and names internal ids, so keep only the gist.
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    result.error = {ErrorCode::kMalformedJson,
                    fmt::format("malformed JSON at byte {}: {}", e.byte,
                                pos == std::string::npos ? what : what.substr(pos))};
    return result;
  } catch (const json::out_of_range& e) {
    // 1e999 and the like overflow a double: the value would be infinite.
    result.error = {ErrorCode::kNotFinite, fmt::format("number too large (not finite as a double): {}", e.what())};
    return result;
  } catch (const json::exception& e) {
    result.error = {ErrorCode::kMalformedJson, fmt::format("malformed JSON: {}", e.what())};
    return result;
  }
  if (!object.is_object()) {
    result.error = {ErrorCode::kNotAnObject,
                    fmt::format("a request must be a JSON object like {{\"cmd\":\"status\"}}, got {}",
                                type_name(object))};
    return result;
  }
  try {
    result.id = read_id(object);
    if (datagram && !object.contains("cmd")) object["cmd"] = "stream";
    result.request = parse_object(object, limits, result.id);
    if (datagram && result.request->command != Command::kStream) {
      result.request.reset();
      reject(ErrorCode::kUnknownCommand, "a datagram carries one stream sample: cmd must be 'stream' or absent");
    }
  } catch (const Reject& r) {
    result.error = {r.code, r.message};
  } catch (const json::exception& e) {
    result.error = {ErrorCode::kWrongType, fmt::format("invalid request: {}", e.what())};
  }
  return result;
}

}  // namespace

ParseResult parse_request(std::string_view line, const Limits& limits) { return parse_line(line, limits, false); }

ParseResult parse_stream_datagram(std::string_view text, const Limits& limits) {
  return parse_line(text, limits, true);
}

nlohmann::json ok_response(const std::optional<std::int64_t>& id) {
  json response = {{"ok", true}};
  if (id) response["id"] = *id;
  return response;
}

nlohmann::json error_response(const std::optional<std::int64_t>& id, ErrorCode code, std::string_view message) {
  json response = {{"ok", false}};
  if (id) response["id"] = *id;
  response["error"] = {{"code", to_string(code)}, {"number", static_cast<int>(code)}, {"message", message}};
  return response;
}

std::string to_line(const nlohmann::json& response) {
  // Replace invalid UTF-8 (e.g. echoed bytes of a bad request) instead of throwing.
  std::string line = response.dump(-1, ' ', false, json::error_handler_t::replace);
  line += '\n';
  return line;
}

nlohmann::json make_request(Command command, std::int64_t id) {
  return json{{"cmd", to_string(command)}, {"id", id}};
}

}  // namespace stewart::daemon::protocol
