// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The UDP input (config inputs.udp, docs/inputs.md): one non-RT thread that reads motion-software
// datagrams from a non-blocking socket with poll() and recvmmsg(), and hands each valid target to the
// loop through its own lock-free queue of LoopCommands (this thread is that queue's single producer,
// the loop its consumer), exactly as the socket's stream samples travel.
//
// Per datagram, in this order: source not in the allow-list -> dropped (counted); above the rate
// budget (token bucket max_rate_hz / burst) -> dropped; decode failure -> counted by reason; DOF
// sequence not after the last one of this stream -> dropped (out of order); older than a later valid
// target of the same batch -> superseded; then the stream admission of the socket (enabled, no fault,
// increasing time) and the planner's sample validation for the stream mode (follow: a target outside
// the stroke or workspace is clipped to a feasible pose, counted). Only targets come
// in, plus engage / park from the start / stop strings when the config allows them. Silence for
// longer than daemon.stream_timeout_ms ends the stream in the loop; the next packet starts a new one
// (sequence numbers start afresh).

#include <sys/socket.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "daemon/controller.hpp"
#include "daemon/stream_gate.hpp"
#include "stewart/inputs/input_sample.hpp"
#include "stewart/inputs/udp_input_config.hpp"
#include "stewart/kinematics/pivot_frame.hpp"

namespace stewart::daemon {

/// Counters for `status` (written by the receiver thread, read from any thread).
struct UdpCounters {
  std::atomic<std::uint64_t> received{0};  ///< datagrams read
  /// Datagrams the kernel dropped because the socket's receive buffer was full (SO_RXQ_OVFL: the
  /// socket's running total, as of the last datagram read). On localhost, sent = received + this.
  std::atomic<std::uint64_t> kernel_dropped{0};
  std::atomic<std::uint64_t> accepted{0};           ///< targets handed to the loop
  std::atomic<std::uint64_t> dropped_source{0};     ///< source not in the allow-list
  std::atomic<std::uint64_t> rate_limited{0};       ///< above max_rate_hz (+ burst)
  std::atomic<std::uint64_t> out_of_order{0};       ///< DOF sequence or JSON t not after the previous one
  std::atomic<std::uint64_t> superseded{0};         ///< a later target arrived in the same read batch
  std::atomic<std::uint64_t> not_enabled{0};        ///< drives not enabled or a fault latched: ignored
  std::atomic<std::uint64_t> not_at_rest{0};        ///< a new stream while the platform still moves
  std::atomic<std::uint64_t> outside_workspace{0};  ///< the planner refused the target
  std::atomic<std::uint64_t> clipped{0};     ///< follow mode: clipped to a feasible pose, then handed over
  std::atomic<std::uint64_t> queue_full{0};  ///< the loop had not taken the earlier ones yet
  std::atomic<std::uint64_t> engage{0}, park{0};  ///< start / stop strings handed to the loop
  std::atomic<std::uint64_t> actions_refused{0};  ///< start / stop strings while engage_park is false
  std::array<std::atomic<std::uint64_t>, inputs::kDecodeErrorCount> malformed{};  ///< by DecodeError
  std::atomic<double> rate_hz{0};                ///< accepted targets per second (smoothed over ~1 s)
  std::atomic<std::int64_t> last_target_ns{0};   ///< CLOCK_MONOTONIC of the last accepted target
  std::atomic<std::uint32_t> last_source_v4{0};  ///< last accepted IPv4 source (network order), 0: none/IPv6
};

/// The pose a decoded target asks for: neutral-relative axis values (surge, sway, heave, roll, pitch,
/// yaw) converted by `frame` (about its pivot, with its scale and limits), or an absolute pose as sent.
/// Non-finite axis values give a NaN pose (the planner refuses it).
Pose target_pose(const inputs::InputSample& sample, const PivotFrame& frame) noexcept;

class UdpReceiver {
 public:
  struct Context {
    const inputs::UdpInputConfig* config = nullptr;
    const planner::Planner* planner = nullptr;  ///< const: only validate_sample is used here
    const Seqlock<Telemetry>* telemetry = nullptr;
    CommandQueue* queue = nullptr;      ///< this thread is the single producer
    const PivotFrame* frame = nullptr;  ///< the deployment's neutral frame (motion.frame)
    double stream_timeout = 0.1;        ///< [s]
    /// How the loop's planner follows the targets: follow (the newest target as fast as the limits
    /// allow, never a backlog) is what live motion-software input needs.
    planner::StreamMode mode = planner::StreamMode::kFollow;
  };

  explicit UdpReceiver(const Context& context);
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  /// Creates and binds the socket. Throws std::runtime_error naming the address and the reason.
  void open();
  /// Reads datagrams until request_stop(). Run it on its own (non-RT) thread.
  void run();
  /// Any thread: makes run() return soon.
  void request_stop() noexcept;
  void close() noexcept;
  /// The port actually bound (the configured one).
  std::uint16_t port() const noexcept { return port_; }

  const UdpCounters& counters() const noexcept { return counters_; }

 private:
  struct Datagram;
  void handle_batch(Datagram* batch, unsigned count, StreamGate::Clock::time_point now);
  bool allowed(const sockaddr* source) const noexcept;
  bool take_token(StreamGate::Clock::time_point now) noexcept;
  void hand_over(const inputs::InputSample& sample, const sockaddr* source,
                 StreamGate::Clock::time_point now);
  void request_action(inputs::InputSample::Kind kind);
  void note_malformed(inputs::DecodeError error, const sockaddr* source);

  Context ctx_;
  int fd_ = -1;
  int wake_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  UdpCounters counters_;
  StreamGate gate_;
  StreamGate::Clock::time_point started_ = StreamGate::Clock::now();
  double tokens_ = 0;
  StreamGate::Clock::time_point refilled_{};
  std::uint64_t window_count_ = 0;
  StreamGate::Clock::time_point window_start_ = StreamGate::Clock::now();
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  std::array<bool, inputs::kDecodeErrorCount> logged_{};  // first packet of each reason is logged
};

}  // namespace stewart::daemon
