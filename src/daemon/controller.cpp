// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/controller.hpp"

#include <cmath>

namespace stewart::daemon {
namespace {

using protocol::ErrorCode;
using planner::Status;

/// The controller's reason for a leg alarm of the HAL.
FaultReason reason_of(hal::LegFault fault) noexcept {
  switch (fault) {
    case hal::LegFault::kNone:
    case hal::LegFault::kDriveFault: return FaultReason::kDriveFault;
    case hal::LegFault::kDriveLost:
    case hal::LegFault::kFeedbackLate: return FaultReason::kDriveLost;
    case hal::LegFault::kDriveRebooted: return FaultReason::kDriveRebooted;
    case hal::LegFault::kFollowingError: return FaultReason::kFollowingError;
    case hal::LegFault::kCommandOutsideStroke: return FaultReason::kCommandOutsideStroke;
    case hal::LegFault::kCommandStep: return FaultReason::kCommandStep;
    case hal::LegFault::kSendFailed: return FaultReason::kSendFailed;
    case hal::LegFault::kBusOff: return FaultReason::kBusOff;
    case hal::LegFault::kEmcyWarning: return FaultReason::kEmcyWarning;
    case hal::LegFault::kEnableTimeout: return FaultReason::kEnableFailed;
  }
  return FaultReason::kDriveFault;
}

bool has_alarm(const hal::ActuatorFeedback& fb) noexcept {
  for (const auto& a : fb.alarm) {
    if (a) return true;
  }
  return false;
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
    case FaultReason::kDriveRebooted: return "drive_rebooted";
    case FaultReason::kFollowingError: return "following_error";
    case FaultReason::kCommandOutsideStroke: return "command_outside_stroke";
    case FaultReason::kCommandStep: return "command_step";
    case FaultReason::kSendFailed: return "send_failed";
    case FaultReason::kBusOff: return "bus_off";
    case FaultReason::kEmcyWarning: return "emcy_warning";
    case FaultReason::kOverruns: return "overruns";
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

void Controller::fault(FaultReason reason, int drive, hal::StopClass stop, double value, double limit) noexcept {
  const bool first = out_.fault == FaultReason::kNone;
  if (first) {
    out_.fault = reason;
    out_.fault_drive = drive;
    out_.fault_stop = stop;
    out_.fault_value = value;
    out_.fault_limit = limit;
    if (drive >= 0) {
      out_.fault_error_code = feedback_.alarm[static_cast<std::size_t>(drive)].code != 0
                                  ? feedback_.alarm[static_cast<std::size_t>(drive)].code
                                  : feedback_.error_code[static_cast<std::size_t>(drive)];
      out_.fault_drive_state = feedback_.state[static_cast<std::size_t>(drive)];
    } else {
      out_.fault_error_code = 0;
      out_.fault_drive_state = hal::DriveState::kOffline;
    }
    ++out_.faults;
    log_.push(LogLevel::kError, "fault latched: reason code {0}, drive {1}, value {2:.6g}, limit {3:.6g} (see status)",
              static_cast<int>(reason), drive, value, limit);
  } else if (stop == hal::StopClass::kQuickStop && out_.fault_stop == hal::StopClass::kPathStop) {
    out_.fault_stop = stop;  // escalated: a drive can no longer follow the path stop under way
    log_.push(LogLevel::kError, "path stop escalated to quick stop: reason code {0}, drive {1}", static_cast<int>(reason),
              drive);
  }
  if (stop == hal::StopClass::kQuickStop) {
    if (out_.power != PowerState::kQuickStop && out_.power != PowerState::kDisabled) {
      hal_.request_quick_stop();
      out_.power = PowerState::kQuickStop;
    }
    planner_active_ = false;
  } else if (planner_active_ && out_.power == PowerState::kEnabled) {
    planner_.request_stop();  // brake on the path within the limits; disabled once at rest and settled
    stream_open_ = false;
    out_.power = PowerState::kDisabling;
  } else if (out_.power == PowerState::kEnabling) {
    disable_now();  // nothing moves yet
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
  // Alarms name their leg and figures; a quick-stop class one goes first. They count in every power
  // state (a drive that reboots while disabled is reported too); only a moving platform needs a stop.
  int path_leg = -1;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const hal::LegAlarm& a = feedback_.alarm[i];
    if (!a) continue;
    if (hal::stop_class(a.fault) == hal::StopClass::kQuickStop) {
      fault(reason_of(a.fault), static_cast<int>(i), hal::StopClass::kQuickStop, a.value, a.limit);
      return;
    }
    if (path_leg < 0) path_leg = static_cast<int>(i);
  }
  if (path_leg >= 0) {
    const hal::LegAlarm& a = feedback_.alarm[static_cast<std::size_t>(path_leg)];
    fault(reason_of(a.fault), path_leg, hal::StopClass::kPathStop, a.value, a.limit);
  }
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
  latch(FaultReason::kHalError, -1, true);  // any_fault that neither a state nor an alarm explains
}

void Controller::check_overruns(const LoopTiming& timing) noexcept {
  // Cycles that ended late, one each however many deadlines they missed: one long stall of the
  // machine is one overrun, a loop whose compute exceeds the period overruns every cycle.
  if (timing.overruns > last_overruns_) {
    ++out_.overrun_run;
  } else {
    out_.overrun_run = 0;
  }
  last_overruns_ = timing.overruns;
  if (out_.overrun_run >= settings_.overrun_cycles) {
    fault(FaultReason::kOverruns, -1, hal::StopClass::kPathStop, static_cast<double>(out_.overrun_run),
          static_cast<double>(settings_.overrun_cycles));
  }
}

bool Controller::settled() const noexcept {
  for (std::size_t i = 0; i < kLegs; ++i) {
    // A leg whose TPDOs stopped has no actual position to judge: it follows its command unseen.
    if (feedback_.alarm[static_cast<std::size_t>(i)].fault == hal::LegFault::kFeedbackLate) continue;
    if (std::abs(command_.position[i] - feedback_.position[i]) > settings_.settle_tolerance) return false;
  }
  return true;
}

const char* Controller::not_referenced() const noexcept {
  if (feedback_.referenced) return nullptr;
  return feedback_.homing
             ? "homing in progress: wait until home-drives has finished"
             : "not homed: run home-drives (incremental encoders, see status drives[].reference)";
}

bool Controller::begin_enable(std::uint64_t ticket) noexcept {
  if (const char* why = not_referenced()) {
    ack(ticket, ErrorCode::kNotHomed, why);
    return false;
  }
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
    case Kind::kHomeDrives:
      if (faulted) return ack(c.ticket, ErrorCode::kFaultLatched, "a fault is latched: reset first");
      if (feedback_.homing) return ack(c.ticket, ErrorCode::kBadState, "homing already in progress");
      if (out_.power != PowerState::kDisabled || enabling_.active || sequence_ != Sequence::kNone) {
        return ack(c.ticket, ErrorCode::kBadState,
                   "home-drives is refused while enabled or moving: disable first");
      }
      if (!hal_.request_homing()) {
        return ack(c.ticket, ErrorCode::kUnsupported,
                   "nothing to home: absolute encoders (canopen.position_reference.encoder)");
      }
      log_.push(LogLevel::kInfo, "home-drives started");
      return ack(c.ticket, ErrorCode::kOk, "homing started: progress in status drives[].reference");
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
      if (out_.power == PowerState::kDisabling) {
        return ack(c.ticket, ErrorCode::kBadState, "the platform is stopping on its path: reset once at rest");
      }
      if (out_.power == PowerState::kQuickStop || feedback_.any_fault || faulted) {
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
      out_.target = to_array(c.move.request().pose);
      // Answered after the step, when the planner has adopted or refused it.
      ack(c.ticket, ErrorCode::kOk, "");
      return;
    case Kind::kStreamSample:
      if (faulted || out_.power != PowerState::kEnabled || !planner_active_ || sequence_ != Sequence::kNone) {
        ++out_.stream_rejected;  // the server answered already; count what the loop could not use
        return;
      }
      if (planner_.push_sample(c.sample) == planner::SampleResult::kAccepted) {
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
      if (faults_ == nullptr) return ack(c.ticket, ErrorCode::kUnsupported, "this backend has no simulated drives");
      if (!faults_->inject_fault(static_cast<std::size_t>(c.drive), c.fault)) {
        return ack(c.ticket, ErrorCode::kOutOfRange, "no simulated drive with that index");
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
  const bool at_rest = planner_.at_rest() && (plan_.status == Status::kIdle || plan_.status == Status::kFinished ||
                                              plan_.status == Status::kStreamWaiting || planner::is_error(plan_.status));
  if (out_.power == PowerState::kDisabling && at_rest) {
    // Disable only with every leg on its command: the drives lag a little behind the stopped command,
    // and a disable then would leave them short of the pose the path ended at.
    if (rest_since_ == 0) rest_since_ = cycle_;
    if (settled()) {
      disable_now();
    } else if (cycle_ - rest_since_ >= cycles_for(settings_.settle_timeout)) {
      ++out_.settle_timeouts;
      log_.push(LogLevel::kWarn, "legs not settled on the command {0} cycles after coming to rest: disabling anyway",
                static_cast<std::int64_t>(cycle_ - rest_since_));
      disable_now();
    }
  }
  if (out_.power != PowerState::kDisabling) rest_since_ = 0;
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
    if (feedback_.reconfiguring) {
      resetting_.deadline = cycle_ + cycles_for(settings_.reset_timeout);  // a rebooted drive is set up again
    } else if (!feedback_.any_fault && !has_alarm(feedback_)) {
      out_.fault = FaultReason::kNone;
      out_.fault_drive = -1;
      out_.fault_error_code = 0;
      out_.fault_value = 0;
      out_.fault_limit = 0;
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
  for (int n = 0; n < 32 && input_ != nullptr && input_->try_pop(command); ++n) {
    ++out_.commands;
    apply(command);  // stream samples, enable / disable; none waits for an answer (ticket 0)
  }

  check_drives();
  check_overruns(timing);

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
  out_.pose = to_array(plan_.pose);
  out_.legs = to_array(command_.position);
  out_.leg_velocities = to_array(plan_.velocities);
  out_.leg_accelerations = to_array(plan_.accelerations);
  out_.leg_jerks = to_array(plan_.jerks);
  out_.actual = to_array(feedback_.position);
  out_.drives = feedback_.state;
  out_.error_codes = feedback_.error_code;
  out_.stale_cycles = feedback_.stale_cycles;
  out_.tx_errors = feedback_.tx_errors;
  out_.tpdo_missed = feedback_.tpdo_missed;
  out_.following_error = feedback_.following_error;
  out_.sync_errors = feedback_.sync_errors;
  out_.emcy_warnings = feedback_.emcy_warnings;
  out_.reconfiguring = feedback_.reconfiguring;
  out_.reference = feedback_.reference;
  out_.referenced = feedback_.referenced;
  out_.homing = feedback_.homing;
  out_.s = plan_.s;
  out_.sdot = plan_.sdot;
  out_.lambda_v = plan_.lambda_v;
  out_.kappa = plan_.kappa;
  out_.level = plan_.level;
  out_.velocity_ratio = plan_.velocity_ratio;
  out_.acceleration_ratio = plan_.acceleration_ratio;
  out_.jerk_ratio = plan_.jerk_ratio;
  out_.planner_counters = plan_.counters;
  out_.stream_mode = plan_.stream_mode;
  out_.lag_time = plan_.lag_time;
  out_.lag_distance = plan_.lag_distance;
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
    r.v_plus = plan_.bounds.V_plus;
    r.a_minus = plan_.bounds.a_minus;
    r.a_plus = plan_.bounds.a_plus;
    r.pose = out_.pose;
    r.legs = out_.legs;
    r.velocities = out_.leg_velocities;
    r.accelerations = out_.leg_accelerations;
    r.jerks = out_.leg_jerks;
    r.actual = out_.actual;
    r.sent = to_array(hal_.sent_targets());
    recorder_.push(r);
  }
}

}  // namespace stewart::daemon
