// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/virtual/simulated_drive.hpp"

#include <cmath>

#include <algorithm>
#include <cstring>

#include "hal/canopen/drive_objects.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/pdo.hpp"
#include "hal/canopen/sdo.hpp"

namespace stewart::sim {

using canopen::NmtCommand;
using canopen::NmtState;
using canopen::SdoAbort;
using cia402::State;
namespace obj = canopen::object;
namespace cob = canopen::cob;

namespace {
constexpr std::uint32_t abort(SdoAbort a) noexcept {
  return static_cast<std::uint32_t>(a);
}
constexpr double kStoppedVelocity = 1e-4;  ///< [m/s] below this a stopping ramp is complete
constexpr std::uint8_t kRegGeneric = 0x01, kRegCommunication = 0x10, kRegProfile = 0x20;
constexpr std::uint16_t kInternalLimit = 1u << 11;  ///< statusword bit 11
constexpr std::uint16_t kLabel = 0x2000, kVendorParameters = 0x2001, kSetpointExtrapolation = 0x2003;
constexpr const char* kDeviceName = "stewartd simulated CiA 402 drive";
constexpr const char* kHardwareVersion = "sim";
constexpr const char* kSoftwareVersion = "stewart-drivesim 1";

bool power_on_state(State s) noexcept {
  return s == State::kSwitchedOn || s == State::kOperationEnabled || s == State::kQuickStopActive ||
         s == State::kFaultReactionActive;
}
}  // namespace

SimulatedDrive::SimulatedDrive(const SimulatedDriveParams& params) noexcept
    : p_(params), servo_(params.servo) {
  servo_.reset(p_.initial_length);
  command_ = p_.initial_length;
  objects_ = factory_objects();
  lose_reference();
}

DriveObjectValues SimulatedDrive::factory_objects() const noexcept {
  DriveObjectValues o;
  const double cpm = p_.units.counts_per_metre();
  o.profile_deceleration = static_cast<std::uint32_t>(std::lround(p_.servo.max_acceleration * cpm));
  o.quick_stop_deceleration = o.profile_deceleration;
  o.following_error_window = static_cast<std::uint32_t>(std::lround(p_.following_error_limit * cpm));
  o.max_profile_velocity = static_cast<std::uint32_t>(std::lround(p_.servo.max_velocity * cpm));
  o.max_motor_speed = static_cast<std::uint32_t>(std::lround(p_.servo.max_velocity / p_.units.lead * 60.0));
  o.homing_switch_speed = static_cast<std::uint32_t>(std::lround(0.01 * p_.servo.max_velocity * cpm));
  o.homing_zero_speed = o.homing_switch_speed;
  o.homing_acceleration = static_cast<std::uint32_t>(std::lround(0.1 * p_.servo.max_acceleration * cpm));
  return o;
}

std::int32_t SimulatedDrive::counts_of(double length) const noexcept {
  const double c = std::round((length - p_.units.offset) * p_.units.counts_per_metre()) +
                   static_cast<double>(encoder_shift_);
  if (!(c > -2147483648.0)) return std::numeric_limits<std::int32_t>::min();
  if (!(c < 2147483647.0)) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(c);
}

double SimulatedDrive::length_of(std::int32_t counts) const noexcept {
  return p_.units.offset + static_cast<double>(static_cast<std::int64_t>(counts) - encoder_shift_) /
                               p_.units.counts_per_metre();
}

void SimulatedDrive::lose_reference() noexcept {
  homing_phase_ = HomingPhase::kIdle;
  homing_velocity_ = 0.0;
  homing_error_ = false;
  if (!p_.incremental) {
    encoder_shift_ = 0;
    homed_ = true;
    return;
  }
  // The counter starts wherever the cylinder stands: the count says nothing about the length.
  encoder_shift_ = 0;
  encoder_shift_ = static_cast<std::int64_t>(p_.power_on_counts) - counts_of(servo_.state().position);
  homed_ = false;
}

bool SimulatedDrive::switch_active(double length) const noexcept {
  if (faults_.switch_dead) return false;
  const std::int8_t m = objects_.homing_method;
  if (m == canopen::homing_method::kHomeSwitchIndex || m == canopen::homing_method::kHomeSwitchEdge)
    return length >= p_.home_switch;
  return length <= p_.negative_limit_switch;
}

bool SimulatedDrive::homing_searching() const noexcept {
  return homing_phase_ == HomingPhase::kSearchSwitch || homing_phase_ == HomingPhase::kSearchEdge ||
         homing_phase_ == HomingPhase::kSearchIndex;
}

void SimulatedDrive::reference_found(double at) noexcept {
  encoder_shift_ = 0;
  encoder_shift_ = static_cast<std::int64_t>(objects_.home_offset) - counts_of(at);
  homed_ = true;
  homing_phase_ = HomingPhase::kStopping;
}

void SimulatedDrive::start_homing() noexcept {
  namespace m = canopen::homing_method;
  const double cpm = p_.units.counts_per_metre();
  const double position = servo_.state().position;
  const double fast = objects_.homing_switch_speed / cpm;
  const double slow = objects_.homing_zero_speed / cpm;
  homing_error_ = false;
  homed_ = false;  // a new homing run invalidates the old reference until it finds the new one
  homing_velocity_ = 0.0;
  command_ = position;
  switch (objects_.homing_method) {
    case m::kCurrentPosition:
    case m::kCurrentPositionOld:
      reference_found(position);
      return;
    case m::kHomeSwitchIndex:
    case m::kHomeSwitchEdge:  // the switch is active above its edge: search upwards, leave it downwards
      homing_phase_ = switch_active(position) ? HomingPhase::kSearchEdge : HomingPhase::kSearchSwitch;
      homing_goal_ = homing_phase_ == HomingPhase::kSearchEdge ? -slow : fast;
      return;
    case m::kNegativeLimitIndex:
    case m::kNegativeLimitEdge:  // active below its edge: search downwards, leave it upwards
      homing_phase_ = switch_active(position) ? HomingPhase::kSearchEdge : HomingPhase::kSearchSwitch;
      homing_goal_ = homing_phase_ == HomingPhase::kSearchEdge ? slow : -fast;
      return;
    default:  // 0x6098 = 0 or a method this drive does not have
      homing_error_ = true;
      homing_phase_ = HomingPhase::kIdle;
      return;
  }
}

void SimulatedDrive::homing_profile(double dt) noexcept {
  const double cpm = p_.units.counts_per_metre();
  double a = std::max(objects_.homing_acceleration / cpm, 1e-6);
  if (homing_error_)
    a = std::max(a, objects_.quick_stop_deceleration / cpm);  // stop at the end of the stroke
  const double goal = homing_searching() ? homing_goal_ : 0.0;
  const double dv = a * dt;
  if (std::abs(goal - homing_velocity_) <= dv) {
    homing_velocity_ = goal;
  } else {
    homing_velocity_ += std::copysign(dv, goal - homing_velocity_);
  }
  command_ += homing_velocity_ * dt;
}

void SimulatedDrive::homing_detect(double before) noexcept {
  namespace m = canopen::homing_method;
  const double after = servo_.state().position;
  const std::int8_t method = objects_.homing_method;
  const bool home_switch = method == m::kHomeSwitchIndex || method == m::kHomeSwitchEdge;
  const double slow = objects_.homing_zero_speed / p_.units.counts_per_metre();
  switch (homing_phase_) {
    case HomingPhase::kSearchSwitch:
      if (switch_active(after)) {
        homing_phase_ = HomingPhase::kSearchEdge;  // back out slowly
        homing_goal_ = home_switch ? -slow : slow;
      }
      break;
    case HomingPhase::kSearchEdge:
      if (!switch_active(after)) {
        if (method == m::kHomeSwitchEdge || method == m::kNegativeLimitEdge) {
          reference_found(home_switch ? p_.home_switch : p_.negative_limit_switch);
        } else {
          homing_phase_ = HomingPhase::kSearchIndex;  // on in the same direction to the next index pulse
        }
      }
      break;
    case HomingPhase::kSearchIndex: {
      const double base = p_.units.offset + p_.index_phase;
      const double k_before = std::floor((before - base) / p_.units.lead);
      const double k_after = std::floor((after - base) / p_.units.lead);
      if (k_before != k_after) reference_found(base + p_.units.lead * std::max(k_before, k_after));
      break;
    }
    default:
      break;
  }
  // The end of the stroke in the direction of the search (the drive's end-of-travel switch).
  if (homing_searching() &&
      ((after >= p_.stroke_max && homing_goal_ > 0) || (after <= p_.stroke_min && homing_goal_ < 0))) {
    homing_error_ = true;  // the end of the stroke without the switch: it is missing or broken
    homing_phase_ = HomingPhase::kAborting;
  }
  if ((homing_phase_ == HomingPhase::kStopping || homing_phase_ == HomingPhase::kAborting) &&
      homing_velocity_ == 0.0) {
    homing_phase_ = HomingPhase::kIdle;
  }
}

void SimulatedDrive::apply_velocity_cap() noexcept {
  const double cpm = p_.units.counts_per_metre();
  double cap = p_.servo.max_velocity;
  cap = std::min(cap, objects_.max_profile_velocity / cpm);
  cap = std::min(cap, objects_.max_motor_speed * p_.units.lead / 60.0);
  servo_.set_max_velocity(cap);
}

double SimulatedDrive::period_s() const noexcept {
  // 0x60C2:2 only ever holds -6..-1 (writes outside are aborted): a table, not pow(), which a drive
  // ticking at every SYNC would pay for each time.
  static constexpr double kTenToThe[] = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
  return ip_value_ * kTenToThe[ip_exponent_ + 6];
}

std::int32_t SimulatedDrive::actual_counts() const noexcept {
  return counts_of(servo_.state().position);
}

std::uint16_t SimulatedDrive::statusword() const noexcept {
  namespace sw = cia402::statusword;
  std::uint16_t w = cia402::statusword_bits(state_);
  if (state_ == State::kReadyToSwitchOn || power_on_state(state_)) w |= sw::kVoltageEnabled;
  w |= sw::kRemote;
  if (following_error_) w |= sw::kFollowingError;
  if (internal_limit_) w |= kInternalLimit;
  if (mode_ == cia402::kModeHoming) {
    const bool searching = homing_searching();
    // Target reached: the homing profile is done and the cylinder is at rest on it.
    if (state_ == State::kOperationEnabled && !searching && homing_velocity_ == 0.0 &&
        std::abs(servo_.state().velocity) < kStoppedVelocity) {
      w |= sw::kTargetReached;
    }
    if (homed_ && !searching) w |= sw::kHomingAttained;
    if (homing_error_) w |= sw::kHomingError;
    return w;
  }
  if (state_ == State::kOperationEnabled &&
      std::abs(command_ - servo_.state().position) < 1.0 / p_.units.counts_per_metre()) {
    w |= sw::kTargetReached;
  }
  return w;
}

void SimulatedDrive::reset_communication() noexcept {
  heartbeat_ms_ = 0;
  consumer_ = 0;
  consumer_armed_ = false;
  consumer_lost_ = false;
  sync_cob_ = cob::kSync;
  cycle_period_us_ = 0;
  for (std::uint32_t k = 0; k < 4; ++k) {
    rpdo_comm_[k] = PdoComm{canopen::kPdoInvalid | (cob::kRpdo1 + 0x100u * k + p_.node), 255};
    tpdo_comm_[k] = PdoComm{canopen::kPdoInvalid | (cob::kTpdo1 + 0x100u * k + p_.node), 255};
  }
  // Predefined connection set: PDO 1 valid with a default mapping (event-driven), the rest off.
  rpdo_comm_[0].cob_id = cob::kRpdo1 + p_.node;
  tpdo_comm_[0].cob_id = cob::kTpdo1 + p_.node;
  rpdo_map_ = PdoMap{1, {canopen::kMapControlword, 0, 0, 0}};
  tpdo_map_ = PdoMap{1, {canopen::kMapStatusword, 0, 0, 0}};
  sync_count_ = 0;
  rpdo_pending_ = false;
  objects_.error_behaviour = DriveObjectValues{}.error_behaviour;  // 0x1029 is a communication object
  transfer_.mode = SdoTransfer::Mode::kIdle;
}

void SimulatedDrive::reset_application() noexcept {
  state_ = State::kSwitchOnDisabled;  // not ready -> switch on disabled happens during the reset
  controlword_ = 0;
  mode_ = 0;
  ip_value_ = 1;
  ip_exponent_ = -3;
  error_register_ = 0;
  following_error_ = false;
  following_error_time_ = 0.0;
  internal_limit_ = false;
  ramp_deceleration_ = 0.0;
  pending_fault_ = 0;
  objects_ = factory_objects();
  apply_velocity_cap();
  lose_reference();  // the firmware restarts its position counter
  command_ = servo_.state().position;
  target_counts_ = actual_counts();
  setpoint_velocity_ = extrapolated_ = extrapolated_distance_ = 0.0;
  following_setpoints_ = false;
  servo_.reset(servo_.state().position);
}

void SimulatedDrive::boot(can::CanBus& bus, TimePoint now) noexcept {
  nmt_ = NmtState::kBootUp;
  send(bus, canopen::encode_heartbeat(p_.node, NmtState::kBootUp));
  nmt_ = NmtState::kPreOperational;
  next_heartbeat_ = now;
  last_motion_ = now;
}

void SimulatedDrive::power_on(can::CanBus& bus, TimePoint now) noexcept {
  powered_ = true;
  loss_ = HeartbeatLoss{};
  reset_communication();
  reset_application();
  boot(bus, now);
}

void SimulatedDrive::power_off() noexcept {
  power_stage_off();  // the brake engages: the cylinder stands where it is
  powered_ = false;
  state_ = State::kNotReadyToSwitchOn;
  nmt_ = NmtState::kBootUp;
  consumer_armed_ = false;
}

void SimulatedDrive::power_stage_off() noexcept {
  servo_.reset(servo_.state().position);
  ramp_deceleration_ = 0.0;
  command_ = servo_.state().position;
}

void SimulatedDrive::start_ramp(std::uint32_t deceleration) noexcept {
  const double d = deceleration / p_.units.counts_per_metre();
  ramp_deceleration_ = d > 0 ? d : 1e-6;  // 0 would never stop: creep at the smallest ramp
}

void SimulatedDrive::start_quick_stop() noexcept {
  const std::int16_t option = objects_.quick_stop_option;
  if (option == 0) {
    power_stage_off();
    state_ = State::kSwitchOnDisabled;
    return;
  }
  state_ = State::kQuickStopActive;
  start_ramp(option == 1 || option == 5 ? objects_.profile_deceleration : objects_.quick_stop_deceleration);
}

void SimulatedDrive::send(can::CanBus& bus, const can::CanFrame& frame) noexcept {
  if (faults_.silent) return;
  (void)bus.send(frame);  // a simulated drive has nobody to report a failed send to
}

void SimulatedDrive::send_emcy(can::CanBus& bus, std::uint16_t code, std::uint8_t reg) noexcept {
  error_register_ = reg;
  last_error_ = code;
  ++emcys_;
  canopen::Emcy e;
  e.node = p_.node;
  e.code = code;
  e.register_ = reg;
  send(bus, canopen::encode_emcy(e));
}

void SimulatedDrive::start_fault(can::CanBus& bus, std::uint16_t code, std::uint8_t reg) noexcept {
  if (state_ == State::kFault || state_ == State::kFaultReactionActive) return;
  send_emcy(bus, code, reg);
  // Fault reaction (0x605E) when the power stage is on, then fault.
  if (!power_on_state(state_) || objects_.fault_reaction_option == 0) {
    power_stage_off();
    state_ = State::kFault;
    return;
  }
  state_ = State::kFaultReactionActive;
  start_ramp(objects_.fault_reaction_option == 1 ? objects_.profile_deceleration
                                                 : objects_.quick_stop_deceleration);
}

void SimulatedDrive::on_heartbeat_lost(can::CanBus& bus) noexcept {
  constexpr auto reg = static_cast<std::uint8_t>(kRegGeneric | kRegCommunication);
  switch (objects_.abort_connection) {
    case 1:
      start_fault(bus, canopen::emcy_code::kHeartbeat, reg);
      break;
    case 2:
      send_emcy(bus, canopen::emcy_code::kHeartbeat, reg);
      if (power_on_state(state_) && state_ != State::kFaultReactionActive) {
        power_stage_off();
        state_ = State::kSwitchOnDisabled;
      }
      break;
    case 3:
      send_emcy(bus, canopen::emcy_code::kHeartbeat, reg);
      if (state_ == State::kOperationEnabled) {
        start_quick_stop();
      } else if (state_ == State::kSwitchedOn || state_ == State::kReadyToSwitchOn) {
        state_ = State::kSwitchOnDisabled;
      }
      break;
    default:
      send_emcy(bus, canopen::emcy_code::kHeartbeat, reg);
      break;  // 0: keeps its last command
  }
  // 0x1029:1, communication error: the NMT state the drive goes to.
  if (objects_.error_behaviour == 0 && nmt_ == NmtState::kOperational) nmt_ = NmtState::kPreOperational;
  if (objects_.error_behaviour == 2) nmt_ = NmtState::kStopped;
}

// ---------------------------------------------------------------- frames

void SimulatedDrive::on_frame(const can::CanFrame& frame, can::CanBus& bus, TimePoint now) noexcept {
  if (!powered_) return;
  if (frame.error || frame.extended || frame.rtr) return;
  if (frame.id == cob::kNmt) {
    if (const auto m = canopen::decode_nmt(frame); m && (m->node == 0 || m->node == p_.node))
      on_nmt(m->command, bus, now);
    return;
  }
  if (nmt_ == NmtState::kStopped) return;  // stopped: NMT (and our heartbeat) only
  if (frame.id == (sync_cob_ & 0x7FF) && canopen::is_sync(frame)) {
    if (nmt_ == NmtState::kOperational) on_sync(bus, now);
    return;
  }
  if (frame.id == cob::kSdoRequest + p_.node) {
    on_sdo(frame, bus);
    return;
  }
  if ((rpdo_comm_[0].cob_id & canopen::kPdoInvalid) == 0 && frame.id == (rpdo_comm_[0].cob_id & 0x7FF)) {
    if (nmt_ == NmtState::kOperational) on_rpdo(frame);
    return;
  }
  const auto consumer_node = static_cast<NodeId>((consumer_ >> 16) & 0x7F);
  if (consumer_node != 0 && (consumer_ & 0xFFFF) != 0 && frame.id == cob::kHeartbeat + consumer_node) {
    if (canopen::decode_heartbeat(frame)) {
      consumer_armed_ = true;  // monitoring starts with the first heartbeat (CiA 301)
      consumer_lost_ = false;
      consumer_seen_ = now;
      heartbeat_position_ = servo_.state().position;
      heartbeat_velocity_ = servo_.state().velocity;
    }
  }
}

void SimulatedDrive::on_nmt(NmtCommand command, can::CanBus& bus, TimePoint now) noexcept {
  switch (command) {
    case NmtCommand::kStart:
      nmt_ = NmtState::kOperational;
      break;
    case NmtCommand::kStop:
      nmt_ = NmtState::kStopped;
      break;
    case NmtCommand::kEnterPreOperational:
      nmt_ = NmtState::kPreOperational;
      break;
    case NmtCommand::kResetNode:
      reset_communication();
      reset_application();
      boot(bus, now);
      break;
    case NmtCommand::kResetCommunication:
      reset_communication();
      boot(bus, now);
      break;
  }
}

void SimulatedDrive::tick(can::CanBus& bus, TimePoint now) noexcept {
  if (!powered_) return;
  if (pending_warning_ != 0) {
    send_emcy(bus, pending_warning_, static_cast<std::uint8_t>(error_register_ | kRegCommunication));
    pending_warning_ = 0;
  }
  if (pending_fault_ != 0) {
    const std::uint16_t code = pending_fault_;
    pending_fault_ = 0;
    start_fault(bus, code, static_cast<std::uint8_t>(kRegGeneric | kRegProfile));
  }
  if (heartbeat_ms_ > 0 && nmt_ != NmtState::kBootUp && now >= next_heartbeat_) {
    if (!faults_.no_heartbeat) send(bus, canopen::encode_heartbeat(p_.node, nmt_));
    const auto period = std::chrono::milliseconds{heartbeat_ms_};
    next_heartbeat_ = (now - next_heartbeat_ > period) ? now + period : next_heartbeat_ + period;
  }
  // Without SYNC (master dead, bus lost) the drive's own control loop keeps running: holding, or
  // braking in quick stop / fault reaction.
  const auto period =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(period_s()));
  if (now - last_motion_ > 2 * period) {
    if (now - last_motion_ > std::chrono::seconds{1}) last_motion_ = now - period;  // after a long pause
    while (now - last_motion_ >= period) {
      last_motion_ += period;
      extrapolate_one_period();
      move_one_period(bus, last_motion_);
    }
  }
  const auto timeout = std::chrono::milliseconds{consumer_ & 0xFFFF};
  if (consumer_armed_ && timeout.count() > 0 && now - consumer_seen_ > timeout) {
    consumer_armed_ = false;  // one event per loss; re-armed by the next heartbeat
    consumer_lost_ = true;
    loss_ = HeartbeatLoss{};
    loss_.detected = true;
    loss_.abort_connection = objects_.abort_connection;
    loss_.consumer_timeout_ms = static_cast<std::uint16_t>(consumer_ & 0xFFFF);
    loss_.last_heartbeat = consumer_seen_;
    loss_.detected_at = now;
    loss_.position_at_heartbeat = heartbeat_position_;
    loss_.velocity_at_heartbeat = heartbeat_velocity_;
    loss_.position_at_detection = servo_.state().position;
    loss_.velocity_at_detection = servo_.state().velocity;
    on_heartbeat_lost(bus);
  }
}

void SimulatedDrive::on_rpdo(const can::CanFrame& frame) noexcept {
  std::size_t byte = 0;
  std::uint16_t cw = controlword_;
  std::int32_t target = target_counts_;
  for (std::size_t i = 0; i < rpdo_map_.count; ++i) {
    const std::uint32_t e = rpdo_map_.entries[i];
    const std::size_t bytes = (e & 0xFF) / 8;
    if (byte + bytes > frame.dlc) return;  // too short for the mapping: ignored
    std::uint32_t v = 0;
    for (std::size_t b = 0; b < bytes; ++b) v |= static_cast<std::uint32_t>(frame.data[byte + b]) << (8 * b);
    byte += bytes;
    if ((e >> 16) == obj::kControlword) cw = static_cast<std::uint16_t>(v);
    if ((e >> 16) == obj::kTargetPosition) target = static_cast<std::int32_t>(v);
  }
  rpdo_controlword_ = cw;
  rpdo_target_ = target;
  rpdo_pending_ = true;  // acts at the next SYNC (this simulation moves only on SYNC, whatever the type)
}

void SimulatedDrive::on_sync(can::CanBus& bus, TimePoint now) noexcept {
  ++syncs_;
  ++sync_count_;
  // 1. Sample and send the TPDO (synchronous types 1..240: every `type`-th SYNC).
  const PdoComm& tc = tpdo_comm_[0];
  if ((tc.cob_id & canopen::kPdoInvalid) == 0 && tc.type >= 1 && tc.type <= 240 &&
      sync_count_ % tc.type == 0) {
    can::CanFrame f;
    f.id = tc.cob_id & 0x7FF;
    std::size_t byte = 0;
    for (std::size_t i = 0; i < tpdo_map_.count; ++i) {
      const std::uint32_t e = tpdo_map_.entries[i];
      std::uint32_t v = 0;
      std::uint8_t size = 0;
      sdo_read(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>((e >> 8) & 0xFF), v, size);
      for (std::size_t b = 0; b < (e & 0xFF) / 8; ++b)
        f.data[byte++] = static_cast<std::uint8_t>(v >> (8 * b));
    }
    f.dlc = static_cast<std::uint8_t>(byte);
    send(bus, f);
  }
  // 2. Apply the RPDO received before this SYNC.
  const std::int32_t previous_target = target_counts_;
  if (rpdo_pending_) {
    rpdo_pending_ = false;
    target_counts_ = rpdo_target_;
    apply_controlword(rpdo_controlword_, bus);
  } else {
    apply_controlword(controlword_, bus);
  }
  // The set-point speed [m/s] that 0x2003 extrapolates when set-points stop: that of the last two
  // (while following; a target taken up at the enable is no speed).
  const bool following = state_ == State::kOperationEnabled && mode_ == cia402::kModeCsp;
  setpoint_velocity_ = following && following_setpoints_
                           ? (static_cast<double>(target_counts_) - static_cast<double>(previous_target)) /
                                 (p_.units.counts_per_metre() * period_s())
                           : 0.0;
  following_setpoints_ = following;
  extrapolated_ = 0.0;
  extrapolated_distance_ = 0.0;
  // 3. Move for one interpolation period.
  move_one_period(bus, now);
  last_motion_ = now;
}

void SimulatedDrive::note_motion(TimePoint at) noexcept {
  // Standstill by velocity alone: a stopping ramp started at rest is no motion.
  if (std::abs(servo_.state().velocity) >= kStoppedVelocity) {
    still_ = false;
    return;
  }
  if (!still_) {
    still_ = true;
    still_since_ = at;
  }
  if (loss_.detected && !loss_.at_rest && ramp_deceleration_ == 0.0) {  // the reaction has run its course
    loss_.at_rest = true;
    loss_.rest_at = still_since_;
    loss_.rest_position = servo_.state().position;
    loss_.rest_state = state_;
  }
}

void SimulatedDrive::extrapolate_one_period() noexcept {
  const double dt = period_s();
  extrapolated_ += dt;
  if (extrapolated_ * 1e3 <= objects_.setpoint_extrapolation_ms + 1e-9) {
    extrapolated_distance_ += setpoint_velocity_ * dt;
  }
}

void SimulatedDrive::move_one_period(can::CanBus& bus, TimePoint at) noexcept {
  struct AfterMotion {  // every return path below records the step
    SimulatedDrive& d;
    TimePoint at;
    ~AfterMotion() { d.note_motion(at); }
  } after{*this, at};
  const double dt = period_s();
  const double position = servo_.state().position;
  const bool following = state_ == State::kOperationEnabled && mode_ == cia402::kModeCsp;
  const bool homing = state_ == State::kOperationEnabled && mode_ == cia402::kModeHoming;
  if (!homing && homing_phase_ != HomingPhase::kIdle) {  // left operation enabled: homing interrupted
    homing_phase_ = HomingPhase::kIdle;
    homing_velocity_ = 0.0;
  }
  if (ramp_deceleration_ > 0) {
    // The drive's own stopping ramp: constant deceleration to rest.
    const double v = servo_.state().velocity;
    const double dv = ramp_deceleration_ * dt;
    const double v_next = std::abs(v) <= dv ? 0.0 : v - std::copysign(dv, v);
    servo_.set_state(position + 0.5 * (v + v_next) * dt, v_next);
    command_ = servo_.state().position;
    if (v_next == 0.0) {
      ramp_deceleration_ = 0.0;
      hold_ = servo_.state().position;
      if (state_ == State::kFaultReactionActive) {
        power_stage_off();
        state_ = State::kFault;
      } else if (state_ == State::kQuickStopActive &&
                 (objects_.quick_stop_option == 1 || objects_.quick_stop_option == 2)) {
        power_stage_off();
        state_ = State::kSwitchOnDisabled;
      }
    }
    return;
  }
  if (following) {
    // Software position limits (0x607D): the demand is clamped into them (once the position has a
    // reference: counts of an incremental encoder that was never homed say nothing about the stroke).
    const double demand = length_of(target_counts_) + extrapolated_distance_;
    command_ = demand;
    if (homed_) {
      command_ = std::clamp(demand, length_of(objects_.position_min), length_of(objects_.position_max));
    }
    internal_limit_ = command_ != demand;
  } else if (homing) {
    homing_profile(dt);
  } else if (state_ == State::kQuickStopActive) {
    command_ = hold_;  // 0x605A 5 / 6: stopped, holding under control
  } else {
    command_ = position;
  }
  if (power_on_state(state_)) {
    servo_.update(command_, dt);
  } else {
    servo_.reset(position);  // power stage off: brake engaged, the cylinder stands
  }
  if (homing) homing_detect(position);
  if (state_ == State::kFaultReactionActive) {  // a reaction without a ramp running: at rest
    power_stage_off();
    state_ = State::kFault;
  }
  // Following error (0x6065 window, 0x6066 time-out).
  if (following && objects_.following_error_window != 0xFFFFFFFFu) {
    const double window = objects_.following_error_window / p_.units.counts_per_metre();
    if (std::abs(command_ - servo_.state().position) > window) {
      following_error_time_ += dt;
      if (following_error_time_ * 1e3 >= objects_.following_error_timeout - 1e-9) {
        following_error_ = true;
        start_fault(bus, canopen::emcy_code::kFollowingError,
                    static_cast<std::uint8_t>(kRegGeneric | kRegProfile));
      }
    } else {
      following_error_time_ = 0.0;
    }
  }
}

void SimulatedDrive::apply_controlword(std::uint16_t cw, can::CanBus& bus) noexcept {
  using cia402::Command;
  const bool reset_edge = (cw & 0x80) != 0 && (controlword_ & 0x80) == 0;
  const bool homing_edge = (cw & cia402::controlword::kHomingStart) != 0 &&
                           (controlword_ & cia402::controlword::kHomingStart) == 0;
  controlword_ = cw;
  if (state_ == State::kFault) {
    if (reset_edge && !consumer_lost_) {
      state_ = State::kSwitchOnDisabled;
      following_error_ = false;
      following_error_time_ = 0.0;
      error_register_ = 0;
      send_emcy(bus, canopen::emcy_code::kNoError, 0);
    }
    return;
  }
  if (state_ == State::kFaultReactionActive || state_ == State::kNotReadyToSwitchOn) return;
  const Command c = cia402::decode_controlword(cw);
  const State before = state_;
  switch (state_) {
    case State::kSwitchOnDisabled:
      if (c == Command::kShutdown) state_ = State::kReadyToSwitchOn;
      break;
    case State::kReadyToSwitchOn:
      if (c == Command::kSwitchOn) state_ = State::kSwitchedOn;
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) state_ = State::kSwitchOnDisabled;
      break;
    case State::kSwitchedOn:
      if (c == Command::kEnableOperation && !faults_.fail_to_enable) state_ = State::kOperationEnabled;
      if (c == Command::kShutdown) state_ = State::kReadyToSwitchOn;
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) state_ = State::kSwitchOnDisabled;
      break;
    case State::kOperationEnabled:
      if (c == Command::kSwitchOn) state_ = State::kSwitchedOn;
      if (c == Command::kShutdown) state_ = State::kReadyToSwitchOn;
      if (c == Command::kDisableVoltage) state_ = State::kSwitchOnDisabled;
      if (c == Command::kQuickStop) start_quick_stop();
      break;
    case State::kQuickStopActive:
      if (c == Command::kDisableVoltage) state_ = State::kSwitchOnDisabled;
      if (c == Command::kEnableOperation && ramp_deceleration_ == 0.0 &&
          std::abs(servo_.state().velocity) < kStoppedVelocity) {
        state_ = State::kOperationEnabled;  // transition 16, once stopped
      }
      break;
    default:
      break;
  }
  if (!power_on_state(state_) && power_on_state(before)) power_stage_off();
  if (state_ == State::kOperationEnabled && before != State::kOperationEnabled) {
    // Entering operation: hold where the cylinder is until a new target arrives.
    target_counts_ = actual_counts();
    command_ = servo_.state().position;
  }
  if (state_ == State::kOperationEnabled && mode_ == cia402::kModeHoming) {
    if (homing_edge) {
      start_homing();
    } else if ((cw & cia402::controlword::kHomingStart) == 0 && homing_searching()) {
      homing_phase_ = HomingPhase::kAborting;  // bit 4 cleared: halt, homing interrupted
    }
  }
}

// ---------------------------------------------------------------- SDO server

void SimulatedDrive::on_sdo(const can::CanFrame& frame, can::CanBus& bus) noexcept {
  if (nmt_ != NmtState::kPreOperational && nmt_ != NmtState::kOperational) return;
  const auto m = canopen::decode_sdo(frame, false);
  if (!m) return;
  using Kind = canopen::SdoKind;
  if (m->kind == Kind::kAbort) {  // the client gave up: nothing is in progress
    transfer_.mode = SdoTransfer::Mode::kIdle;
    return;
  }
  if (m->kind == Kind::kDownloadSegment || m->kind == Kind::kUploadSegmentRequest) {
    on_sdo_segment(*m, bus);
    return;
  }
  transfer_.mode = SdoTransfer::Mode::kIdle;  // a new initiate ends whatever was in progress
  std::uint32_t code = 0;
  if (faults_.abort_index != 0 && m->index == faults_.abort_index) {
    code = faults_.abort_code;
  } else if (m->kind == Kind::kUploadRequest) {
    std::size_t size = transfer_.data.size();
    code = read_bytes(m->index, m->sub, transfer_.data.data(), size);
    if (code == 0 && size >= 1 && size <= 4) {
      std::uint32_t value = 0;
      for (std::size_t i = 0; i < size; ++i)
        value |= static_cast<std::uint32_t>(transfer_.data[i]) << (8 * i);
      send(bus, canopen::encode_sdo_upload_response(p_.node, m->index, m->sub, value,
                                                    static_cast<std::uint8_t>(size)));
      return;
    }
    if (code == 0) {  // longer (or empty): segmented, the object's bytes taken now
      transfer_ = SdoTransfer{SdoTransfer::Mode::kUpload,       m->index, m->sub,        false, true,
                              static_cast<std::uint32_t>(size), 0,        transfer_.data};
      send(bus, canopen::encode_sdo_upload_initiate_response(p_.node, m->index, m->sub,
                                                             static_cast<std::uint32_t>(size)));
      return;
    }
  } else if (m->kind == Kind::kDownloadRequest) {
    std::uint8_t bytes[4];
    for (std::size_t i = 0; i < 4; ++i) bytes[i] = static_cast<std::uint8_t>(m->value >> (8 * i));
    code = write_bytes(m->index, m->sub, bytes, m->size, m->size_indicated);
    if (code == 0) {
      send(bus, canopen::encode_sdo_download_response(p_.node, m->index, m->sub));
      return;
    }
  } else if (m->kind == Kind::kDownloadInitiate) {
    std::size_t size = transfer_.data.size();
    code = read_bytes(m->index, m->sub, transfer_.data.data(), size);  // the object exists?
    if (code == 0 && m->size_indicated && m->value > transfer_.data.size())
      code = abort(SdoAbort::kLengthTooHigh);
    if (code == 0) {
      transfer_ = SdoTransfer{
          SdoTransfer::Mode::kDownload, m->index, m->sub, false, m->size_indicated, m->value, 0, {}};
      send(bus, canopen::encode_sdo_download_response(p_.node, m->index, m->sub));
      return;
    }
  } else {
    code = abort(SdoAbort::kBadCommand);  // block transfers are not offered
  }
  send(bus, canopen::encode_sdo_abort(p_.node, m->index, m->sub, code, false));
}

void SimulatedDrive::on_sdo_segment(const canopen::SdoMessage& m, can::CanBus& bus) noexcept {
  SdoTransfer& t = transfer_;
  const bool download = m.kind == canopen::SdoKind::kDownloadSegment;
  const auto fail = [&](SdoAbort a) {
    send(bus, canopen::encode_sdo_abort(p_.node, t.index, t.sub, abort(a), false));
    t.mode = SdoTransfer::Mode::kIdle;
  };
  if (t.mode != (download ? SdoTransfer::Mode::kDownload : SdoTransfer::Mode::kUpload)) {
    fail(SdoAbort::kBadCommand);  // a segment with no transfer of that kind in progress
    return;
  }
  if (m.toggle != t.toggle) {
    fail(SdoAbort::kToggleBit);
    return;
  }
  if (download) {
    if (t.at + m.size > t.data.size()) {
      fail(SdoAbort::kLengthTooHigh);
      return;
    }
    std::copy(m.segment.begin(), m.segment.begin() + m.size,
              t.data.begin() + static_cast<std::ptrdiff_t>(t.at));
    t.at += m.size;
    if (m.last) {
      if (t.size_indicated && t.at != t.size) {
        fail(t.at < t.size ? SdoAbort::kLengthTooLow : SdoAbort::kLengthTooHigh);
        return;
      }
      const std::uint32_t code = write_bytes(t.index, t.sub, t.data.data(), t.at, true);
      if (code != 0) {
        send(bus, canopen::encode_sdo_abort(p_.node, t.index, t.sub, code, false));
        t.mode = SdoTransfer::Mode::kIdle;
        return;
      }
      t.mode = SdoTransfer::Mode::kIdle;
    }
    send(bus, canopen::encode_sdo_download_segment_response(p_.node, m.toggle));
  } else {
    const std::size_t n = std::min(canopen::kSdoSegmentBytes, t.size - t.at);
    const bool last = t.at + n == t.size;
    send(bus, canopen::encode_sdo_upload_segment(p_.node, t.toggle, t.data.data() + t.at, n, last));
    t.at += n;
    if (last) t.mode = SdoTransfer::Mode::kIdle;
  }
  t.toggle = !t.toggle;
}

std::uint32_t SimulatedDrive::read_bytes(std::uint16_t index, std::uint8_t sub, std::uint8_t* out,
                                         std::size_t& size) const noexcept {
  const auto text = [&](const char* chars, std::size_t n) {
    if (sub != 0) return abort(SdoAbort::kNoSubIndex);
    n = std::min(n, size);
    std::memcpy(out, chars, n);
    size = n;
    return 0u;
  };
  switch (index) {
    case canopen::object::kDeviceName:
      return text(kDeviceName, std::strlen(kDeviceName));
    case canopen::object::kHardwareVersion:
      return text(kHardwareVersion, std::strlen(kHardwareVersion));
    case canopen::object::kSoftwareVersion:
      return text(kSoftwareVersion, std::strlen(kSoftwareVersion));
    case kLabel:
      return text(objects_.label.data(), objects_.label_size);
    default:
      break;
  }
  std::uint32_t value = 0;
  std::uint8_t n = 0;
  if (const std::uint32_t code = sdo_read(index, sub, value, n); code != 0) return code;
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
  size = n;
  return 0;
}

std::uint32_t SimulatedDrive::write_bytes(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data,
                                          std::size_t size, bool size_known) noexcept {
  switch (index) {
    case canopen::object::kDeviceName:
    case canopen::object::kHardwareVersion:
    case canopen::object::kSoftwareVersion:
      return sub == 0 ? abort(SdoAbort::kReadOnly) : abort(SdoAbort::kNoSubIndex);
    case kLabel:
      if (sub != 0) return abort(SdoAbort::kNoSubIndex);
      if (size > objects_.label.size()) return abort(SdoAbort::kLengthTooHigh);
      if (faults_.ignore_write_index == kLabel) return 0;
      std::memcpy(objects_.label.data(), data, size);
      objects_.label_size = static_cast<std::uint8_t>(size);
      return 0;
    default:
      break;
  }
  if (size < 1 || size > 4) {
    std::uint32_t v = 0;
    std::uint8_t n = 0;
    const std::uint32_t code = sdo_read(index, sub, v, n);
    return code != 0 ? code : abort(size == 0 ? SdoAbort::kLengthTooLow : SdoAbort::kLengthTooHigh);
  }
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < size; ++i) value |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  return sdo_write(index, sub, value, static_cast<std::uint8_t>(size), size_known);
}

std::uint32_t SimulatedDrive::sdo_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                                       std::uint8_t& size) const noexcept {
  const auto one = [&](std::uint32_t v, std::uint8_t s) {
    if (sub != 0) return abort(SdoAbort::kNoSubIndex);
    value = v;
    size = s;
    return 0u;
  };
  switch (index) {
    case obj::kDeviceType:
      return one(faults_.device_type != 0 ? faults_.device_type : p_.device_type, 4);
    case obj::kErrorRegister:
      return one(error_register_, 1);
    case obj::kSyncCobId:
      return one(sync_cob_, 4);
    case obj::kCyclePeriod:
      return one(cycle_period_us_, 4);
    case obj::kProducerHeartbeat:
      return one(heartbeat_ms_, 2);
    case obj::kConsumerHeartbeat:
      if (sub == 0) {
        value = 1;
        size = 1;
        return 0;
      }
      if (sub == 1) {
        value = consumer_;
        size = 4;
        return 0;
      }
      return abort(SdoAbort::kNoSubIndex);
    case obj::kControlword:
      return one(controlword_, 2);
    case obj::kStatusword:
      return one(statusword(), 2);
    case obj::kErrorCode:
      return one(last_error_, 2);
    case obj::kModeOfOperation:
      return one(static_cast<std::uint8_t>(mode_), 1);
    case obj::kModeDisplay:
      return one(static_cast<std::uint8_t>(mode_), 1);
    case obj::kActualPosition:
      return one(static_cast<std::uint32_t>(actual_counts()), 4);
    case obj::kActualVelocity:
      return one(static_cast<std::uint32_t>(static_cast<std::int32_t>(
                     std::lround(servo_.state().velocity * p_.units.counts_per_metre()))),
                 4);
    case obj::kTargetPosition:
      return one(static_cast<std::uint32_t>(target_counts_), 4);
    case obj::kInterpolationPeriod:
      if (sub == 0) {
        value = 2;
        size = 1;
        return 0;
      }
      if (sub == 1) {
        value = ip_value_;
        size = 1;
        return 0;
      }
      if (sub == 2) {
        value = static_cast<std::uint8_t>(ip_exponent_);
        size = 1;
        return 0;
      }
      return abort(SdoAbort::kNoSubIndex);
    case canopen::object::kIdentity:
      if (sub == 0) {
        value = 4;
        size = 1;
        return 0;
      }
      if (sub <= 4) {
        value = p_.identity[sub - 1u];
        size = 4;
        return 0;
      }
      return abort(SdoAbort::kNoSubIndex);
    case canopen::object::kErrorBehaviour:
      if (sub == 0) {
        value = 1;
        size = 1;
        return 0;
      }
      if (sub == 1) {
        value = objects_.error_behaviour;
        size = 1;
        return 0;
      }
      return abort(SdoAbort::kNoSubIndex);
    case canopen::object::kAbortConnection:
      return one(static_cast<std::uint16_t>(objects_.abort_connection), 2);
    case canopen::object::kQuickStopOption:
      return one(static_cast<std::uint16_t>(objects_.quick_stop_option), 2);
    case canopen::object::kFaultReactionOption:
      return one(static_cast<std::uint16_t>(objects_.fault_reaction_option), 2);
    case canopen::object::kProfileDeceleration:
      return one(objects_.profile_deceleration, 4);
    case canopen::object::kQuickStopDeceleration:
      return one(objects_.quick_stop_deceleration, 4);
    case canopen::object::kFollowingErrorWindow:
      return one(objects_.following_error_window, 4);
    case canopen::object::kFollowingErrorTimeout:
      return one(objects_.following_error_timeout, 2);
    case canopen::object::kSoftwarePositionLimit:
      if (sub == 0) {
        value = 2;
        size = 1;
        return 0;
      }
      if (sub == 1) {
        value = static_cast<std::uint32_t>(objects_.position_min);
        size = 4;
        return 0;
      }
      if (sub == 2) {
        value = static_cast<std::uint32_t>(objects_.position_max);
        size = 4;
        return 0;
      }
      return abort(SdoAbort::kNoSubIndex);
    case canopen::object::kMaxProfileVelocity:
      return one(objects_.max_profile_velocity, 4);
    case canopen::object::kMaxMotorSpeed:
      return one(objects_.max_motor_speed, 4);
    case canopen::object::kHomingMethod:
      return one(static_cast<std::uint8_t>(objects_.homing_method), 1);
    case canopen::object::kHomingSpeeds:
      if (sub > 2) return abort(SdoAbort::kNoSubIndex);
      value = sub == 0 ? 2u : sub == 1 ? objects_.homing_switch_speed : objects_.homing_zero_speed;
      size = sub == 0 ? 1 : 4;
      return 0;
    case canopen::object::kHomingAcceleration:
      return one(objects_.homing_acceleration, 4);
    case canopen::object::kHomeOffset:
      return one(static_cast<std::uint32_t>(objects_.home_offset), 4);
    case kSetpointExtrapolation:
      return one(objects_.setpoint_extrapolation_ms, 2);
    case kVendorParameters: {
      static constexpr std::uint8_t kSizes[] = {1, 2, 4, 4};  // i8, u16, i32, u32
      if (sub == 0) {
        value = 4;
        size = 1;
        return 0;
      }
      if (sub > 4) return abort(SdoAbort::kNoSubIndex);
      size = kSizes[sub - 1];
      value = static_cast<std::uint32_t>(objects_.vendor[sub - 1u]);
      if (size < 4) value &= (1u << (8 * size)) - 1u;
      return 0;
    }
    default:
      break;
  }
  const auto comm = [&](const PdoComm& c) {
    if (sub == 0) {
      value = 2;
      size = 1;
      return 0u;
    }
    if (sub == 1) {
      value = c.cob_id;
      size = 4;
      return 0u;
    }
    if (sub == 2) {
      value = c.type;
      size = 1;
      return 0u;
    }
    return abort(SdoAbort::kNoSubIndex);
  };
  const auto map = [&](const PdoMap& m) {
    if (sub == 0) {
      value = m.count;
      size = 1;
      return 0u;
    }
    if (sub <= 4) {
      value = m.entries[sub - 1u];
      size = 4;
      return 0u;
    }
    return abort(SdoAbort::kNoSubIndex);
  };
  if (index >= obj::kRpdoCommunication && index < obj::kRpdoCommunication + 4)
    return comm(rpdo_comm_[index - obj::kRpdoCommunication]);
  if (index >= obj::kTpdoCommunication && index < obj::kTpdoCommunication + 4)
    return comm(tpdo_comm_[index - obj::kTpdoCommunication]);
  if (index == obj::kRpdoMapping) return map(rpdo_map_);
  if (index == obj::kTpdoMapping) return map(tpdo_map_);
  return abort(SdoAbort::kNoObject);
}

std::uint32_t SimulatedDrive::write_pdo_comm(PdoComm& comm, std::uint32_t default_cob, bool implemented,
                                             std::uint8_t sub, std::uint32_t value) noexcept {
  if (sub == 0) return abort(SdoAbort::kReadOnly);
  if (sub == 1) {
    const bool valid = (value & canopen::kPdoInvalid) == 0;
    if (valid && !implemented) return abort(SdoAbort::kBadValue);  // only PDO 1 carries data here
    if (valid && (value & 0x7FF) != default_cob) return abort(SdoAbort::kBadValue);
    if (valid && (comm.cob_id & canopen::kPdoInvalid) == 0 && value != comm.cob_id) {
      return abort(SdoAbort::kBadValue);  // CiA 301: a valid COB-ID is changed only via invalid
    }
    comm.cob_id = value;
    return 0;
  }
  if (sub == 2) {
    if (value > 240 && value < 254) return abort(SdoAbort::kBadValue);
    comm.type = static_cast<std::uint8_t>(value);
    return 0;
  }
  return abort(SdoAbort::kNoSubIndex);
}

std::uint32_t SimulatedDrive::write_pdo_map(PdoMap& map, const PdoComm& comm, bool receive, std::uint8_t sub,
                                            std::uint32_t value) noexcept {
  if (sub > 4) return abort(SdoAbort::kNoSubIndex);
  if ((comm.cob_id & canopen::kPdoInvalid) == 0) return abort(SdoAbort::kWrongState);  // invalidate first
  if (sub == 0) {
    if (value > 4) return abort(SdoAbort::kBadValue);
    std::uint32_t bits = 0;
    for (std::size_t i = 0; i < value; ++i) bits += map.entries[i] & 0xFF;
    if (bits > 64) return abort(SdoAbort::kPdoTooLong);
    map.count = static_cast<std::uint8_t>(value);
    return 0;
  }
  if (map.count != 0) return abort(SdoAbort::kWrongState);  // CiA 301: sub 0 = 0 before changing entries
  const auto idx = static_cast<std::uint16_t>(value >> 16);
  const auto s = static_cast<std::uint8_t>((value >> 8) & 0xFF);
  const auto bits = static_cast<std::uint8_t>(value & 0xFF);
  bool mappable = false;
  if (receive) {
    mappable = (idx == obj::kControlword && s == 0 && bits == 16) ||
               (idx == obj::kTargetPosition && s == 0 && bits == 32);
  } else {
    mappable = (idx == obj::kStatusword && s == 0 && bits == 16) ||
               (idx == obj::kActualPosition && s == 0 && bits == 32) ||
               (idx == obj::kActualVelocity && s == 0 && bits == 32) ||
               (idx == obj::kModeDisplay && s == 0 && bits == 8);
  }
  if (!mappable) return abort(SdoAbort::kNotMappable);
  map.entries[sub - 1u] = value;
  return 0;
}

std::uint32_t SimulatedDrive::sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                        std::uint8_t size, bool size_known) noexcept {
  // Size of the object addressed (0: no such object / sub-index); read-only objects answer first.
  std::uint32_t current = 0;
  std::uint8_t object_size = 0;
  if (const std::uint32_t code = sdo_read(index, sub, current, object_size); code != 0) return code;
  if (size_known && size != object_size) return abort(SdoAbort::kLengthMismatch);
  const bool comm_object = (index >= obj::kRpdoCommunication && index < obj::kRpdoCommunication + 4) ||
                           (index >= obj::kTpdoCommunication && index < obj::kTpdoCommunication + 4) ||
                           index == obj::kRpdoMapping || index == obj::kTpdoMapping;
  if (comm_object && nmt_ == NmtState::kOperational) return abort(SdoAbort::kWrongState);
  if (faults_.ignore_write_index == index && index != obj::kControlword) return 0;  // confirmed, not stored
  switch (index) {
    case obj::kDeviceType:
    case obj::kErrorRegister:
    case obj::kStatusword:
    case obj::kErrorCode:
    case obj::kModeDisplay:
    case obj::kActualPosition:
    case obj::kActualVelocity:
      return abort(SdoAbort::kReadOnly);
    case obj::kSyncCobId:
      if ((value & 0x7FF) != cob::kSync) return abort(SdoAbort::kBadValue);
      sync_cob_ = value;
      return 0;
    case obj::kCyclePeriod:
      cycle_period_us_ = value;
      return 0;
    case obj::kProducerHeartbeat:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      return 0;
    case obj::kConsumerHeartbeat:
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      if (((value >> 16) & 0xFF) == p_.node) return abort(SdoAbort::kBadValue);  // cannot watch itself
      consumer_ = value;
      consumer_armed_ = false;
      consumer_lost_ = false;
      return 0;
    case obj::kControlword: {
      // Needs a bus for the EMCY of a fault reset; SDO control is rare: apply at the next SYNC.
      rpdo_controlword_ = static_cast<std::uint16_t>(value);
      rpdo_target_ = target_counts_;
      rpdo_pending_ = true;
      return 0;
    }
    case obj::kModeOfOperation: {
      const auto mode = static_cast<std::int8_t>(value & 0xFF);
      if (mode != 0 && mode != cia402::kModeCsp && mode != cia402::kModeHoming)
        return abort(SdoAbort::kBadValue);
      if (state_ == State::kOperationEnabled && mode != mode_) return abort(SdoAbort::kWrongState);
      mode_ = mode;
      return 0;
    }
    case obj::kTargetPosition:
      target_counts_ = static_cast<std::int32_t>(value);
      return 0;
    case canopen::object::kIdentity:
      return abort(SdoAbort::kReadOnly);
    case canopen::object::kErrorBehaviour:
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      if (value > 2) return abort(SdoAbort::kBadValue);
      objects_.error_behaviour = static_cast<std::uint8_t>(value);
      return 0;
    default:
      break;
  }
  const auto i16 = static_cast<std::int16_t>(value & 0xFFFF);
  switch (index) {
    case canopen::object::kAbortConnection:
      if (i16 < 0 || i16 > 3) return abort(SdoAbort::kBadValue);
      objects_.abort_connection = i16;
      return 0;
    case canopen::object::kQuickStopOption:
      if (i16 != 0 && i16 != 1 && i16 != 2 && i16 != 5 && i16 != 6) return abort(SdoAbort::kBadValue);
      objects_.quick_stop_option = i16;
      return 0;
    case canopen::object::kFaultReactionOption:
      if (i16 < 0 || i16 > 2) return abort(SdoAbort::kBadValue);
      objects_.fault_reaction_option = i16;
      return 0;
    case canopen::object::kProfileDeceleration:
    case canopen::object::kQuickStopDeceleration:
      if (value == 0) return abort(SdoAbort::kValueTooLow);
      (index == canopen::object::kProfileDeceleration ? objects_.profile_deceleration
                                                      : objects_.quick_stop_deceleration) = value;
      return 0;
    case canopen::object::kFollowingErrorWindow:
      objects_.following_error_window = value;
      return 0;
    case canopen::object::kFollowingErrorTimeout:
      objects_.following_error_timeout = static_cast<std::uint16_t>(value);
      return 0;
    case canopen::object::kSoftwarePositionLimit: {
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      const auto v = static_cast<std::int32_t>(value);
      if (sub == 1) {
        if (v > objects_.position_max) return abort(SdoAbort::kMaxBelowMin);
        objects_.position_min = v;
      } else {
        if (v < objects_.position_min) return abort(SdoAbort::kMaxBelowMin);
        objects_.position_max = v;
      }
      return 0;
    }
    case canopen::object::kHomingMethod: {
      const auto method = static_cast<std::int8_t>(value & 0xFF);
      if (method != 0 && !canopen::supported_homing_method(method)) return abort(SdoAbort::kBadValue);
      if (homing_searching()) return abort(SdoAbort::kWrongState);
      objects_.homing_method = method;
      return 0;
    }
    case canopen::object::kHomingSpeeds:
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      if (value == 0) return abort(SdoAbort::kValueTooLow);
      (sub == 1 ? objects_.homing_switch_speed : objects_.homing_zero_speed) = value;
      return 0;
    case canopen::object::kHomingAcceleration:
      if (value == 0) return abort(SdoAbort::kValueTooLow);
      objects_.homing_acceleration = value;
      return 0;
    case canopen::object::kHomeOffset:
      objects_.home_offset = static_cast<std::int32_t>(value);
      return 0;
    case canopen::object::kMaxProfileVelocity:
    case canopen::object::kMaxMotorSpeed:
      (index == canopen::object::kMaxProfileVelocity ? objects_.max_profile_velocity
                                                     : objects_.max_motor_speed) = value;
      apply_velocity_cap();
      return 0;
    case kSetpointExtrapolation:
      objects_.setpoint_extrapolation_ms = static_cast<std::uint16_t>(value);
      return 0;
    case kVendorParameters:
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      switch (sub) {
        case 1:
          objects_.vendor[0] = static_cast<std::int8_t>(value & 0xFF);
          break;
        case 2:
          objects_.vendor[1] = static_cast<std::uint16_t>(value & 0xFFFF);
          break;
        case 3:
          objects_.vendor[2] = static_cast<std::int32_t>(value);
          break;
        default:
          objects_.vendor[3] = value;
          break;
      }
      return 0;
    case obj::kInterpolationPeriod: {
      if (sub == 0) return abort(SdoAbort::kReadOnly);
      if (sub == 1) {
        if (value == 0) return abort(SdoAbort::kBadValue);
        ip_value_ = static_cast<std::uint8_t>(value);
        return 0;
      }
      const auto e = static_cast<std::int8_t>(value & 0xFF);
      if (e < -6 || e > -1) return abort(SdoAbort::kBadValue);
      ip_exponent_ = e;
      return 0;
    }
    default:
      break;
  }
  if (index >= obj::kRpdoCommunication && index < obj::kRpdoCommunication + 4) {
    const std::uint32_t k = index - obj::kRpdoCommunication;
    return write_pdo_comm(rpdo_comm_[k], cob::kRpdo1 + 0x100u * k + p_.node, k == 0, sub, value);
  }
  if (index >= obj::kTpdoCommunication && index < obj::kTpdoCommunication + 4) {
    const std::uint32_t k = index - obj::kTpdoCommunication;
    return write_pdo_comm(tpdo_comm_[k], cob::kTpdo1 + 0x100u * k + p_.node, k == 0, sub, value);
  }
  if (index == obj::kRpdoMapping) return write_pdo_map(rpdo_map_, rpdo_comm_[0], true, sub, value);
  if (index == obj::kTpdoMapping) return write_pdo_map(tpdo_map_, tpdo_comm_[0], false, sub, value);
  return abort(SdoAbort::kNoObject);
}

DriveSnapshot SimulatedDrive::snapshot() const noexcept {
  DriveSnapshot s;
  s.node = p_.node;
  s.nmt = nmt_;
  s.state = state_;
  s.statusword = statusword();
  s.controlword = controlword_;
  s.mode = mode_;
  s.position = servo_.state().position;
  s.velocity = servo_.state().velocity;
  s.target = command_;
  s.last_error = last_error_;
  s.syncs = syncs_;
  s.emcys = emcys_;
  s.heartbeat_consumer_armed = consumer_armed_;
  s.powered = powered_;
  s.internal_limit = internal_limit_;
  s.counts = actual_counts();
  s.homed = homed_;
  s.homing_error = homing_error_;
  s.homing = homing_phase_;
  s.objects = objects_;
  s.producer_heartbeat_ms = heartbeat_ms_;
  s.consumer_heartbeat = consumer_;
  s.heartbeat_loss = loss_;
  return s;
}

}  // namespace stewart::sim
