// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "golden_session.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/failure.hpp"
#include "hal/canopen/master.hpp"
#include "hal/virtual/simulated_drive_set.hpp"

namespace stewart::test {
namespace {

using std::chrono::microseconds;
constexpr microseconds kWaitStep{200};  // manual-clock step while the master's set-up code waits
constexpr int kEnableCycles = 500;      // upper bound; the simulated drives need a handful
constexpr int kMoveCycles = 100;        // 0.2 s at 2 ms

can::CandumpRecord stamp(const ManualClock& clock, const can::CanFrame& frame) {
  const auto us = std::chrono::duration_cast<microseconds>(clock.now - ManualClock::kOrigin).count();
  can::CandumpRecord r;
  r.seconds = us / 1'000'000;
  r.microseconds = static_cast<std::uint32_t>(us % 1'000'000);
  r.interface = "vcan0";
  r.frame = frame;
  return r;
}

TimePoint time_of(const can::CandumpRecord& r) {
  return ManualClock::kOrigin + std::chrono::seconds(r.seconds) + microseconds(r.microseconds);
}

/// Generation: forwards to the real endpoint and records what the master sends and receives.
class RecordingBus final : public can::CanBus {
 public:
  RecordingBus(can::CanBus& inner, const ManualClock& clock) : inner_(inner), clock_(clock) {}
  std::error_code send(const can::CanFrame& frame) noexcept override {
    const auto ec = inner_.send(frame);
    if (!ec) records_.push_back(stamp(clock_, frame));
    return ec;
  }
  std::error_code receive(can::CanFrame& frame, TimePoint deadline) noexcept override {
    const auto ec = inner_.receive(frame, deadline);
    if (!ec) records_.push_back(stamp(clock_, frame));
    return ec;
  }
  can::BusState state() const noexcept override { return inner_.state(); }
  can::BusCounters counters() const noexcept override { return inner_.counters(); }
  const char* name() const noexcept override { return "golden-recorder"; }
  std::vector<can::CandumpRecord>& records() { return records_; }

 private:
  can::CanBus& inner_;
  const ManualClock& clock_;
  std::vector<can::CandumpRecord> records_;
};

/// Replay: the drive side of a log, in the log's order and not before its time; every frame the master
/// sends must be the log's next record. The first difference stops the replay (the bus goes silent).
class ReplayBus final : public can::CanBus {
 public:
  ReplayBus(const std::vector<can::CandumpRecord>& records, const std::string& source, const ManualClock& clock,
            const canopen::CanopenConfig& config)
      : records_(records), source_(source), clock_(clock), config_(config) {}

  std::error_code send(const can::CanFrame& frame) noexcept override {
    if (!mismatch_.empty()) return {};
    const std::string got = can::format_candump_line(stamp(clock_, frame));
    if (next_ == records_.size()) {
      mismatch_ = fmt::format("{}: the log ended, but the master sent {}", source_, got);
    } else if (!sent_by_master(records_[next_].frame, config_)) {
      mismatch_ = fmt::format("{}:{}: the master sent {} where the log has the drive frame {} first", source_,
                              line_of(next_), got, can::format_candump_line(records_[next_]));
    } else if (records_[next_].frame != frame) {
      mismatch_ = fmt::format("{}:{}: the master sent {}, the log has {}", source_, line_of(next_), got,
                              can::format_candump_line(records_[next_]));
    } else if (time_of(records_[next_]) != clock_.now) {
      mismatch_ = fmt::format("{}:{}: the master sent {} at another time than the log's {}", source_, line_of(next_),
                              got, can::format_candump_line(records_[next_]));
    } else {
      ++next_;
      ++master_frames_;
    }
    return {};
  }

  std::error_code receive(can::CanFrame& frame, TimePoint) noexcept override {
    if (mismatch_.empty() && next_ < records_.size() && !sent_by_master(records_[next_].frame, config_) &&
        time_of(records_[next_]) <= clock_.now) {
      frame = records_[next_++].frame;
      return {};
    }
    return std::make_error_code(std::errc::timed_out);
  }
  can::BusState state() const noexcept override { return can::BusState::kErrorActive; }
  can::BusCounters counters() const noexcept override { return {}; }
  const char* name() const noexcept override { return "golden-replay"; }

  const std::string& mismatch() const { return mismatch_; }
  std::size_t consumed() const { return next_; }
  std::size_t master_frames() const { return master_frames_; }
  /// Log line of record i: the golden file has no comments or blank lines.
  static std::size_t line_of(std::size_t i) { return i + 1; }

 private:
  const std::vector<can::CandumpRecord>& records_;
  std::string source_;
  const ManualClock& clock_;
  const canopen::CanopenConfig& config_;
  std::size_t next_ = 0, master_frames_ = 0;
  std::string mismatch_;
};

/// The simulated drives of the golden session: every leg starts at 1.6 m.
sim::SimulationConfig golden_simulation() {
  sim::SimulationConfig s;
  s.initial_length = 1.6;
  return s;
}

}  // namespace

canopen::CanopenConfig golden_config() { return {}; }

bool sent_by_master(const can::CanFrame& frame, const canopen::CanopenConfig& config) {
  const auto cob = canopen::classify_cob_id(frame.id);
  switch (cob.kind) {
    case canopen::CobKind::kNmt:
    case canopen::CobKind::kSync:
    case canopen::CobKind::kRpdo1:
    case canopen::CobKind::kSdoRequest:
      return true;
    case canopen::CobKind::kHeartbeat:
      return cob.node == config.master_node_id;
    default:
      return false;
  }
}

std::string run_golden_session(can::CanBus& bus, ManualClock& clock, const SessionHooks& hooks) {
  const canopen::CanopenConfig config = golden_config();
  canopen::MasterHooks master_hooks;
  master_hooks.now = [&clock] { return clock.now; };
  master_hooks.wait = [&clock, &hooks](TimePoint) {
    clock.now += kWaitStep;
    if (hooks.after_wait) hooks.after_wait();
  };
  try {
    canopen::Master master(bus, config, master_hooks);
    const auto cycle = [&](const LegVector& targets) {
      master.cycle_read(clock.now);
      master.cycle_write(targets, clock.now);
      if (hooks.after_cycle) hooks.after_cycle();
      clock.now += microseconds{config.cycle_us};
    };
    const auto actual = [&] {
      LegVector v;
      for (std::size_t i = 0; i < kLegs; ++i) v[static_cast<Eigen::Index>(i)] = master.drive(i).actual_position;
      return v;
    };
    master.configure();
    master.activate();
    master.request_enable();
    for (int k = 0; k < kEnableCycles && !master.all_enabled(); ++k) cycle(actual());
    if (!master.all_enabled()) return "enable did not complete: " + master.last_error();
    // Every leg moves by (i + 1) mm along a smoothstep: distinct, deterministic targets each cycle.
    const LegVector start = actual();
    for (int k = 1; k <= kMoveCycles; ++k) {
      const double u = static_cast<double>(k) / kMoveCycles;
      const double s = u * u * (3.0 - 2.0 * u);
      LegVector target = start;
      for (Eigen::Index i = 0; i < 6; ++i) target[i] += 0.001 * static_cast<double>(i + 1) * s;
      cycle(target);
    }
    if (master.any_fault()) return "fault during the move: " + master.last_error();
    master.deactivate();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

std::vector<can::CandumpRecord> generate_golden_log() {
  ManualClock clock;
  can::VirtualBus bus("golden");
  auto& master_endpoint = bus.add_endpoint("master");
  auto& drive_endpoint = bus.add_endpoint("drives");
  sim::SimulatedDriveSet drives(drive_endpoint, golden_config(), golden_simulation());
  RecordingBus recorder(master_endpoint, clock);
  drives.power_on(clock.now);
  SessionHooks hooks;
  hooks.after_wait = [&] { drives.step(clock.now); };
  hooks.after_cycle = [&] { drives.step(clock.now); };
  const std::string error = run_golden_session(recorder, clock, hooks);
  if (!error.empty()) throw std::runtime_error("golden session with the simulated drives failed: " + error);
  return std::move(recorder.records());
}

void write_candump_file(const std::string& path, const std::vector<can::CandumpRecord>& records) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing");
  for (const auto& r : records) out << can::format_candump_line(r) << '\n';
  if (!out.flush()) throw std::runtime_error("cannot write '" + path + "'");
}

ReplayResult replay_golden_log(const std::vector<can::CandumpRecord>& records, const std::string& source) {
  ManualClock clock;
  const canopen::CanopenConfig config = golden_config();
  ReplayBus bus(records, source, clock, config);
  ReplayResult result;
  result.session_error = run_golden_session(bus, clock, {});
  result.mismatch = bus.mismatch();
  result.consumed = bus.consumed();
  result.total = records.size();
  result.master_frames = bus.master_frames();
  return result;
}

}  // namespace stewart::test
