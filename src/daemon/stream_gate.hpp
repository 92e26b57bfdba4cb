// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Admission of stream samples before they go to the loop, shared by every stream source (the socket's
// `stream` command, the UDP input): samples closer together than the stream time-out belong to one
// stream and need increasing times; a new stream may start its clock anew, in path mode only with the
// platform at rest (a follow stream blends from wherever it is). Motion needs enabled drives, no
// latched fault and no engage / park under way. Each source owns its gate. Non-RT (the
// reasons are formatted strings).

#include <chrono>
#include <optional>

#include "daemon/protocol.hpp"
#include "daemon/telemetry.hpp"

namespace stewart::daemon {

/// Enabled drives, no latched fault and no engage / park running, else the error to answer (the loop checks again when it
/// adopts the command).
std::optional<protocol::Error> motion_refused(const Telemetry& t);

class StreamGate {
 public:
  using Clock = std::chrono::steady_clock;
  explicit StreamGate(double stream_timeout_s) : timeout_(stream_timeout_s) {}

  /// True when a sample at `now` continues the current stream (the last one came within the time-out).
  bool same_stream(Clock::time_point now) const noexcept { return seen_ && now - last_wall_ < timeout_; }
  /// Empty when a sample with time `sample_t` of a stream in `mode` may be handed to the loop now;
  /// otherwise why not.
  std::optional<protocol::Error> check(const Telemetry& t, double sample_t, Clock::time_point now,
                                       planner::StreamMode mode) const;
  /// Records a sample that was handed to the loop.
  void accepted(double sample_t, Clock::time_point now) noexcept {
    last_t_ = sample_t;
    last_wall_ = now;
    seen_ = true;
  }
  double last_t() const noexcept { return last_t_; }

 private:
  std::chrono::duration<double> timeout_;
  double last_t_ = 0;
  bool seen_ = false;
  Clock::time_point last_wall_{};
};

}  // namespace stewart::daemon
