// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Engage / park and the input-lost action of the controller (see controller.hpp). RT thread: noexcept,
// no allocation, no lock, no logging (events go to the RtLog ring).
//
// A sequence runs in phases, one step per cycle:
//   engage: [enable the drives] -> submit the neutral move -> at rest at neutral: answer, engaged
//   park:   [enable the drives] -> submit the park move (reduced limit scale) -> at rest at the park
//           pose: disable -> drives report disabled: answer, parked
// A fault, disable, stop or shutdown cancels it with an answer saying so. Both moves were validated at
// set-up (ControllerSettings); the planner still checks the actual path when it adopts them.

#include "daemon/controller.hpp"


namespace stewart::daemon {

using planner::Status;
using protocol::ErrorCode;

void Controller::apply_sequence(const LoopCommand& c) noexcept {
  const bool park = c.kind == LoopCommand::Kind::kPark;
  if (out_.fault != FaultReason::kNone) {
    return ack(c.ticket, ErrorCode::kFaultLatched, "a fault is latched: reset first");
  }
  if (out_.power == PowerState::kDisabling || out_.power == PowerState::kQuickStop) {
    return ack(c.ticket, ErrorCode::kBadState, "the drives are being disabled: wait until they are");
  }
  if (sequence_ != Sequence::kNone) {
    if ((sequence_ == Sequence::kPark) == park) {
      return ack(c.ticket, ErrorCode::kBadState,
                 park ? "park already in progress" : "engage already in progress");
    }
    cancel_sequence(ErrorCode::kBadState, park ? "engage cancelled by park" : "park cancelled by engage");
  }
  start_sequence(park ? Sequence::kPark : Sequence::kEngage, c.ticket);
}

void Controller::start_sequence(Sequence sequence, std::uint64_t ticket) noexcept {
  if (out_.power == PowerState::kDisabled && !feedback_.referenced) {
    ack(ticket, ErrorCode::kNotHomed, not_referenced());
    return;
  }
  if (out_.power == PowerState::kDisabled && !begin_enable(0)) {
    ack(ticket, ErrorCode::kFaultLatched, "a drive is in fault (see status): reset first");
    return;
  }
  sequence_ = sequence;
  sequence_ticket_ = ticket;
  sequence_submitted_ = false;
  sequence_disabling_ = false;
  out_.input_lost = false;
  input_lost_cycle_ = 0;
  log_.push(LogLevel::kInfo, sequence == Sequence::kPark ? "park started" : "engage started");
}

void Controller::cancel_sequence(ErrorCode code, const char* message) noexcept {
  if (sequence_ == Sequence::kNone) return;
  ack(sequence_ticket_, code, message);
  sequence_ = Sequence::kNone;
  sequence_ticket_ = 0;
}

void Controller::progress_sequence() noexcept {
  if (sequence_ == Sequence::kNone) return;
  const bool park = sequence_ == Sequence::kPark;
  const planner::PreparedMove& move = park ? settings_.park_move : settings_.neutral_move;
  if (out_.fault != FaultReason::kNone) {
    return cancel_sequence(ErrorCode::kFaultLatched, "fault during engage or park (see status)");
  }
  if (!move.valid()) return cancel_sequence(ErrorCode::kUnsupported, "no neutral or park move was set up");
  if (sequence_disabling_) {
    bool none_enabled = true;
    for (auto s : feedback_.state) none_enabled = none_enabled && s != hal::DriveState::kEnabled;
    if (out_.power == PowerState::kDisabled && none_enabled) {
      ack(sequence_ticket_, ErrorCode::kOk, "");
      sequence_ = Sequence::kNone;
      log_.push(LogLevel::kInfo, "parked");
    }
    return;
  }
  if (out_.power == PowerState::kEnabling) return;  // the enable sequence reports its own failures
  if (out_.power != PowerState::kEnabled || !planner_active_) {
    return cancel_sequence(ErrorCode::kBadState, "the drives left the enabled state");
  }
  if (!sequence_submitted_) {
    planner_.submit(move);
    sequence_submitted_ = true;
    stream_open_ = false;
    out_.target_id = move.request().id;
    for (int i = 0; i < 6; ++i) out_.target[static_cast<std::size_t>(i)] = move.request().pose[i];
    return;
  }
  if (plan_.status == Status::kTargetRejected) {
    return cancel_sequence(ErrorCode::kPlannerRejected, "the planner refused the move from the current pose");
  }
  if (!out_.target_reached || out_.target_id != move.request().id) return;
  if (!park) {
    ack(sequence_ticket_, ErrorCode::kOk, "");
    sequence_ = Sequence::kNone;
    log_.push(LogLevel::kInfo, "engaged at the neutral pose");
    return;
  }
  // At rest at the park pose: disable (finish_pending does it once the planner reports rest and the
  // legs have settled on the command).
  planner_.request_stop();
  out_.power = PowerState::kDisabling;
  sequence_disabling_ = true;
}

void Controller::watch_input() noexcept {
  const bool engaged = out_.power == PowerState::kEnabled && planner_active_ && sequence_ == Sequence::kNone;
  if (out_.stream_timeouts != seen_stream_timeouts_) {
    seen_stream_timeouts_ = out_.stream_timeouts;
    if (engaged) {
      out_.input_lost = true;
      input_lost_cycle_ = 0;  // the hold starts once the platform is at rest at the last sample
      moves_at_input_loss_ = planner_.counters().moves;
      log_.push(
          LogLevel::kWarn,
          "input lost: holding the last target for {2:.1f} s, then action {0} (0 hold, 1 neutral, 2 park)",
          static_cast<int>(settings_.input_lost), 0, settings_.input_lost_hold);
    }
  }
  if (!out_.input_lost) return;
  // New input (a stream or a move) or anything that ends following clears it.
  if (!engaged || stream_open_ || planner_.counters().moves != moves_at_input_loss_) {
    out_.input_lost = false;
    return;
  }
  if (input_lost_cycle_ == 0) {
    if (planner_.at_rest() && plan_.status == Status::kFinished) input_lost_cycle_ = cycle_;
    return;
  }
  if (settings_.input_lost == InputLostAction::kHold ||
      cycle_ - input_lost_cycle_ < cycles_for(settings_.input_lost_hold)) {
    return;
  }

  ++out_.input_lost_actions;
  start_sequence(settings_.input_lost == InputLostAction::kPark ? Sequence::kPark : Sequence::kEngage, 0);
}

MotionState Controller::motion_state() const noexcept {
  if (out_.fault != FaultReason::kNone) return MotionState::kFault;
  if (sequence_ == Sequence::kPark) return MotionState::kParking;
  if (sequence_ == Sequence::kEngage || out_.power == PowerState::kEnabling) return MotionState::kEngaging;
  if (out_.power == PowerState::kDisabled) return MotionState::kParked;
  return MotionState::kEngaged;
}

}  // namespace stewart::daemon
