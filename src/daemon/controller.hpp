#pragma once
// The body of one 2 ms cycle (DESIGN.md "Data flow of one 2 ms cycle"): read the HAL, take commands
// from the lock-free queue, run the safety checks and the planner step, write the HAL, publish the
// telemetry snapshot, feed the recorder. Everything in cycle() runs on the loop thread: noexcept, no
// allocation, no lock, no logging (events go to the RtLog ring).
//
// Safety behaviour:
//  - a drive that faults, goes offline or leaves operation enabled while the platform is enabled:
//    all six drives get quick stop at once (the platform cannot follow a path with a leg missing) and
//    a fault is latched with the drive, its state and its EMCY code;
//  - the planner refusing a target while moving: it brakes on the current path within the limits
//    (drives still follow), and a fault is latched; a numerical error: quick stop, fault latched;
//  - a latched fault refuses enable / move / stream / home until `reset`;
//  - a stream whose samples stop arriving for longer than the time-out: the stream is ended and the
//    platform comes to rest at the last sample, on its path;
//  - shutdown (SIGTERM): brake to rest on the path, disable the drives, then report finished.
//
// Engage / park (engage_park.cpp): `engage` enables (if needed) and moves to the neutral pose; `park`
// enables (if needed), moves to the park pose at the reduced limits and disables at rest. Moves and
// streams are refused while either runs. A stream that times out while engaged leaves the platform at
// its last sample; after `input_lost_hold` without input it holds, returns to neutral or parks.

#include <atomic>
#include <cstdint>

#include "daemon/loop_command.hpp"
#include "daemon/motion_config.hpp"
#include "daemon/recorder.hpp"
#include "daemon/rt_log.hpp"
#include "daemon/seqlock.hpp"
#include "daemon/spsc_queue.hpp"
#include "daemon/telemetry.hpp"
#include "hal/actuator_hal.hpp"
#include "stewart/planner/planner.hpp"

namespace stewart::daemon {

/// Target ids of the controller's own moves (engage / input lost -> neutral, park); the server's
/// tickets, which name every other move, stay far below.
inline constexpr std::uint64_t kNeutralMoveId = (std::uint64_t{1} << 62) + 1;
inline constexpr std::uint64_t kParkMoveId = (std::uint64_t{1} << 62) + 2;

using CommandQueue = SpscQueue<LoopCommand, 256>;
using AckQueue = SpscQueue<LoopAck, 256>;

struct ControllerSettings {
  double period = 0.002;               ///< loop period [s] (= the planner's ts)
  double stream_timeout = 0.1;         ///< end a stream when no sample came for this long [s]
  double enable_timeout = 2.0;         ///< the whole enable sequence [s]
  double reset_timeout = 1.0;          ///< drives must leave FAULT this long after `reset` [s]
  double disable_timeout = 1.0;        ///< drives must report disabled this long after disable [s]
  double shutdown_timeout = 10.0;      ///< braking + disable on SIGTERM, then give up [s]
  Pose neutral_pose = Pose::Zero();    ///< FK seed at enable
  double target_tolerance = 1e-6;      ///< |pose - target| [m, rad] for target_reached
  planner::PreparedMove neutral_move;  ///< engage / input lost: to the neutral pose (validated at set-up)
  planner::PreparedMove park_move;     ///< park: to the park pose with the reduced limit scale
  double input_lost_hold = 2.0;        ///< [s] at the last target before input_lost acts
  InputLostAction input_lost = InputLostAction::kHold;
};

class Controller {
 public:
  /// Set-up. Every reference must outlive the controller.
  Controller(const ControllerSettings& settings, hal::ActuatorHal& hal, planner::Planner& planner,
             CommandQueue& commands, AckQueue& acks, Seqlock<Telemetry>& telemetry, RtLog& log,
             Recorder& recorder) noexcept;

  /// One cycle at CLOCK_MONOTONIC time `now_ns`, with the loop timing so far. RT thread: noexcept, no
  /// allocation, no blocking.
  void cycle(std::int64_t now_ns, const LoopTiming& timing) noexcept;

  /// Any thread (the signal handler's thread): start the shutdown sequence at the next cycle.
  void request_shutdown() noexcept { shutdown_request_.store(true, std::memory_order_relaxed); }

  /// RT thread (same as cycle): the latest snapshot as published.
  const Telemetry& telemetry() const noexcept { return out_; }

 private:
  void apply(const LoopCommand& command) noexcept;
  bool begin_enable(std::uint64_t ticket) noexcept;
  // engage_park.cpp
  enum class Sequence : std::uint8_t { kNone, kEngage, kPark };
  void apply_sequence(const LoopCommand& command) noexcept;
  void start_sequence(Sequence sequence, std::uint64_t ticket) noexcept;
  void cancel_sequence(protocol::ErrorCode code, const char* message) noexcept;
  void progress_sequence() noexcept;
  void watch_input() noexcept;
  bool settled() noexcept;
  MotionState motion_state() const noexcept;
  void ack(std::uint64_t ticket, protocol::ErrorCode code, const char* message) noexcept;
  void latch(FaultReason reason, int drive, bool quick_stop) noexcept;
  void check_drives() noexcept;
  void disable_now() noexcept;
  void cancel_enable(protocol::ErrorCode code, const char* message) noexcept;
  void progress_enable() noexcept;
  void finish_pending() noexcept;
  void flush_acks() noexcept;
  void publish(std::int64_t now_ns, const LoopTiming& timing) noexcept;
  std::uint64_t cycles_for(double seconds) const noexcept;

  ControllerSettings settings_;
  hal::ActuatorHal& hal_;
  planner::Planner& planner_;
  CommandQueue& commands_;
  AckQueue& acks_;
  Seqlock<Telemetry>& telemetry_;
  RtLog& log_;
  Recorder& recorder_;

  hal::ActuatorFeedback feedback_;
  hal::ActuatorCommand command_;
  planner::PlannerOutput plan_;
  Telemetry out_;
  bool planner_active_ = false;   // planner reset and stepping (enabled or braking to disable)
  bool hal_failed_ = false;
  std::uint64_t cycle_ = 0;

  // One pending operation of each kind; the answer goes out when it completes or times out.
  struct Pending {
    std::uint64_t ticket = 0;
    std::uint64_t deadline = 0;  // cycle
    bool active = false;
  };
  Pending enabling_, disabling_, resetting_;
  std::uint64_t shutdown_deadline_ = 0;
  // Answers of this cycle, pushed after its snapshot is published: a client that reads `status` after
  // an answer always sees the state that answer produced.
  LoopAck cycle_acks_[32];
  std::size_t cycle_ack_count_ = 0;
  std::int64_t last_sample_ns_ = 0;
  bool stream_open_ = false;  // samples were pushed and the stream was not ended yet
  // Engage / park: one sequence at a time, answered when it completes.
  Sequence sequence_ = Sequence::kNone;
  std::uint64_t sequence_ticket_ = 0;  // 0: started by the controller itself (input lost)
  bool sequence_submitted_ = false;    // its move was handed to the planner
  bool sequence_disabling_ = false;    // park: at the park pose, disabling
  std::uint64_t settle_deadline_ = 0;  // park: cycle by which the drives must have caught up (0: not waiting)
  std::uint64_t input_lost_cycle_ = 0; // cycle at which the input was found lost
  std::uint64_t seen_stream_timeouts_ = 0;
  std::uint64_t moves_at_input_loss_ = 0;
  std::atomic<bool> shutdown_request_{false};
};

}  // namespace stewart::daemon
