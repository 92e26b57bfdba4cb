// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: CAN frames from outside into the CANopen master. The master and the six simulated
// drives share an in-process virtual bus with a third endpoint, the intruder, which sends whatever the
// input says: heartbeats, TPDOs, EMCYs, SDO answers, NMT commands, SYNCs or any identifier, for any node
// (the six drives, the master's own id, unknown ones), any DLC and payload, remote and extended frames,
// interleaved with loop cycles (any targets, NaN and out-of-range included), enable / disable / quick
// stop / fault reset requests, bus-off and error states, and time passing without cycles.
//
// Input: byte 0 picks the start state (set-up with intruder frames arriving while the master configures
// the drives; a booted rig with the drives disabled; enabled; quick-stopped), the rest is a list of
// operations. The booted rig is kept
// between inputs (booting costs as much as thousands of operations) and brought back to "operational,
// disabled, no fault" before each input, or rebuilt when that fails.
//
// Coverage comes from the master and the CiA 402 profile only (fixture_coverage.ignorelist): the
// simulated drives and the bus run with the sanitizers but guide nothing.
//
// Findings: a crash or sanitizer report, an exception out of a noexcept cycle call, and these
// properties: feedback positions and velocities are finite; a latched failure shows in the feedback
// (any_fault); a drive whose failure stays latched across a cycle never gets "enable operation" in
// its RPDO.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>

#include <spdlog/spdlog.h>

#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/master.hpp"
#include "hal/canopen/pdo.hpp"
#include "hal/virtual/simulated_drive_set.hpp"

namespace {

using namespace stewart;
using Clock = std::chrono::steady_clock;
using std::chrono::microseconds;

/// Reads the input front to back; past its end every read gives 0.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() {
    return static_cast<std::uint32_t>(u16() | (static_cast<std::uint32_t>(u16()) << 16));
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

sim::SimulationConfig simulation_config() {
  sim::SimulationConfig s;
  s.initial_length = 1.6;
  return s;
}

/// Master + simulated drives + intruder on one virtual bus with a manual clock.
struct Rig {
  explicit Rig(bool with_drives) {
    can::VirtualEndpointOptions master_options;
    master_options.receive_error_frames = true;  // bus-state changes reach the master as error frames
    master_ep = &bus.add_endpoint("master", master_options);
    can::CanBus& drive_ep = bus.add_endpoint("drives");
    intruder = &bus.add_endpoint("intruder");
    drives = std::make_unique<sim::SimulatedDriveSet>(drive_ep, config, simulation_config());
    canopen::MasterHooks hooks;
    hooks.now = [this] { return clock; };
    hooks.wait = [this](Clock::time_point) {
      if (setup_frames != nullptr && !setup_frames->empty()) (void)intruder->send(next_frame(*setup_frames));
      advance(microseconds{200});
    };
    master = std::make_unique<canopen::Master>(*master_ep, config, hooks);
    if (with_drives) drives->power_on(clock);
  }

  void advance(microseconds dt) {
    clock += dt;
    drives->step(clock);
    drain_intruder();
  }

  LegVector actual() const {
    LegVector v;
    for (std::size_t i = 0; i < kLegs; ++i)
      v[static_cast<Eigen::Index>(i)] = master->drive(i).actual_position;
    return v;
  }

  bool failed(std::size_t leg) const {
    return master->drive(leg).failure.kind != canopen::FailureKind::kNone;
  }

  /// One loop cycle as the daemon runs it, with the properties checked.
  void cycle(const LegVector& targets, bool fault_reset_requested) {
    (void)master->cycle_read(clock);
    hal::ActuatorFeedback fb;
    master->fill_feedback(fb);
    if (!fb.position.allFinite() || !fb.velocity.allFinite()) std::abort();
    if (master->operational() && master->any_fault() && !fb.any_fault) std::abort();
    std::array<bool, kLegs> failed_before{};
    for (std::size_t i = 0; i < kLegs; ++i) failed_before[i] = failed(i);
    drain_intruder();
    (void)master->cycle_write(targets, clock);
    // What the master sent, as the intruder sees it: no latched drive is told to enable operation.
    can::CanFrame frame;
    while (!intruder->receive(frame, Clock::time_point{})) {
      const auto info = canopen::classify_cob_id(frame.id);
      if (info.kind != canopen::CobKind::kRpdo1 || fault_reset_requested) continue;
      const auto pdo = canopen::decode_rpdo(frame);
      for (std::size_t i = 0; pdo && i < kLegs; ++i) {
        if (config.drives[i].node_id == info.node && failed_before[i] && failed(i) &&
            (pdo->controlword & 0x008F) == 0x000F) {
          std::abort();
        }
      }
    }
    drives->step(clock);
    clock += microseconds{config.cycle_us};
  }

  void drain_intruder() {
    can::CanFrame frame;
    while (!intruder->receive(frame, Clock::time_point{})) {
    }
  }

  can::CanFrame next_frame(Bytes& in) const;

  canopen::CanopenConfig config;
  Bytes* setup_frames = nullptr;  // while set, configure() / activate() get one intruder frame per wait
  can::VirtualBus bus{"fuzz"};
  can::VirtualBus::Endpoint* master_ep = nullptr;
  can::VirtualBus::Endpoint* intruder = nullptr;
  std::unique_ptr<sim::SimulatedDriveSet> drives;
  std::unique_ptr<canopen::Master> master;
  Clock::time_point clock{std::chrono::seconds{1000}};
};

/// Brings the kept rig to "operational, every drive disabled, no failure"; false when it cannot.
/// Rebooted drives are configured again as the daemon's reset does (a failure there: rebuild).
bool normalise(Rig& rig) {
  rig.master_ep->recover();
  rig.intruder->recover();
  if (rig.master->needs_reconfigure()) {
    try {
      rig.master->reconfigure_rebooted();
    } catch (const canopen::CanopenError&) {
      return false;
    }
  }
  rig.master->request_fault_reset();
  rig.master->request_disable();
  for (int i = 0; i < 200; ++i) {
    rig.cycle(rig.actual(), true);
    bool clean = rig.master->operational() && !rig.master->any_fault();
    for (std::size_t leg = 0; leg < kLegs && clean; ++leg) {
      clean = rig.master->drive(leg).hal_state == hal::DriveState::kDisabled;
    }
    if (clean) return true;
    if (i % 20 == 19) rig.master->request_fault_reset();
  }
  return false;
}

std::unique_ptr<Rig> booted_rig() {
  auto rig = std::make_unique<Rig>(true);
  rig->master->configure();
  rig->master->activate();
  return rig;
}

/// One frame as the input describes it.
can::CanFrame Rig::next_frame(Bytes& in) const {
  const std::uint8_t kind = in.u8();
  const std::uint8_t who = in.u8();
  // Mostly the six drives, sometimes the master's own id or any other node.
  const canopen::NodeId node = who < 192   ? config.drives[who % kLegs].node_id
                               : who < 208 ? config.master_node_id
                                           : static_cast<canopen::NodeId>(who & 0x7F);
  static constexpr std::uint32_t kBases[] = {0x700, 0x180, 0x080, 0x580, 0x280, 0x380, 0x480, 0x200};
  can::CanFrame f;
  switch (kind % 12) {
    case 0:
    case 1:
    case 2:
    case 3:
    case 4:
    case 5:
    case 6:
    case 7:
      f.id = kBases[kind % 8] + node;  // heartbeat, TPDO1, EMCY, SDO answer, other PDOs, RPDO
      break;
    case 8:
      f.id = 0x000;
      break;  // NMT command
    case 9:
      f.id = 0x080;
      break;  // SYNC
    case 10:
      f.id = 0x600 + node;
      break;  // SDO request (as if another master talked)
    default:
      f.id = in.u16() & 0x7FF;
      break;
  }
  const std::uint8_t flags = in.u8();
  f.dlc = static_cast<std::uint8_t>(flags % 9);
  f.rtr = (flags & 0x10) != 0 && (flags & 0x20) != 0;
  if ((flags & 0xC0) == 0xC0) {
    f.extended = true;
    f.id |= (in.u32() & 0x1FFFF800U);
  }
  for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = in.u8();
  return f;
}

double target_value(Bytes& in, double actual) {
  const std::uint8_t how = in.u8();
  switch (how % 8) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return 1e6;
    case 3:
      return -static_cast<double>(in.u16());
    default:
      return actual + (static_cast<std::int16_t>(in.u16())) * 1e-6;  // within +-33 mm
  }
}

void run_operations(Rig& rig, Bytes& in) {
  int operations = 0;
  while (!in.empty() && ++operations < 4096) {
    const std::uint8_t op = in.u8();
    switch (op % 10) {
      case 0:
      case 1:
      case 2: {
        (void)rig.intruder->send(rig.next_frame(in));
        break;
      }
      case 3:
      case 4: {
        rig.cycle(rig.actual(), false);
        break;
      }
      case 5: {
        LegVector targets = rig.actual();
        for (std::size_t i = 0; i < kLegs; ++i) {
          const auto k = static_cast<Eigen::Index>(i);
          targets[k] = target_value(in, targets[k]);
        }
        rig.cycle(targets, false);
        break;
      }
      case 6: {
        const std::uint8_t r = in.u8();
        if (r & 1) rig.master->request_enable();
        if (r & 2) rig.master->request_disable();
        if (r & 4) rig.master->request_quick_stop();
        if (r & 8) rig.master->request_fault_reset();
        rig.cycle(rig.actual(), (r & 8) != 0);
        break;
      }
      case 7: {
        // Time passes without the master cycling (a stalled loop): up to 255 ms.
        rig.advance(microseconds{1000 * in.u8()});
        break;
      }
      case 8: {
        const std::uint8_t s = in.u8();
        can::VirtualBus::Endpoint& ep = (s & 0x80) ? *rig.intruder : *rig.master_ep;
        switch (s % 4) {
          case 0:
            ep.inject_state(can::BusState::kErrorWarning);
            break;
          case 1:
            ep.inject_state(can::BusState::kErrorPassive);
            break;
          case 2:
            ep.inject_state(can::BusState::kBusOff);
            break;
          default:
            ep.recover();
            break;
        }
        break;
      }
      default: {
        const std::uint8_t leg = in.u8() % kLegs;
        rig.drives->fault_now(leg, in.u16());
        break;
      }
    }
  }
}

}  // namespace

/// One input in kSetupShare (by byte 0) boots a fresh rig under attack. A boot costs as much as a few
/// thousand operations on the kept rig (every configured object is written and read back on six
/// drives): at one input in 8 the boots took 45 % of a run's time (perf), at one in 32 about 17 %.
constexpr std::uint8_t kSetupShare = 32;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);  // the master logs every boot
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::unique_ptr<Rig> kept;
  Bytes in(data, size);
  const std::uint8_t start = in.u8();
  if (start % kSetupShare == 0) {
    // Set-up under attack: intruder frames arrive while configure() and activate() wait for the
    // drives' answers. Set-up either finishes or throws CanopenError (nothing else); the rest of the
    // input then runs on whatever state that left.
    Rig fresh(true);
    fresh.setup_frames = &in;
    try {
      fresh.master->configure();
      fresh.master->activate();
    } catch (const canopen::CanopenError&) {
    }
    fresh.setup_frames = nullptr;
    run_operations(fresh, in);
    return 0;
  }
  if (!kept || !normalise(*kept)) kept = booted_rig();
  if (start % 4 == 2) {  // enabled
    kept->master->request_enable();
    for (int i = 0; i < 50 && !kept->master->all_enabled(); ++i) kept->cycle(kept->actual(), false);
  } else if (start % 4 == 3) {  // enabled, then quick stop
    kept->master->request_enable();
    for (int i = 0; i < 50 && !kept->master->all_enabled(); ++i) kept->cycle(kept->actual(), false);
    kept->master->request_quick_stop();
    kept->cycle(kept->actual(), false);
  }
  run_operations(*kept, in);
  return 0;
}
