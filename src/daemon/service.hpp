// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon side of the protocol: turns validated requests into loop commands and loop answers into
// responses. Runs on the command server's thread (non-RT). Targets are checked here, off the RT path,
// with the planner's own validation (stroke, reachable workspace, the straight segment from the current
// commanded pose), so the loop only ever sees prepared targets.

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "daemon/command_server.hpp"
#include "daemon/controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/realtime.hpp"
#include "daemon/stream_gate.hpp"
#include "daemon/stream_support.hpp"
#include "daemon/udp_receiver.hpp"
#include "stewart/kinematics/pivot_frame.hpp"

namespace stewart::daemon {

/// The `status` object of a snapshot (also used by stewartctl's --json output). Non-RT.
nlohmann::json telemetry_json(const Telemetry& t);

class Service final : public RequestHandler {
 public:
  struct Context {
    const DeploymentConfig* config = nullptr;
    const planner::Planner* planner = nullptr;  ///< const: only validate_* are used here
    CommandQueue* commands = nullptr;           ///< this thread is the single producer
    AckQueue* acks = nullptr;                   ///< this thread is the single consumer
    const Seqlock<Telemetry>* telemetry = nullptr;
    Recorder* recorder = nullptr;
    const ServerCounters* server = nullptr;
    const RealtimeOutcome* realtime = nullptr;
    const char* backend = "";
    const UdpCounters* udp = nullptr;           ///< the UDP input's counters (null: input off)
    const StreamSupport* streams = nullptr;     ///< the stream modes the planner takes (null: all)
  };

  explicit Service(const Context& context);
  /// The server's counters, shown in `status` (the server is built after its handler).
  void attach(const ServerCounters* counters) noexcept { ctx_.server = counters; }

  std::optional<nlohmann::json> handle(std::uint64_t ticket, const protocol::Request& request) override;
  void collect(std::vector<std::pair<std::uint64_t, nlohmann::json>>& ready) override;
  bool has_pending() const override { return !pending_.empty(); }

 private:
  std::optional<nlohmann::json> send(std::uint64_t ticket, const protocol::Request& request, LoopCommand command);
  nlohmann::json status(const protocol::Request& request) const;
  nlohmann::json udp_status() const;
  /// The absolute pose of a move / stream request (converted from the neutral frame when asked);
  /// counts clipped axes.
  Pose absolute_pose(const protocol::Request& request, std::uint8_t& clipped);

  struct Pending {
    std::optional<std::int64_t> id;
    protocol::Command command;
    std::chrono::steady_clock::time_point deadline;
    std::uint64_t target_id = 0;
    std::uint8_t clipped = 0;  ///< neutral-frame move: axes clipped to their limits
  };
  Context ctx_;
  PivotFrame frame_;
  std::uint64_t neutral_targets_ = 0, clipped_targets_ = 0;  // neutral-frame requests, and those clipped
  std::array<std::uint64_t, 6> clipped_axes_{};              // clip count per axis
  std::map<std::uint64_t, Pending> pending_;
  StreamGate stream_gate_;
  std::chrono::steady_clock::duration answer_timeout_;
};

}  // namespace stewart::daemon
