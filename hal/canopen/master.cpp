#include "hal/canopen/master.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <string_view>

#include "hal/canopen/drive_objects.hpp"
#include "hal/canopen/pdo.hpp"
#include "hal/canopen/sdo.hpp"

namespace stewart::canopen {

namespace obj = cia402::object;
using std::chrono::milliseconds;

namespace {
/// Bound on frames handled per cycle_read, so a babbling node cannot keep the loop thread.
constexpr int kMaxFramesPerCycle = 256;
constexpr Master::TimePoint kPoll{};  // a deadline in the past: receive() polls
}  // namespace

Master::Master(can::CanBus& bus, const CanopenConfig& config, MasterHooks hooks)
    : bus_(bus),
      config_(config),
      hooks_(std::move(hooks)),
      sdo_(*this, milliseconds{config.sdo_timeout_ms}, config.sdo_retries),
      bus_load_(compute_bus_load(config.bus_load_input())) {
  if (bus_load_.total > kMaxBusLoad) {
    throw CanopenError(Failure{}, fmt::format("CANopen bus load {:.1f} % at {} us and {} bit/s exceeds {:.0f} %",
                                              100 * bus_load_.total, config_.cycle_us, config_.bitrate,
                                              100 * kMaxBusLoad));
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    drives_[i].node = config_.drives[i].node_id;
    control_[i] = DriveControl(config_.drives[i].node_id, milliseconds{config_.enable_timeout_ms});
  }
}

Master::TimePoint Master::now() const { return hooks_.now ? hooks_.now() : std::chrono::steady_clock::now(); }

int Master::leg_of(NodeId node) const noexcept {
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (drives_[i].node == node) return static_cast<int>(i);
  }
  return -1;
}

bool Master::any_fault() const noexcept {
  for (const auto& c : control_) {
    if (c.failure()) return true;
  }
  for (const auto& d : drives_) {
    if (d.hal_state == hal::DriveState::kFault || d.hal_state == hal::DriveState::kOffline) return true;
  }
  return false;
}

bool Master::all_enabled() const noexcept {
  for (const auto& d : drives_) {
    if (d.hal_state != hal::DriveState::kEnabled) return false;
  }
  return true;
}

void Master::latch(std::size_t leg, const Failure& failure) noexcept {
  control_[leg].fail(failure);
  if (!last_failure_) last_failure_ = control_[leg].failure();
}

// ---------------------------------------------------------------- frames (set-up and cycle)

void Master::dispatch(const can::CanFrame& frame, TimePoint t) noexcept {
  if (frame.error || frame.extended || frame.rtr) return;
  const CobInfo info = classify_cob_id(frame.id);
  const int leg = leg_of(info.node);
  if (leg < 0) return;
  DriveStatus& d = drives_[static_cast<std::size_t>(leg)];
  switch (info.kind) {
    case CobKind::kHeartbeat: {
      const auto hb = decode_heartbeat(frame);
      if (!hb) return;
      d.last_heartbeat = t;
      d.heartbeat_seen = true;
      d.nmt = hb->state;
      if (hb->state == NmtState::kBootUp) {
        booted_[static_cast<std::size_t>(leg)] = true;
        if (operational_) latch(static_cast<std::size_t>(leg), Failure{FailureKind::kDriveRebooted, d.node});
      } else if (operational_ && hb->state != NmtState::kOperational) {
        Failure f{FailureKind::kNmtState, d.node};
        f.code = static_cast<std::uint32_t>(hb->state);
        latch(static_cast<std::size_t>(leg), f);
      }
      return;
    }
    case CobKind::kTpdo1: {
      const auto pdo = decode_tpdo(frame);
      if (!pdo) return;
      const auto& units = config_.drives[static_cast<std::size_t>(leg)].units;
      const double position = units.to_metres(pdo->actual_position);
      if (d.tpdo_seen) d.actual_velocity = (position - d.actual_position) / (config_.cycle_us * 1e-6);
      d.tpdo_seen = true;
      d.actual_counts = pdo->actual_position;
      d.actual_position = position;
      d.statusword = pdo->statusword;
      d.tpdo_this_cycle = true;
      DriveControl& control = control_[static_cast<std::size_t>(leg)];
      control.on_statusword(pdo->statusword, t);
      if (control.failure().kind == FailureKind::kDriveFault && d.last_emcy.code != 0) {
        control.annotate_failure(d.last_emcy.code);  // the drive's own reason, from its EMCY / 0x603F
      }
      return;
    }
    case CobKind::kEmcy: {
      const auto e = decode_emcy(frame);
      if (!e) return;
      d.last_emcy = *e;
      ++d.emcy_count;
      if (e->code != emcy_code::kNoError && operational_) {
        Failure f{FailureKind::kEmcy, d.node};
        f.code = e->code;
        f.detail = e->register_;
        latch(static_cast<std::size_t>(leg), f);
      }
      return;
    }
    default: return;  // SDO responses are taken by the SDO client through wait_frame()
  }
}

void Master::produce_heartbeat(TimePoint t) noexcept {
  if (t < next_heartbeat_) return;
  if (bus_.send(encode_heartbeat(config_.master_node_id, own_state_))) ++send_errors_;
  const auto period = milliseconds{config_.master_heartbeat_ms};
  next_heartbeat_ = (t - next_heartbeat_ > period) ? t + period : next_heartbeat_ + period;
}

// ---------------------------------------------------------------- set-up

void Master::fail_setup(const Failure& failure) { fail_setup(failure, describe(failure)); }

void Master::fail_setup(const Failure& failure, const std::string& message) {
  if (!last_failure_) last_failure_ = failure;
  const int leg = leg_of(failure.node);
  if (leg >= 0) mark_failed(static_cast<std::size_t>(leg), failure);
  throw CanopenError(failure, leg >= 0 ? fmt::format("leg {}: {}", leg, message) : message);
}

void Master::mark_failed(std::size_t leg, const Failure& failure) noexcept {
  control_[leg].fail(failure);
  drives_[leg].failure = control_[leg].failure();
  drives_[leg].hal_state = hal::DriveState::kFault;
}

void Master::send_setup(const can::CanFrame& frame) {
  if (const std::error_code ec = bus_.send(frame)) {
    Failure f{ec == std::errc::network_down ? FailureKind::kBusOff : FailureKind::kSendFailed, 0};
    f.code = static_cast<std::uint32_t>(ec.value());
    if (!last_failure_) last_failure_ = f;
    throw CanopenError(f, fmt::format("{} (sending id 0x{:03X} on {}: {})", describe(f), frame.id, bus_.name(),
                                      ec.message()));
  }
}

void Master::sdo_send(const can::CanFrame& frame) { send_setup(frame); }

bool Master::sdo_wait(can::CanFrame& frame, TimePoint deadline) { return wait_frame(frame, deadline); }

bool Master::wait_frame(can::CanFrame& frame, TimePoint deadline) {
  for (;;) {
    TimePoint t = now();
    produce_heartbeat(t);
    std::error_code ec = bus_.receive(frame, kPoll);
    if (!ec) {
      dispatch(frame, t);
      return true;
    }
    if (ec == std::errc::network_down) fail_setup(Failure{FailureKind::kBusOff, 0});
    if (t >= deadline) return false;
    const TimePoint until = std::min(deadline, next_heartbeat_);
    if (hooks_.wait) {
      hooks_.wait(until);
      continue;
    }
    ec = bus_.receive(frame, until);
    if (!ec) {
      dispatch(frame, now());
      return true;
    }
    if (ec == std::errc::network_down) fail_setup(Failure{FailureKind::kBusOff, 0});
  }
}

bool Master::wait_until(TimePoint deadline, const std::function<bool()>& pred) {
  can::CanFrame frame;
  while (!pred()) {
    if (!wait_frame(frame, deadline) && now() >= deadline) return pred();
  }
  return true;
}

void Master::configure() {
  spdlog::info("canopen: {} at {} bit/s, cycle {} us: worst-case bus load {:.1f} % (SYNC + 6 RPDO + 6 TPDO {:.1f} %, "
               "heartbeats {:.1f} %), limit {:.0f} %",
               bus_.name(), config_.bitrate, config_.cycle_us, 100 * bus_load_.total, 100 * bus_load_.cyclic,
               100 * bus_load_.heartbeat, 100 * kMaxBusLoad);
  operational_ = false;
  configured_ = false;
  own_state_ = NmtState::kPreOperational;
  last_failure_ = {};
  next_heartbeat_ = now();

  can::CanFrame frame;
  while (!bus_.receive(frame, kPoll)) dispatch(frame, now());  // forget what came before the reset
  for (std::size_t i = 0; i < kLegs; ++i) {
    control_[i].reset();
    drives_[i] = DriveStatus{};
    drives_[i].node = config_.drives[i].node_id;
    booted_[i] = false;
  }
  for (const auto& d : drives_) send_setup(encode_nmt(NmtCommand::kResetCommunication, d.node));
  const TimePoint boot_deadline = now() + milliseconds{config_.boot_timeout_ms};
  const bool all_booted = wait_until(boot_deadline, [this] {
    for (bool b : booted_) {
      if (!b) return false;
    }
    return true;
  });
  if (!all_booted) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      if (!booted_[i]) fail_setup(Failure{FailureKind::kBootTimeout, drives_[i].node});
    }
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    try {
      configure_drive(i);
    } catch (const CanopenError& e) {
      if (!last_failure_) last_failure_ = e.failure();
      if (e.failure().node != 0) mark_failed(i, e.failure());
      const std::string prefix = fmt::format("leg {}: ", i);
      if (std::string_view(e.what()).substr(0, prefix.size()) == prefix) throw;
      throw CanopenError(e.failure(), prefix + e.what());  // every set-up message names the leg
    }
  }
  configured_ = true;
  const ResolvedDriveObjects objects = resolve_drive_objects(config_);
  std::size_t per_drive_writes = 0;
  for (const auto& d : config_.drives) per_drive_writes += d.sdo.size();
  spdlog::info("canopen: drive objects read back on all {} drives: 0x6007 {}, 0x605A {}, 0x605E {}, quick stop "
               "{:.3f} m/s^2, slow-down {:.3f} m/s^2, following error {:.1f} mm / {} ms, software limits "
               "{:.4f} .. {:.4f} m, max velocity {:.3f} m/s, {} extra SDO writes to every drive + {} to single drives",
               kLegs, to_string(objects.settings.abort_connection), objects.settings.quick_stop_option,
               objects.settings.fault_reaction_option, objects.settings.quick_stop_deceleration,
               objects.settings.profile_deceleration, objects.settings.following_error_window * 1e3,
               objects.settings.following_error_timeout_ms, objects.position_min, objects.position_max,
               objects.settings.max_velocity, config_.sdo.size(), per_drive_writes);
  if (!config_.identity.vendor_id && !config_.identity.product_code) {
    spdlog::warn("canopen: canopen.identity is not set: the drives' vendor (node {}: 0x{:08X}) and product code are "
                 "not checked", drives_[0].node, drives_[0].identity[0]);
  }
  spdlog::info("canopen: {} drives configured (CSP, 6-byte RPDO/TPDO on every SYNC, heartbeat {} ms, consumer "
               "time-out on the master {} ms)",
               kLegs, config_.drive_heartbeat_ms, config_.drive_consumer_timeout_ms);
}

void Master::write_verified(std::size_t leg, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                            std::uint8_t size, std::uint32_t compare_mask, bool is_signed) {
  const NodeId n = drives_[leg].node;
  sdo_.download(n, index, sub, value, size);
  const std::uint32_t back = sdo_.upload(n, index, sub);
  const std::uint32_t size_mask = size >= 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1u;
  if (((back ^ value) & compare_mask & size_mask) == 0) return;
  Failure f{FailureKind::kVerifyMismatch, n};
  f.index = index;
  f.sub = sub;
  f.code = value;
  f.detail = back;
  fail_setup(f, fmt::format("node {}: 0x{:04X}:{:02X} read back {} after writing {}: the drive did not take the value, "
                            "refusing to enable",
                            n, index, sub, format_object_value(back, size, is_signed),
                            format_object_value(value, size, is_signed)));
}

void Master::write_user_sdo(std::size_t leg, const SdoWrite& w) {
  const NodeId n = drives_[leg].node;
  sdo_.download_bytes(n, w.index, w.sub, w.bytes);
  if (!w.verify) return;
  const std::vector<std::uint8_t> back = sdo_.upload_bytes(n, w.index, w.sub);
  if (back == w.bytes) return;
  std::string shown;
  if (w.type == SdoType::kString) {
    shown = fmt::format("\"{}\"", std::string(back.begin(), back.end()));
  } else {
    std::uint32_t raw = 0;
    for (std::size_t i = 0; i < back.size() && i < 4; ++i) raw |= static_cast<std::uint32_t>(back[i]) << (8 * i);
    const bool is_signed = w.type == SdoType::kI8 || w.type == SdoType::kI16 || w.type == SdoType::kI32;
    shown = back.size() == w.bytes.size() ? format_object_value(raw, static_cast<std::uint8_t>(back.size()), is_signed)
                                          : fmt::format("{} bytes", back.size());
  }
  Failure f{FailureKind::kVerifyMismatch, n};
  f.index = w.index;
  f.sub = w.sub;
  fail_setup(f, fmt::format("node {}: 0x{:04X}:{:02X} ({} from the sdo entry at {}) read back {} after writing {}, "
                            "refusing to enable",
                            n, w.index, w.sub, to_string(w.type), w.source, shown,
                            w.type == SdoType::kString ? fmt::format("\"{}\"", w.text) : w.text));
}

void Master::check_identity(std::size_t leg) {
  const NodeId n = drives_[leg].node;
  const std::optional<std::uint32_t> expected[4] = {config_.identity.vendor_id, config_.identity.product_code,
                                                    config_.identity.revision, config_.drives[leg].serial};
  for (std::uint8_t sub = 1; sub <= 4; ++sub) {
    // 0x1018:1 is mandatory (CiA 301); the others are read only when the config checks them.
    if (sub > 1 && !expected[sub - 1]) continue;
    const std::uint32_t value = sdo_.upload(n, object::kIdentity, sub);
    drives_[leg].identity[sub - 1u] = value;
    if (expected[sub - 1] && *expected[sub - 1] != value) {
      Failure f{FailureKind::kIdentityMismatch, n};
      f.index = object::kIdentity;
      f.sub = sub;
      f.code = *expected[sub - 1];
      f.detail = value;
      fail_setup(f, describe(f) + (sub == 4 ? ": another leg's drive answers on this node id (swapped node ids?), "
                                              "refusing to start"
                                            : ": not the drive this rig is configured for, refusing to start"));
    }
  }
}

void Master::configure_drive(std::size_t leg) {
  const NodeId n = drives_[leg].node;
  const std::uint32_t device_type = sdo_.upload(n, obj::kDeviceType, 0);
  if ((device_type & 0xFFFF) != cia402::kProfile) {
    Failure f{FailureKind::kWrongDeviceType, n};
    f.code = device_type;
    fail_setup(f);
  }
  check_identity(leg);
  write_verified(leg, obj::kProducerHeartbeat, 0, config_.drive_heartbeat_ms, 2);
  write_verified(leg, obj::kConsumerHeartbeat, 1,
                 (static_cast<std::uint32_t>(config_.master_node_id) << 16) | config_.drive_consumer_timeout_ms, 4);
  InterpolationPeriod ip;
  interpolation_period(config_.cycle_us, ip);  // validated by the config parser
  write_verified(leg, obj::kInterpolationPeriod, 1, ip.value, 1);
  write_verified(leg, obj::kInterpolationPeriod, 2, static_cast<std::uint8_t>(ip.exponent), 1, 0xFFFFFFFFu, true);
  write_verified(leg, obj::kCyclePeriod, 0, config_.cycle_us, 4);

  // One 6-byte RPDO and one 6-byte TPDO (CiA 301 remap procedure); PDO 2..4 switched off. A PDO COB-ID
  // is compared without bits 29/30 (frame type, RTR allowed): drives fix those and report them set.
  constexpr std::uint32_t kCobIdMask = 0x9FFFFFFFu;
  const auto remap = [&](std::uint16_t comm, std::uint16_t mapping, std::uint32_t cob_id, std::uint32_t first,
                         std::uint32_t second) {
    write_verified(leg, comm, 1, kPdoInvalid | cob_id, 4, kCobIdMask);
    write_verified(leg, comm, 2, kSyncEveryCycle, 1);
    write_verified(leg, mapping, 0, 0, 1);
    write_verified(leg, mapping, 1, first, 4);
    write_verified(leg, mapping, 2, second, 4);
    write_verified(leg, mapping, 0, 2, 1);
    write_verified(leg, comm, 1, cob_id, 4, kCobIdMask);
  };
  remap(obj::kRpdoCommunication, obj::kRpdoMapping, cob::kRpdo1 + n, kMapControlword, kMapTargetPosition);
  remap(obj::kTpdoCommunication, obj::kTpdoMapping, cob::kTpdo1 + n, kMapStatusword, kMapActualPosition);
  for (std::uint16_t k = 1; k < 4; ++k) {
    write_verified(leg, static_cast<std::uint16_t>(obj::kRpdoCommunication + k), 1,
                   kPdoInvalid | (cob::kRpdo1 + 0x100u * k + n), 4, kCobIdMask);
    write_verified(leg, static_cast<std::uint16_t>(obj::kTpdoCommunication + k), 1,
                   kPdoInvalid | (cob::kTpdo1 + 0x100u * k + n), 4, kCobIdMask);
  }

  // The safety objects (what the drive does on its own when the master is gone or it faults), then
  // the rig's own list: all read back.
  for (const ObjectWrite& w : drive_object_writes(config_, leg)) {
    write_verified(leg, w.index, w.sub, w.value, w.size, 0xFFFFFFFFu, w.is_signed);
  }
  for (const SdoWrite& w : config_.sdo) write_user_sdo(leg, w);
  for (const SdoWrite& w : config_.drives[leg].sdo) write_user_sdo(leg, w);

  write_verified(leg, obj::kModeOfOperation, 0, static_cast<std::uint8_t>(cia402::kModeCsp), 1, 0xFFFFFFFFu, true);
  // Drives may take a moment to show the new mode: poll 0x6061 for up to the enable time-out.
  const TimePoint mode_deadline = now() + milliseconds{config_.enable_timeout_ms};
  for (;;) {
    const auto mode = static_cast<std::int8_t>(sdo_.upload(n, obj::kModeDisplay, 0) & 0xFF);
    if (mode == cia402::kModeCsp) break;
    if (now() >= mode_deadline) {
      Failure f{FailureKind::kWrongMode, n};
      f.code = static_cast<std::uint8_t>(mode);
      fail_setup(f);
    }
    wait_until(std::min(mode_deadline, now() + milliseconds{10}), [] { return false; });
  }
  const auto counts = static_cast<std::int32_t>(sdo_.upload(n, obj::kActualPosition, 0));
  drives_[leg].actual_counts = counts;
  drives_[leg].target_counts = counts;
  drives_[leg].actual_position = config_.drives[leg].units.to_metres(counts);

  // A drive still in fault from an earlier session (e.g. it lost the heartbeat of a master that was
  // killed) needs a fault reset before it enables: say so now, with its error code (0x603F).
  const auto sw = static_cast<std::uint16_t>(sdo_.upload(n, obj::kStatusword, 0));
  const cia402::State state = cia402::decode_statusword(sw);
  if (state == cia402::State::kFault || state == cia402::State::kFaultReactionActive) {
    std::uint16_t code = 0;
    try {
      code = static_cast<std::uint16_t>(sdo_.upload(n, obj::kErrorCode, 0));
    } catch (const CanopenError&) {
      code = 0;  // 0x603F is optional: the fault is reported without its code
    }
    drives_[leg].last_emcy.node = n;
    drives_[leg].last_emcy.code = code;
    spdlog::warn("canopen: node {} is in fault (statusword 0x{:04X}, error code 0x{:04X}: {}); it needs a fault "
                 "reset before it can be enabled",
                 n, sw, code, emcy_code_name(code));
  }
}

void Master::activate() {
  if (!configured_) {
    throw CanopenError(Failure{}, "canopen: activate() before a successful configure()");
  }
  for (const auto& d : drives_) send_setup(encode_nmt(NmtCommand::kStart, d.node));
  own_state_ = NmtState::kOperational;
  const TimePoint deadline = now() + milliseconds{config_.boot_timeout_ms};
  const bool all_operational = wait_until(deadline, [this] {
    for (const auto& d : drives_) {
      if (d.nmt != NmtState::kOperational) return false;
    }
    return true;
  });
  if (!all_operational) {
    for (const auto& d : drives_) {
      if (d.nmt != NmtState::kOperational) {
        Failure f{FailureKind::kBootTimeout, d.node};
        f.code = static_cast<std::uint32_t>(NmtState::kOperational);
        fail_setup(f);
      }
    }
  }
  const TimePoint t = now();
  for (auto& d : drives_) {
    d.tpdo_missing = 0;
    d.tpdo_this_cycle = false;
    d.last_heartbeat = t;  // the consumer time-out runs from here
  }
  sync_sent_ = false;
  stale_cycles_ = 0;
  requests_.store(0, std::memory_order_relaxed);
  operational_ = true;
  spdlog::info("canopen: {} drives operational", kLegs);
}

void Master::deactivate() noexcept {
  if (!operational_) return;
  for (auto& c : control_) c.request_disable();
  requests_.store(0, std::memory_order_relaxed);
  const TimePoint t = now();
  cycle_read(t);
  LegVector hold;
  for (std::size_t i = 0; i < kLegs; ++i) hold[static_cast<Eigen::Index>(i)] = drives_[i].actual_position;
  cycle_write(hold, t);
  for (const auto& d : drives_) {
    if (bus_.send(encode_nmt(NmtCommand::kEnterPreOperational, d.node))) ++send_errors_;
  }
  own_state_ = NmtState::kPreOperational;
  operational_ = false;
}

// ---------------------------------------------------------------- cycle

void Master::apply_requests(TimePoint t) noexcept {
  const unsigned r = requests_.exchange(0, std::memory_order_relaxed);
  if (r == 0) return;
  if (r & kRequestFaultReset) {
    for (auto& c : control_) {
      if (c.failure() || c.drive_state() == cia402::State::kFault) c.request_fault_reset(t);
    }
    last_failure_ = {};
    bus_off_latched_ = false;
    for (auto& d : drives_) d.tpdo_missing = 0;
  }
  for (auto& c : control_) {
    if (r & kRequestQuickStop) {
      c.request_quick_stop();
    } else if (r & kRequestDisable) {
      c.request_disable();
    } else if (r & kRequestEnable) {
      c.request_enable();
    }
  }
}

CycleResult Master::cycle_read(TimePoint t) noexcept {
  can::CanFrame frame;
  std::error_code ec;
  for (int i = 0; i < kMaxFramesPerCycle; ++i) {
    ec = bus_.receive(frame, kPoll);
    if (ec) break;
    dispatch(frame, t);
  }
  if (!operational_) return CycleResult::kNotOperational;

  if (ec == std::errc::network_down || bus_.state() == can::BusState::kBusOff) {
    if (!bus_off_latched_) {
      bus_off_latched_ = true;
      for (std::size_t i = 0; i < kLegs; ++i) latch(i, Failure{FailureKind::kBusOff, 0});
    }
  }
  const auto hb_timeout = milliseconds{config_.heartbeat_timeout_ms};
  bool complete = true;
  for (std::size_t i = 0; i < kLegs; ++i) {
    DriveStatus& d = drives_[i];
    if (t - d.last_heartbeat > hb_timeout && !control_[i].failure()) {
      Failure f{FailureKind::kHeartbeatLost, d.node};
      f.code = static_cast<std::uint32_t>(std::chrono::duration_cast<milliseconds>(t - d.last_heartbeat).count());
      latch(i, f);
    }
    if (sync_sent_) {
      if (d.tpdo_this_cycle) {
        d.tpdo_missing = 0;
      } else if (++d.tpdo_missing >= config_.tpdo_missing_cycles && !control_[i].failure()) {
        Failure f{FailureKind::kTpdoMissing, d.node};
        f.code = d.tpdo_missing;
        latch(i, f);
      }
      complete = complete && d.tpdo_this_cycle;
    }
    d.tpdo_this_cycle = false;
  }
  if (sync_sent_) stale_cycles_ = complete ? 0 : stale_cycles_ + 1;
  sync_sent_ = false;

  bool fault = false;
  bool failed = false;
  for (std::size_t i = 0; i < kLegs; ++i) {
    DriveStatus& d = drives_[i];
    const DriveControl& c = control_[i];
    d.state = c.drive_state();
    d.failure = c.failure();
    if (d.failure && !last_failure_) last_failure_ = d.failure;
    failed = failed || d.failure;
    d.hal_state = c.hal_state();
    fault = fault || d.hal_state == hal::DriveState::kFault;
  }
  if (!failed) last_failure_ = {};  // every failure has been reset
  return fault ? CycleResult::kFault : CycleResult::kOk;
}

CycleResult Master::cycle_write(const LegVector& targets, TimePoint t) noexcept {
  if (!operational_) return CycleResult::kNotOperational;
  apply_requests(t);
  bool fault = false;
  bool bus_off = false;
  for (std::size_t i = 0; i < kLegs; ++i) {
    DriveStatus& d = drives_[i];
    DriveControl& c = control_[i];
    const std::uint16_t controlword = c.next_controlword(t);
    std::int32_t target = d.actual_counts;  // hold where the drive is unless it is enabled and following
    if (c.goal() == DriveControl::Goal::kEnabled && !c.failure() &&
        c.drive_state() == cia402::State::kOperationEnabled) {
      std::int32_t counts = 0;
      if (config_.drives[i].units.to_counts(targets[static_cast<Eigen::Index>(i)], counts)) {
        target = counts;
      } else {
        latch(i, Failure{FailureKind::kBadTarget, d.node});
        target = d.target_counts;
      }
    }
    d.target_counts = target;
    const std::error_code ec = bus_.send(encode_rpdo(d.node, RxPdo{controlword, target}));
    if (ec) {
      ++send_errors_;
      bus_off = bus_off || ec == std::errc::network_down;
    }
    d.hal_state = c.hal_state();
    d.failure = c.failure();
    fault = fault || d.hal_state == hal::DriveState::kFault;
  }
  const std::error_code ec = bus_.send(encode_sync());
  if (!ec) {
    sync_sent_ = true;
  } else {
    ++send_errors_;
    bus_off = bus_off || ec == std::errc::network_down;
  }
  if (bus_off && !bus_off_latched_) {
    bus_off_latched_ = true;
    for (std::size_t i = 0; i < kLegs; ++i) latch(i, Failure{FailureKind::kBusOff, 0});
    fault = true;
  }
  produce_heartbeat(t);
  ++cycles_;
  return fault ? CycleResult::kFault : CycleResult::kOk;
}

void Master::fill_feedback(hal::ActuatorFeedback& fb) const noexcept {
  bool any_fault = false;
  bool all_enabled = true;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const DriveStatus& d = drives_[i];
    const auto k = static_cast<Eigen::Index>(i);
    fb.position[k] = d.actual_position;
    fb.velocity[k] = d.actual_velocity;
    fb.state[i] = d.hal_state;
    fb.error_code[i] = d.last_emcy.code;
    any_fault = any_fault || d.hal_state == hal::DriveState::kFault || d.hal_state == hal::DriveState::kOffline;
    all_enabled = all_enabled && d.hal_state == hal::DriveState::kEnabled;
  }
  fb.all_enabled = all_enabled;
  fb.any_fault = any_fault || stale_cycles_ >= config_.tpdo_missing_cycles;
  fb.stale_cycles = stale_cycles_;
}

}  // namespace stewart::canopen
