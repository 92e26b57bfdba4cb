// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// One simulated CiA 402 servo drive (a CANopen slave) for the virtual rig, the tests and
// stewart-drivesim: boot-up, NMT, an SDO server (expedited and segmented) for the objects the master
// configures (with the standard aborts for everything else), identity 0x1018, PDO mapping as
// configured, a TPDO on each SYNC, heartbeat producer and consumer, the power state machine, CSP
// following through stewart::ServoModel with the drive's own limits, and the drive-side safety
// objects as a real drive acts on them:
//   0x6007 on the master's heartbeat loss: 0 keeps the last command, 1 fault (reaction per 0x605E),
//          2 disable voltage (power stage off: the brake stops the cylinder at once), 3 quick stop;
//          always EMCY 0x8130; 0x1029:1 then sets the NMT state (pre-operational / unchanged / stopped)
//   0x605A quick stop: 0 power off at once, 1/2 slow-down (0x6084) / quick-stop (0x6085) ramp then
//          switch on disabled, 5/6 the same ramps then stay in quick stop active holding position
//   0x605E fault reaction: 0 power off at once, 1 slow-down ramp, 2 quick-stop ramp; then fault
//   0x6065/0x6066 following error: |demand - actual| above the window for longer than the time-out
//          -> statusword bit 13, EMCY 0x8611, fault
//   0x607D software position limits: the target is clamped into them, statusword bit 11 while it is
//   0x607F/0x6080 velocity caps (the lower of them and the drive's hardware limit)
//   homing mode (0x6060 = 6, 0x6098 / 0x6099 / 0x609A / 0x607C): controlword bit 4 starts it (rising
//          edge, in operation enabled), clearing it halts; statusword bit 10 target reached, 12 homing
//          attained, 13 homing error. Methods 1 / 17 (negative limit switch, then the index pulse / the
//          edge), 3 / 19 (positive home switch, then the index pulse below the edge / the edge), 35 / 37
//          (current position). The switch search runs at 0x6099:1, the edge / index search at 0x6099:2,
//          both ramped at 0x609A; reaching the end of the stroke without the switch is a homing error.
//   0x2003 (vendor, u16) set-point extrapolation [ms]: in CSP, when set-points stop coming (no SYNC for
//          two periods), the demand goes on at the speed of the last two set-points for up to this long,
//          then holds where the extrapolation ended; 0 (factory) holds the last target at once. The
//          next SYNC brings the demand back to the received target.
//   incremental encoder: the count at power-on (or NMT reset node) is `power_on_counts` wherever the
//          cylinder stands, so 0x6064 means nothing until homing sets it to 0x607C at the reference
//          (the edge or index position is latched exactly, as by the encoder's capture input).
// Every object returns to its factory value on power-on or NMT reset (a rebooted drive needs the whole
// configuration again). The master's heartbeat loss is recorded as the drive met it (HeartbeatLoss:
// detection, where and when it came to rest, in which state). Fault injection for the failure paths.
// Product code, not a test fake.
//
// Not thread-safe: one thread calls everything (SimulatedDriveSet serialises access). All methods are
// noexcept and do not allocate; frames go out through the CanBus passed in.

#include <array>
#include <chrono>
#include <cstdint>
#include <limits>

#include "hal/can/can_bus.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/cia402/profile.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/pdo.hpp"
#include "hal/canopen/sdo.hpp"
#include "stewart/servo/servo_model.hpp"

namespace stewart::sim {

using canopen::NodeId;

struct SimulatedDriveParams {
  NodeId node = 1;
  canopen::DriveUnits units;
  ServoParams servo{60.0, 1.0, 0.25, 1.0, 4};  ///< the hardware: lag and saturation
  double following_error_limit = 0.02;         ///< [m] factory value of 0x6065
  double initial_length = 1.425;               ///< [m] at power-on
  std::uint32_t device_type = 0x00020192;      ///< 0x1000: profile 402, servo drive
  std::array<std::uint32_t, 4> identity{0x00535457, 0x00000402, 0x00010000, 0x00001000};  ///< 0x1018:1..4
  bool incremental = false;             ///< incremental encoder: position unknown until homed
  std::int32_t power_on_counts = 0;     ///< incremental: 0x6064 at power-on
  double home_switch = 1.55;            ///< [m] home switch edge, active at longer lengths
  double negative_limit_switch = 1.43;  ///< [m] negative limit switch, active at shorter lengths
  double index_phase = 0.0;             ///< [m] index pulses at units.offset + index_phase + k * lead
  double stroke_min = 1.425;            ///< [m] mechanical end of travel (homing error when reached)
  double stroke_max = 2.1;              ///< [m]
};

/// The objects a real drive keeps in its application area, at their factory values (what a power-on
/// or an NMT reset brings back).
struct DriveObjectValues {
  std::int16_t abort_connection = 1;          ///< 0x6007 (CiA 402 default: fault)
  std::uint8_t error_behaviour = 0;           ///< 0x1029:1 (CiA 301 default: pre-operational)
  std::int16_t quick_stop_option = 2;         ///< 0x605A
  std::int16_t fault_reaction_option = 2;     ///< 0x605E
  std::uint32_t profile_deceleration = 0;     ///< 0x6084 [counts/s^2]; factory: the hardware's acceleration
  std::uint32_t quick_stop_deceleration = 0;  ///< 0x6085 [counts/s^2]; factory: the hardware's acceleration
  std::uint32_t following_error_window = 0;   ///< 0x6065 [counts]; 0xFFFFFFFF = off
  std::uint16_t following_error_timeout = 0;  ///< 0x6066 [ms]
  std::int32_t position_min = std::numeric_limits<std::int32_t>::min();  ///< 0x607D:1 [counts]
  std::int32_t position_max = std::numeric_limits<std::int32_t>::max();  ///< 0x607D:2 [counts]
  std::uint32_t max_profile_velocity = 0;  ///< 0x607F [counts/s]; factory: the hardware's limit
  std::uint32_t max_motor_speed = 0;       ///< 0x6080 [rpm]; factory: the hardware's limit
  std::array<std::int64_t, 4> vendor{};    ///< 0x2001:1..4 (i8, u16, i32, u32): tuning values
  std::array<char, 32> label{};            ///< 0x2000 VISIBLE_STRING, up to 32 bytes
  std::uint8_t label_size = 0;
  std::uint16_t setpoint_extrapolation_ms = 0;  ///< 0x2003 [ms]: see the file comment; 0 holds the last target
  std::int8_t homing_method = 0;          ///< 0x6098 (0: none)
  std::uint32_t homing_switch_speed = 0;  ///< 0x6099:1 [counts/s]; factory: 1 % of the hardware limit
  std::uint32_t homing_zero_speed = 0;    ///< 0x6099:2 [counts/s]
  std::uint32_t homing_acceleration = 0;  ///< 0x609A [counts/s^2]; factory: 10 % of the hardware limit
  std::int32_t home_offset = 0;           ///< 0x607C [counts]
};

/// Where the simulated drive's homing procedure is.
enum class HomingPhase : std::uint8_t {
  kIdle,          ///< not running (homed or not, see DriveSnapshot::homed)
  kSearchSwitch,  ///< moving at 0x6099:1 towards the switch
  kSearchEdge,    ///< moving back at 0x6099:2 until the switch releases
  kSearchIndex,   ///< moving on at 0x6099:2 to the next index pulse
  kStopping,      ///< reference found (homing attained), decelerating on 0x609A
  kAborting,      ///< homing error or halt, decelerating
};

/// Faults to inject. A value type: set_faults() replaces the whole set.
struct DriveFaults {
  bool fail_to_enable = false;    ///< ignores "enable operation": stays switched on
  bool silent = false;            ///< sends nothing at all (as if unplugged); still hears the bus
  bool no_heartbeat = false;      ///< stops its heartbeat only
  std::uint32_t device_type = 0;  ///< nonzero: reported in 0x1000 instead of the real one
  std::uint16_t abort_index = 0;  ///< nonzero: every SDO access to this index aborts with abort_code
  std::uint32_t abort_code = 0x08000022;
  std::uint16_t ignore_write_index = 0;  ///< nonzero: writes to this index are confirmed but not stored
  bool switch_dead = false;              ///< the home / limit switch never switches (cable cut)
};

/// How the drive met the master's last heartbeat loss (0x1016 consumer time-out) and where it came to
/// rest, on the drive's own clock: the figures of a dead master (`kill -9`) measured where the cylinder
/// is, not where the master thought it was. Kept until the next loss or a power-on.
struct HeartbeatLoss {
  using TimePoint = std::chrono::steady_clock::time_point;
  bool detected = false;                  ///< a loss was detected (the fields below are valid)
  std::int16_t abort_connection = 0;      ///< the 0x6007 option it acted on
  std::uint16_t consumer_timeout_ms = 0;  ///< the 0x1016:1 time-out it was armed with
  TimePoint last_heartbeat{};             ///< when it heard the master's last heartbeat
  TimePoint detected_at{};                ///< when the time-out fired
  double position_at_heartbeat = 0.0;     ///< [m] at the last heartbeat
  double velocity_at_heartbeat = 0.0;     ///< [m/s]
  double position_at_detection = 0.0;     ///< [m]
  double velocity_at_detection = 0.0;     ///< [m/s]
  bool at_rest = false;                   ///< came to rest after the detection (the fields below are valid)
  TimePoint rest_at{};                    ///< start of the standstill it ended in (may precede the detection)
  double rest_position = 0.0;             ///< [m]
  cia402::State rest_state = cia402::State::kNotReadyToSwitchOn;  ///< state once at rest
};

/// What a test or the tool can observe.
struct DriveSnapshot {
  NodeId node = 0;
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  cia402::State state = cia402::State::kNotReadyToSwitchOn;
  std::uint16_t statusword = 0;
  std::uint16_t controlword = 0;
  std::int8_t mode = 0;
  double position = 0.0;         ///< [m]
  double velocity = 0.0;         ///< [m/s]
  double target = 0.0;           ///< commanded [m]
  std::uint16_t last_error = 0;  ///< last EMCY code sent
  std::uint64_t syncs = 0;
  std::uint64_t emcys = 0;
  bool heartbeat_consumer_armed = false;
  bool powered = true;
  bool internal_limit = false;  ///< statusword bit 11: the target is clamped by 0x607D
  std::int32_t counts = 0;      ///< 0x6064 as the encoder reports it
  bool homed = false;           ///< the position reference is valid (absolute, or homing attained)
  bool homing_error = false;
  HomingPhase homing = HomingPhase::kIdle;
  DriveObjectValues objects;
  std::uint16_t producer_heartbeat_ms = 0;  ///< 0x1017
  std::uint32_t consumer_heartbeat = 0;     ///< 0x1016:1 (node << 16 | time-out in ms)
  HeartbeatLoss heartbeat_loss;
};

class SimulatedDrive {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  explicit SimulatedDrive(const SimulatedDriveParams& params) noexcept;

  /// Power on: every object at its factory value, then the boot-up message.
  void power_on(can::CanBus& bus, TimePoint now) noexcept;
  /// Power loss (an E-stop contactor): silent, the brake holds the cylinder where it is; what was
  /// configured is lost.
  void power_off() noexcept;
  /// Handles one frame seen on the bus (NMT, SYNC, RPDO, SDO request, heartbeats of others).
  void on_frame(const can::CanFrame& frame, can::CanBus& bus, TimePoint now) noexcept;
  /// Time-driven work: heartbeat producer, heartbeat consumer, injected faults.
  void tick(can::CanBus& bus, TimePoint now) noexcept;

  void set_faults(const DriveFaults& faults) noexcept { faults_ = faults; }
  const DriveFaults& faults() const noexcept { return faults_; }
  /// Fault now: fault reaction (stop on the quick-stop ramp), then fault, with an EMCY of `code`.
  void fault_now(std::uint16_t code) noexcept { pending_fault_ = code == 0 ? 0x1000 : code; }

  DriveSnapshot snapshot() const noexcept;
  NodeId node() const noexcept { return p_.node; }

  /// An EMCY of `code` at the next tick without any fault (a condition the drive works through, e.g.
  /// 0x8120 CAN error passive).
  void warn_now(std::uint16_t code) noexcept { pending_warning_ = code; }
  /// Power loss and return now, the one model of a reboot: power_off() (the drive stops where it
  /// stands, power stage off, configuration lost) then power_on() (boot-up message, pre-operational).
  void power_cycle(can::CanBus& bus, TimePoint now) noexcept {
    power_off();
    power_on(bus, now);
  }

 private:
  struct PdoComm {
    std::uint32_t cob_id = canopen::kPdoInvalid;
    std::uint8_t type = 255;
  };
  struct PdoMap {
    std::uint8_t count = 0;
    std::array<std::uint32_t, 4> entries{};
  };

  /// A segmented SDO transfer in progress (one at a time, as on a real server).
  struct SdoTransfer {
    enum class Mode : std::uint8_t { kIdle, kDownload, kUpload } mode = Mode::kIdle;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    bool toggle = false;
    bool size_indicated = false;
    std::uint32_t size = 0;  ///< announced (download) / total (upload)
    std::size_t at = 0;      ///< bytes moved so far
    std::array<std::uint8_t, 64> data{};
  };

  void reset_communication() noexcept;
  void reset_application() noexcept;
  /// Byte view of an object for SDO (strings and numbers); 0 or an abort code.
  std::uint32_t read_bytes(std::uint16_t index, std::uint8_t sub, std::uint8_t* out,
                           std::size_t& size) const noexcept;
  std::uint32_t write_bytes(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t size,
                            bool size_known) noexcept;
  void on_sdo_segment(const canopen::SdoMessage& m, can::CanBus& bus) noexcept;
  void on_heartbeat_lost(can::CanBus& bus) noexcept;
  void start_quick_stop() noexcept;
  /// Starts a stopping ramp at `deceleration` [counts/s^2].
  void start_ramp(std::uint32_t deceleration) noexcept;
  void power_stage_off() noexcept;
  void apply_velocity_cap() noexcept;
  void boot(can::CanBus& bus, TimePoint now) noexcept;
  void send(can::CanBus& bus, const can::CanFrame& frame) noexcept;
  void send_emcy(can::CanBus& bus, std::uint16_t code, std::uint8_t reg) noexcept;
  void on_nmt(canopen::NmtCommand command, can::CanBus& bus, TimePoint now) noexcept;
  void on_sdo(const can::CanFrame& frame, can::CanBus& bus) noexcept;
  /// SDO access; returns 0 or an abort code.
  std::uint32_t sdo_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                         std::uint8_t& size) const noexcept;
  std::uint32_t sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                          bool size_known) noexcept;
  std::uint32_t write_pdo_comm(PdoComm& comm, std::uint32_t default_cob, bool implemented, std::uint8_t sub,
                               std::uint32_t value) noexcept;
  std::uint32_t write_pdo_map(PdoMap& map, const PdoComm& comm, bool receive, std::uint8_t sub,
                              std::uint32_t value) noexcept;
  void on_rpdo(const can::CanFrame& frame) noexcept;
  void on_sync(can::CanBus& bus, TimePoint now) noexcept;
  /// One period without SYNC: the demand advances at the last set-point speed within 0x2003.
  void extrapolate_one_period() noexcept;
  /// One interpolation period of motion, the step taken at `at`.
  void move_one_period(can::CanBus& bus, TimePoint at) noexcept;
  /// After each motion step: tracks standstill and completes the heartbeat-loss record at rest.
  void note_motion(TimePoint at) noexcept;
  void apply_controlword(std::uint16_t cw, can::CanBus& bus) noexcept;
  void start_fault(can::CanBus& bus, std::uint16_t code, std::uint8_t reg) noexcept;
  DriveObjectValues factory_objects() const noexcept;
  std::uint16_t statusword() const noexcept;
  std::int32_t actual_counts() const noexcept;
  /// Encoder count of a true leg length, and back (the incremental encoder's shift applied).
  std::int32_t counts_of(double length) const noexcept;
  double length_of(std::int32_t counts) const noexcept;
  /// Loses the position reference (incremental encoders): the count restarts at power_on_counts.
  void lose_reference() noexcept;
  void start_homing() noexcept;
  /// The reference is at true length `at`: from now on it reads 0x607C there.
  void reference_found(double at) noexcept;
  /// One period of the homing profile: ramps the velocity on 0x609A, moves the command (mode 6).
  void homing_profile(double dt) noexcept;
  /// After the servo moved from `before`: switch edges, index pulses, the end of the stroke.
  void homing_detect(double before) noexcept;
  bool homing_searching() const noexcept;
  bool switch_active(double length) const noexcept;
  double period_s() const noexcept;

  SimulatedDriveParams p_;
  DriveFaults faults_;
  ServoModel servo_;
  std::uint16_t pending_fault_ = 0;
  std::uint16_t pending_warning_ = 0;

  // NMT and communication objects
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  std::uint16_t heartbeat_ms_ = 0;     ///< 0x1017
  std::uint32_t consumer_ = 0;         ///< 0x1016:1
  std::uint32_t sync_cob_ = 0x80;      ///< 0x1005
  std::uint32_t cycle_period_us_ = 0;  ///< 0x1006
  std::array<PdoComm, 4> rpdo_comm_{};
  std::array<PdoComm, 4> tpdo_comm_{};
  PdoMap rpdo_map_{};
  PdoMap tpdo_map_{};
  TimePoint next_heartbeat_{};
  TimePoint consumer_seen_{};
  TimePoint last_motion_{};  ///< last servo update (SYNC or free-running)
  bool consumer_armed_ = false;
  bool consumer_lost_ = false;       ///< heartbeat loss not yet cleared by a heartbeat
  double heartbeat_position_ = 0.0;  ///< [m] at the master's last heartbeat
  double heartbeat_velocity_ = 0.0;  ///< [m/s]
  HeartbeatLoss loss_;
  bool still_ = false;  ///< at rest since still_since_ (no ramp, |v| below the rest threshold)
  TimePoint still_since_{};
  std::uint32_t sync_count_ = 0;

  // CiA 402 application
  cia402::State state_ = cia402::State::kNotReadyToSwitchOn;
  std::uint16_t controlword_ = 0;
  bool rpdo_pending_ = false;
  std::uint16_t rpdo_controlword_ = 0;
  std::int32_t rpdo_target_ = 0;
  std::int8_t mode_ = 0;             ///< 0x6060
  std::int32_t target_counts_ = 0;   ///< 0x607A
  double setpoint_velocity_ = 0.0;      ///< [m/s] speed of the last two set-points (0x2003)
  double extrapolated_ = 0.0;           ///< [s] without SYNC since the last set-point
  double extrapolated_distance_ = 0.0;  ///< [m] the demand's advance beyond the last target (0x2003)
  bool following_setpoints_ = false;    ///< the last SYNC found the drive following in CSP
  double command_ = 0.0;             ///< [m] what the servo follows
  std::uint8_t ip_value_ = 1;        ///< 0x60C2:1
  std::int8_t ip_exponent_ = -3;     ///< 0x60C2:2
  std::uint8_t error_register_ = 0;  ///< 0x1001
  bool following_error_ = false;
  double following_error_time_ = 0.0;  ///< [s] the error has been above the window
  bool internal_limit_ = false;
  bool powered_ = true;
  double ramp_deceleration_ = 0.0;  ///< [m/s^2] > 0: a stopping ramp is running
  double hold_ = 0.0;               ///< [m] where quick stop active holds after its ramp
  std::int64_t encoder_shift_ = 0;  ///< counts = units.to_counts(length) + shift (0: absolute)
  bool homed_ = true;               ///< position reference valid
  bool homing_error_ = false;
  HomingPhase homing_phase_ = HomingPhase::kIdle;
  double homing_velocity_ = 0.0;  ///< [m/s] the homing profile's velocity
  double homing_goal_ = 0.0;      ///< [m/s] the velocity it ramps towards
  DriveObjectValues objects_;
  SdoTransfer transfer_;
  std::uint16_t last_error_ = 0;
  std::uint64_t syncs_ = 0;
  std::uint64_t emcys_ = 0;
};

}  // namespace stewart::sim
