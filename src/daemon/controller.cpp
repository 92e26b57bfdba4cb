#include "daemon/controller.hpp"

#include <cmath>

namespace stewart::daemon {
namespace {

using protocol::ErrorCode;
using planner::Status;

template <typename A, typename B>
void copy6(const A& from, B& to) noexcept {
  for (int i = 0; i < 6; ++i) to[static_cast<std::size_t>(i)] = from[i];
}

bool is_moving_status(Status s) noexcept {
  return s == Status::kMoving || s == Status::kStreaming || s == Status::kStopping;
}

}  // namespace

const char* to_string(PowerState state) noexcept {
  switch (state) {
    case PowerState::kDisabled: return "disabled";
    case PowerState::kEnabling: return "enabling";
    case PowerState::kEnabled: return "enabled";
    case PowerState::kDisabling: return "disabling";
    case PowerState::kQuickStop: return "quick_stop";
  }
  return "unknown";
}

const char* to_string(MotionState state) noexcept {
  switch (state) {
    case MotionState::kParked: return "parked";
    case MotionState::kEngaging: return "engaging";
    case MotionState::kEngaged: return "engaged";
    case MotionState::kParking: return "parking";
    case MotionState::kFault: return "fault";
  }
  return "unknown";
}

const char* to_string(FaultReason reason) noexcept {
  switch (reason) {
    case FaultReason::kNone: return "none";
    case FaultReason::kDriveFault: return "drive_fault";
    case FaultReason::kDriveLost: return "drive_lost";
    case FaultReason::kDriveLeftEnabled: return "drive_left_enabled";
    case FaultReason::kHalError: return "hal_error";
    case FaultReason::kEnableFailed: return "enable_failed";
    case FaultReason::kPlannerRejected: return "planner_rejected";
    case FaultReason::kPlannerNumerical: return "planner_numerical";
    case FaultReason::kPlannerReset: return "planner_reset";
    case FaultReason::kInjected: return "injected";
  }
  return "unknown";
}

Controller::Controller(const ControllerSettings& settings, hal::ActuatorHal& hal, planner::Planner& planner,
                       CommandQueue& commands, AckQueue& acks, Seqlock<Telemetry>& telemetry, RtLog& log,
                       Recorder& recorder) noexcept
    : settings_(settings),
      hal_(hal),
      planner_(planner),
      commands_(commands),
      acks_(acks),
      telemetry_(telemetry),
      log_(log),
      recorder_(recorder) {}

std::uint64_t Controller::cycles_for(double seconds) const noexcept {
  return static_cast<std::uint64_t>(std::ceil(seconds / settings_.period));
}

void Controller::ack(std::uint64_t ticket, ErrorCode code, const char* message) noexcept {
  if (ticket == 0) return;
  if (cycle_ack_count_ < std::size(cycle_acks_)) {
    cycle_acks_[cycle_ack_count_++] = LoopAck{ticket, code, message};
    return;
  }
  if (!acks_.try_push(LoopAck{ticket, code, message})) {
    // The server times the request out itself; nothing else can be done without blocking.
    log_.push(LogLevel::kWarn, "acknowledgement queue full: answer to ticket {0} lost", static_cast<std::int64_t>(ticket));
  }
}

void Controller::latch(FaultReason reason, int drive, bool quick_stop) noexcept {
  if (out_.fault == FaultReason::kNone) {
    out_.fault = reason;
    out_.fault_drive = drive;
    if (drive >= 0) {
      out_.fault_error_code = feedback_.error_code[static_cast<std::size_t>(drive)];
      out_.fault_drive_state = feedback_.state[static_cast<std::size_t>(drive)];
    } else {
      out_.fault_error_code = 0;
      out_.fault_drive_state = hal::DriveState::kOffline;
    }
    ++out_.faults;
    log_.push(LogLevel::kError, "fault latched: reason code {0}, drive {1}, EMCY {2}", static_cast<int>(reason), drive,
              out_.fault_error_code);
  }
  if (quick_stop) {
    hal_.request_quick_stop();
    out_.power = PowerState::kQuickStop;
    planner_active_ = false;
  }
  // Whoever waits for enable learns it now.
  cancel_enable(ErrorCode::kFaultLatched, "fault during enable (see status)");
}

void Controller::disable_now() noexcept {
  hal_.request_disable();
  out_.power = PowerState::kDisabled;
  planner_active_ = false;
}

void Controller::cancel_enable(ErrorCode code, const char* message) noexcept {
  if (!enabling_.active) return;
  ack(enabling_.ticket, code, message);
  enabling_.active = false;
}

void Controller::flush_acks() noexcept {
  for (std::size_t i = 0; i < cycle_ack_count_; ++i) {
    if (!acks_.try_push(cycle_acks_[i])) {
      log_.push(LogLevel::kWarn, "acknowledgement queue full: answer to ticket {0} lost",
                static_cast<std::int64_t>(cycle_acks_[i].ticket));
    }
  }
  cycle_ack_count_ = 0;
}

void Controller::check_drives() noexcept {
  // While the drives should follow, any drive that does not is a fault of the whole platform.
  if (out_.power != PowerState::kEnabled && out_.power != PowerState::kDisabling) return;
  if (hal_failed_) {
    latch(FaultReason::kHalError, -1, true);
    return;
  }
  if (feedback_.all_enabled && !feedback_.any_fault) return;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const hal::DriveState s = feedback_.state[i];
    if (s == hal::DriveState::kEnabled) continue;
    const FaultReason reason = s == hal::DriveState::kFault     ? FaultReason::kDriveFault
                               : s == hal::DriveState::kOffline ? FaultReason::kDriveLost
                                                                : FaultReason::kDriveLeftEnabled;
    latch(reason, static_cast<int>(i), true);
    return;
  }
  latch(FaultReason::kDriveFault, -1, true);  // any_fault without a drive state saying so
}

bool Controller::begin_enable(std::uint64_t ticket) noexcept {
  // A drive already in fault cannot enable (an offline one gets until the enable time-out: right
  // after start-up the first TPDOs may not have arrived yet).
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (feedback_.state[i] == hal::DriveState::kFault) {
      latch(FaultReason::kDriveFault, static_cast<int>(i), false);
      ack(ticket, ErrorCode::kFaultLatched, "a drive is in fault (see status): reset first");
      return false;
    }
  }
  hal_.request_enable(feedback_.position);
  out_.power = PowerState::kEnabling;
  enabling_ = {ticket, cycle_ + cycles_for(settings_.enable_timeout), true};
  return true;
}

void Controller::apply(const LoopCommand& c) noexcept {
  using Kind = LoopCommand::Kind;
  const bool faulted = out_.fault != FaultReason::kNone;
  if (out_.shutting_down && c.kind != Kind::kShutdown) {
    ack(c.ticket, ErrorCode::kShuttingDown, "the daemon is shutting down");
    return;
  }
  switch (c.kind) {
    case Kind::kEnable:
      if (faulted) return ack(c.ticket, ErrorCode::kFaultLatched, "a fault is latched: reset first");
      if (out_.power == PowerState::kEnabled) return ack(c.ticket, ErrorCode::kOk, "already enabled");
      if (out_.power != PowerState::kDisabled || enabling_.active) {
        return ack(c.ticket, ErrorCode::kBadState, "enable is only possible from disabled");
      }
      begin_enable(c.ticket);
      return;
    case Kind::kEngage:
    case Kind::kPark:
      return apply_sequence(c);
    case Kind::kDisable:
      cancel_sequence(ErrorCode::kBadState, "cancelled by disable");
      if (out_.power == PowerState::kDisabled) return ack(c.ticket, ErrorCode::kOk, "already disabled");
      if (disabling_.active) return ack(c.ticket, ErrorCode::kBadState, "already disabling");
      if (out_.power == PowerState::kEnabled && planner_active_) {
        planner_.request_stop();  // brake on the path first; disable once at rest
        out_.power = PowerState::kDisabling;
      } else {
        disable_now();
        cancel_enable(ErrorCode::kBadState, "enable cancelled by disable");
      }
      disabling_ = {c.ticket, cycle_ + cycles_for(settings_.disable_timeout + settings_.shutdown_timeout), true};
      return;
    case Kind::kReset:
      if (!faulted && !feedback_.any_fault) return ack(c.ticket, ErrorCode::kOk, "no fault latched");
      if (resetting_.active) return ack(c.ticket, ErrorCode::kBadState, "reset already in progress");
      if (out_.power == PowerState::kQuickStop || feedback_.any_fault) {
        hal_.request_fault_reset();
        disable_now();
      }
      resetting_ = {c.ticket, cycle_ + cycles_for(settings_.reset_timeout), true};
      return;
    case Kind::kMove:
      if (faulted) return ack(c.ticket, ErrorCode::kFaultLatched, "a fault is latched: reset first");
      if (out_.power != PowerState::kEnabled || !planner_active_) {
        return ack(c.ticket, ErrorCode::kNotEnabled, "the drives are not enabled");
      }
      if (sequence_ != Sequence::kNone) {
        return ack(c.ticket, ErrorCode::kBadState, "engage or park in progress: wait for it to finish");
      }
      planner_.submit(c.move);
      stream_open_ = false;
      out_.target_id = c.move.request().id;
      copy6(c.move.request().pose, out_.target);
      // Answered after the step, when the planner has adopted or refused it.
      ack(c.ticket, ErrorCode::kOk, "");
      return;
    case Kind::kStreamSample:
      if (faulted || out_.power != PowerState::kEnabled || !planner_active_ || sequence_ != Sequence::kNone) {
        ++out_.stream_rejected;  // the server answered already; count what the loop could not use
        return;
      }
      if (planner_.push_sample(c.sample)) {
        ++out_.stream_samples;
        out_.stream_last_t = c.sample.sample().time;
        last_sample_ns_ = out_.time_ns;
        stream_open_ = true;
        out_.target_id = 0;
      } else {
        ++out_.stream_rejected;
      }
      return;
    case Kind::kStop:
      cancel_sequence(ErrorCode::kBadState, "cancelled by stop");
      if (planner_active_) planner_.request_stop();
      stream_open_ = false;
      out_.target_id = 0;
      return ack(c.ticket, ErrorCode::kOk, "");
    case Kind::kInjectFault: {
      const auto kind = c.fault == protocol::InjectedFault::kFault         ? hal::SimulatedFault::kFault
                        : c.fault == protocol::InjectedFault::kNoHeartbeat ? hal::SimulatedFault::kNoHeartbeat
                                                                           : hal::SimulatedFault::kSilent;
      if (!hal_.inject_fault(static_cast<std::size_t>(c.drive), kind)) {
        return ack(c.ticket, ErrorCode::kUnsupported, "this backend has no simulated drives");
      }
      log_.push(LogLevel::kWarn, "injected fault kind {0} into simulated drive {1}", static_cast<int>(c.fault), c.drive);
      return ack(c.ticket, ErrorCode::kOk, "");
    }
    case Kind::kShutdown:
      cancel_sequence(ErrorCode::kShuttingDown, "the daemon is shutting down");
      out_.shutting_down = true;
      shutdown_deadline_ = cycle_ + cycles_for(settings_.shutdown_timeout);
      if (planner_active_ && out_.power == PowerState::kEnabled) {
        planner_.request_stop();
        out_.power = PowerState::kDisabling;
      } else if (out_.power != PowerState::kDisabling) {
        disable_now();
      }
      cancel_enable(ErrorCode::kShuttingDown, "the daemon is shutting down");
      return ack(c.ticket, ErrorCode::kOk, "");
  }
}

void Controller::progress_enable() noexcept {
  if (!enabling_.active || out_.power != PowerState::kEnabling) return;
  int not_enabled = -1;
  int faulted = -1;
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (feedback_.state[i] != hal::DriveState::kEnabled && not_enabled < 0) not_enabled = static_cast<int>(i);
    if (feedback_.state[i] == hal::DriveState::kFault && faulted < 0) faulted = static_cast<int>(i);
  }
  // Only a drive in FAULT ends the attempt early: right after start-up drives may still show offline
  // until their first TPDO, and a drive that stays offline fails at the deadline.
  if (faulted >= 0) {
    latch(FaultReason::kEnableFailed, faulted, true);
  } else if (feedback_.all_enabled) {
    // Start the planner at the pose the drives actually hold, so that enabling never jumps.
    if (planner_.reset_from_lengths(feedback_.position, settings_.neutral_pose)) {
      planner_active_ = true;
      out_.power = PowerState::kEnabled;
      ack(enabling_.ticket, ErrorCode::kOk, "");
      enabling_.active = false;
      log_.push(LogLevel::kInfo, "drives enabled");
    } else {
      latch(FaultReason::kPlannerReset, -1, true);
    }
  } else if (cycle_ >= enabling_.deadline) {
    latch(FaultReason::kEnableFailed, not_enabled, true);
  }
}

void Controller::finish_pending() noexcept {
  if (out_.power == PowerState::kDisabling && planner_.at_rest() &&
      (plan_.status == Status::kIdle || plan_.status == Status::kFinished ||
       plan_.status == Status::kStreamWaiting || planner::is_error(plan_.status))) {
    disable_now();
  }
  bool none_enabled = true;
  for (auto s : feedback_.state) none_enabled = none_enabled && s != hal::DriveState::kEnabled;
  if (disabling_.active) {
    if (out_.power == PowerState::kDisabled && none_enabled) {
      ack(disabling_.ticket, ErrorCode::kOk, "");
      disabling_.active = false;
    } else if (cycle_ >= disabling_.deadline) {
      ack(disabling_.ticket, ErrorCode::kTimeout, "drives did not report disabled in time");
      disabling_.active = false;
    }
  }
  if (resetting_.active) {
    if (!feedback_.any_fault) {
      out_.fault = FaultReason::kNone;
      out_.fault_drive = -1;
      out_.fault_error_code = 0;
      ack(resetting_.ticket, ErrorCode::kOk, "");
      resetting_.active = false;
      log_.push(LogLevel::kInfo, "fault reset");
    } else if (cycle_ >= resetting_.deadline) {
      ack(resetting_.ticket, ErrorCode::kFaultLatched, "a drive is still in fault after reset (see status)");
      resetting_.active = false;
    }
  }
  if (out_.shutting_down && !out_.finished) {
    if ((out_.power == PowerState::kDisabled && none_enabled) || out_.power == PowerState::kQuickStop ||
        cycle_ >= shutdown_deadline_) {
      if (out_.power != PowerState::kDisabled) hal_.request_disable();
      out_.finished = true;
    }
  }
}

void Controller::cycle(std::int64_t now_ns, const LoopTiming& timing) noexcept {
  ++cycle_;
  out_.time_ns = now_ns;
  hal_failed_ = hal_.read(feedback_) != hal::Result::kOk;

  LoopCommand command;
  if (shutdown_request_.load(std::memory_order_relaxed) && !out_.shutting_down) {
    command.kind = LoopCommand::Kind::kShutdown;
    apply(command);
  }
  std::uint64_t move_tickets[8];
  std::size_t moves = 0;
  for (int n = 0; n < 32 && commands_.try_pop(command); ++n) {
    ++out_.commands;
    if (command.kind == LoopCommand::Kind::kMove && out_.fault == FaultReason::kNone &&
        out_.power == PowerState::kEnabled && planner_active_ && !out_.shutting_down && moves < 8 &&
        sequence_ == Sequence::kNone) {
      // Moves are answered after this cycle's step (adopted or refused).
      const std::uint64_t ticket = command.ticket;
      command.ticket = 0;
      apply(command);
      move_tickets[moves++] = ticket;
      continue;
    }
    apply(command);
  }

  check_drives();

  // Stream time-out: no sample for too long -> end the stream, the planner comes to rest at the last one.
  if (stream_open_ && planner_active_ &&
      static_cast<double>(now_ns - last_sample_ns_) * 1e-9 > settings_.stream_timeout) {
    planner_.end_stream();
    stream_open_ = false;
    ++out_.stream_timeouts;
    log_.push(LogLevel::kWarn, "stream time-out: no sample for {2:.3f} s; coming to rest at the last sample", 0, 0,
              static_cast<double>(now_ns - last_sample_ns_) * 1e-9);
  }

  progress_enable();
  watch_input();
  progress_sequence();

  if (planner_active_) {
    const std::uint64_t rejected_before = planner_.counters().rejected_moves;
    const Status status = planner_.step(plan_);
    if (status == Status::kNumericalError) {
      latch(FaultReason::kPlannerNumerical, -1, true);
    } else if (status == Status::kTargetRejected || plan_.counters.rejected_moves != rejected_before) {
      for (std::size_t i = 0; i < moves; ++i) {
        ack(move_tickets[i], ErrorCode::kPlannerRejected, "the planner refused the move from the current state");
      }
      moves = 0;
      if (is_moving_status(status) || status == Status::kTargetRejected) {
        latch(FaultReason::kPlannerRejected, -1, false);  // it brakes on the current path by itself
      }
    }
    if (!planner::is_error(status) || status == Status::kTargetRejected) {
      command_.position = plan_.lengths;
    }
  } else {
    // Not following: hold where the drives are (the master also sends the actual position while disabled).
    command_.position = feedback_.position;
    plan_.status = Status::kNotReset;
  }
  for (std::size_t i = 0; i < moves; ++i) ack(move_tickets[i], ErrorCode::kOk, "");

  finish_pending();

  if (hal_.write(command_) != hal::Result::kOk) hal_failed_ = true;
  publish(now_ns, timing);
  flush_acks();
}

void Controller::publish(std::int64_t now_ns, const LoopTiming& timing) noexcept {
  out_.timing = timing;
  out_.planner_status = planner_active_ ? plan_.status : Status::kNotReset;
  copy6(plan_.pose, out_.pose);
  copy6(command_.position, out_.legs);
  copy6(plan_.velocities, out_.leg_velocities);
  copy6(plan_.accelerations, out_.leg_accelerations);
  copy6(feedback_.position, out_.actual);
  out_.drives = feedback_.state;
  out_.error_codes = feedback_.error_code;
  out_.stale_cycles = feedback_.stale_cycles;
  out_.s = plan_.s;
  out_.sdot = plan_.sdot;
  out_.lambda_v = plan_.lambda_v;
  out_.kappa = plan_.kappa;
  out_.level = plan_.level;
  out_.velocity_ratio = plan_.velocity_ratio;
  out_.acceleration_ratio = plan_.acceleration_ratio;
  out_.planner_counters = plan_.counters;
  // The planner reports kFinished once at rest at the end of its last move; target_id is ours (the move
  // last submitted), so a stopped or replaced move never counts as reached.
  bool reached = planner_active_ && plan_.status == Status::kFinished && out_.target_id != 0;
  for (int i = 0; i < 6 && reached; ++i) {
    reached = std::abs(plan_.pose[i] - out_.target[static_cast<std::size_t>(i)]) <= settings_.target_tolerance;
  }
  out_.target_reached = reached;
  out_.motion = motion_state();
  out_.recorder_dropped = recorder_.dropped();
  telemetry_.store(out_);

  if (recorder_.active()) {
    RecordSample r;
    r.t = static_cast<double>(now_ns - timing.started_ns) * 1e-9;
    r.power = static_cast<std::uint8_t>(out_.power);
    r.planner_status = static_cast<std::int8_t>(out_.planner_status);
    r.level = static_cast<std::uint8_t>(plan_.level);
    r.fault = out_.fault != FaultReason::kNone;
    r.s = plan_.s;
    r.sdot = plan_.sdot;
    r.sddot = plan_.sddot;
    r.lambda_v = plan_.lambda_v;
    r.kappa = plan_.kappa;
    r.v_bound = plan_.v_filter;
    r.a_minus = plan_.bounds.a_minus;
    r.a_plus = plan_.bounds.a_plus;
    r.pose = out_.pose;
    r.legs = out_.legs;
    copy6(plan_.velocities, r.velocities);
    copy6(plan_.accelerations, r.accelerations);
    r.actual = out_.actual;
    recorder_.push(r);
  }
}

}  // namespace stewart::daemon
