// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The command protocol shared by stewartd and stewartctl: one JSON object per line in each direction
// over a Unix stream socket. Requests: {"cmd": "<name>", "id": <integer, optional, echoed>, ...fields}.
// Responses: {"ok": true, "id": ..., ...} or {"ok": false, "id": ..., "error": {"code": "<name>",
// "number": <negative int>, "message": "<what was wrong and where>"}}.
// Units on the wire: pose = [x, y, z, roll, pitch, yaw] in metres and radians (Euler convention of
// stewart/types.hpp), times and durations in seconds.
// Everything here is non-RT (allocates, may throw internally); the loop thread never sees JSON.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hal/simulated_fault.hpp"
#include "stewart/types.hpp"

namespace stewart::daemon::protocol {

/// Bumped whenever a request or response changes incompatibly. Reported by `hello`.
inline constexpr int kVersion = 1;

/// Longest accepted request line in bytes (without the newline); longer lines get kLineTooLong.
inline constexpr std::size_t kDefaultMaxLineBytes = 4096;

/// Explicit error codes. The numbers are stable (part of the protocol); names are what clients match on.
enum class ErrorCode : std::int16_t {
  kOk = 0,
  kMalformedJson = -1,     ///< the line is not valid JSON
  kNotAnObject = -2,       ///< valid JSON but not an object
  kUnknownCommand = -3,    ///< "cmd" names no command
  kMissingField = -4,      ///< a required field is absent
  kWrongType = -5,         ///< a field has the wrong JSON type
  kNotFinite = -6,         ///< NaN or infinity (e.g. 1e999)
  kOutOfRange = -7,        ///< a number outside its documented range
  kUnknownField = -8,      ///< a field the command does not take (typos must not be ignored)
  kLineTooLong = -9,       ///< the request line exceeded the limit; the rest of the line is discarded
  kRateLimited = -10,      ///< the client sends faster than its request budget
  kQueueFull = -11,        ///< the loop has not consumed earlier commands yet
  kOutsideWorkspace = -12, ///< target outside the stroke limits or the reachable workspace
  kNotEnabled = -13,       ///< the command needs enabled drives
  kFaultLatched = -14,     ///< a fault is latched; `reset` first
  kBadState = -15,         ///< not possible in the current state (e.g. enable while enabling)
  kStreamOrder = -16,      ///< stream sample time not after the previous one
  kIoError = -17,          ///< file could not be opened or written (record)
  kUnsupported = -18,      ///< not available on this backend (e.g. fault injection on real drives)
  kTimeout = -19,          ///< the loop did not answer in time
  kPlannerRejected = -20,  ///< the planner refused the target (reason in the message)
  kShuttingDown = -21,     ///< the daemon is stopping
  kInternal = -22,         ///< a bug: please report
  kNotHomed = -23,         ///< incremental encoders not homed: `home_drives` first
};

/// Stable lower-case name ("malformed_json"). Any thread, no allocation.
const char* to_string(ErrorCode code) noexcept;

enum class Command : std::uint8_t {
  kHello, kStatus, kEnable, kDisable, kReset, kHome, kMove, kStream, kStop, kRecord, kInjectFault,
  kEngage, kPark, kHomeDrives,
};
const char* to_string(Command command) noexcept;

/// The frame of a move or stream pose (field "frame", default absolute).
enum class Frame : std::uint8_t {
  kAbsolute,  ///< [x, y, z, roll, pitch, yaw] of the platform centre in the base frame
  kNeutral,   ///< [surge, sway, heave, roll, pitch, yaw] of the pivot relative to the neutral pose
              ///< (stewart/kinematics/pivot_frame.hpp), in input units before the frame's scale
};
const char* to_string(Frame frame) noexcept;

enum class RecordAction : std::uint8_t { kStart, kStop };

/// Fault kinds of inject_fault (virtual backend only): the HAL's own enum, named on the wire.
using InjectedFault = hal::SimulatedFault;
const char* to_string(InjectedFault kind) noexcept;

/// One validated request. Only the fields of `command` are meaningful.
struct Request {
  Command command = Command::kHello;
  std::optional<std::int64_t> id;  ///< client's request id, echoed in the response
  Pose pose = Pose::Zero();        ///< move / stream target [m, rad] in `frame`
  Frame frame = Frame::kAbsolute;  ///< move / stream
  double duration = 0.0;           ///< move duration [s]; 0 = as fast as the limits allow
  double t = 0.0;                  ///< stream sample time [s] on the client's clock
  std::string mode;                ///< stream: "path", "follow" or empty (the rig's planner.stream_mode)
  RecordAction record = RecordAction::kStart;
  std::string path;                ///< record file path
  int drive = 0;                   ///< inject_fault: drive index 0..5
  InjectedFault fault = InjectedFault::kFault;
};

struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::string message;
};

struct ParseResult {
  std::optional<Request> request;  ///< set when the line is a valid request
  Error error;                     ///< set otherwise
  std::optional<std::int64_t> id;  ///< the id, when it could be read even from an invalid request
};

/// Range limits applied by the parser, before any rig-specific check.
struct Limits {
  double max_abs_position = 10.0;   ///< |x|, |y|, |z| [m]
  double max_abs_angle = 3.14159265358979323846;  ///< |roll|, |pitch|, |yaw| [rad]
  double max_duration = 3600.0;     ///< move duration [s]
  double max_abs_time = 1.0e7;      ///< stream t [s]
  std::size_t max_path_bytes = 1024;
};

/// Validates one request line (without its newline). Non-RT; never throws.
ParseResult parse_request(std::string_view line, const Limits& limits = {});

/// Validates one stream sample sent without the request framing (a UDP JSON datagram): the fields of
/// `stream` ({"t": ..., "pose": [...]}), "cmd" optional but "stream" when given. Non-RT; never throws.
ParseResult parse_stream_datagram(std::string_view text, const Limits& limits = {});

/// Response builders. Non-RT (allocate).
nlohmann::json ok_response(const std::optional<std::int64_t>& id);
nlohmann::json error_response(const std::optional<std::int64_t>& id, ErrorCode code, std::string_view message);
/// Serialises a response as one line including the trailing '\n'.
std::string to_line(const nlohmann::json& response);

/// Client side: builds the request object for a command (fields are added by the caller).
nlohmann::json make_request(Command command, std::int64_t id);

}  // namespace stewart::daemon::protocol
