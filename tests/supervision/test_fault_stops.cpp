// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Property test of the daemon's fault classes: random fault injections (kind, drive, time) during
// random moves, the controller and the virtual backend (CANopen master + six simulated drives on the
// in-process bus) stepped on a manual 2 ms clock. From the recorded commands and feedback it checks:
//  - each fault ends as its class says (path stop: disabled at rest, fault latched with its reason and
//    drive; quick stop: all six in quick stop);
//  - on a path stop the commanded pose stays on the move's line and never goes back along it, and the
//    commanded legs stay within the stroke, the velocity and the acceleration limits (finite
//    differences of the commands), and the legs are on their command when disabled;
//  - on a quick stop all six drives stop on the same ramp: each leg's deceleration stays within the
//    configured quick-stop deceleration, and the spread of the stop times and distances is printed.
//   test_fault_stops --count=N --seed=S
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "daemon/controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/rig_model.hpp"
#include "hal/backends/virtual_hal.hpp"
#include "support/property_args.hpp"

namespace stewart::daemon {
namespace {

using Clock = std::chrono::steady_clock;

struct Bench {  // the rig model is built once (the workspace map takes a while)
  DeploymentConfig config =
      load_deployment_config(std::string(STEWART_SOURCE_DIR) + "/config/stewartd-virtual.yaml");
  DeploymentModel model{config};
};
Bench& bench() {
  static Bench b;
  return b;
}

enum class Kind {
  kDriveFault,
  kEmcyWarning,
  kEmcyError,
  kFeedbackLate,
  kReboot,
  kFollowingError,
  kShutdown,
  kOverruns,
  kCount
};
const char* name(Kind k) {
  static const char* names[] = {"drive_fault", "emcy_warning",    "emcy_error", "feedback_late",
                                "reboot",      "following_error", "shutdown",   "overruns"};
  return names[static_cast<int>(k)];
}
bool keeps_path(Kind k) {
  return k == Kind::kEmcyWarning || k == Kind::kFeedbackLate || k == Kind::kShutdown || k == Kind::kOverruns;
}

struct Row {
  Telemetry t;
};

struct Session {
  Bench& b = bench();
  hal::VirtualHal hal{b.config.canopen, b.config.simulation};
  CommandQueue commands;
  AckQueue acks;
  Seqlock<Telemetry> telemetry;
  RtLog log;
  Recorder recorder;
  std::unique_ptr<Controller> controller;
  LoopTiming timing;
  Clock::time_point clock = Clock::now();
  std::vector<Row> rows;

  Session() {
    hal.set_supervision(b.config.supervision, b.config.daemon.period);
    hal.set_cycle_clock([this] { return clock; });
    EXPECT_EQ(hal.configure(), hal::Result::kOk) << hal.last_error();
    EXPECT_EQ(hal.activate(), hal::Result::kOk) << hal.last_error();
    clock = Clock::now();
    ControllerSettings s;
    s.period = b.config.daemon.period;
    s.neutral_pose = b.config.rig.geometry.neutral_pose;
    s.overrun_cycles = b.config.supervision.overrun_cycles;
    controller =
        std::make_unique<Controller>(s, hal, *b.model.planner, commands, acks, telemetry, log, recorder);
    timing.period_ns = 2'000'000;
    timing.started_ns = clock.time_since_epoch().count();
  }
  ~Session() { hal.deactivate(); }

  const Telemetry& t() const { return controller->telemetry(); }
  void cycle() {
    clock += std::chrono::microseconds{2000};
    controller->cycle(clock.time_since_epoch().count(), timing);
    ++timing.cycles;
    rows.push_back({t()});
    LoopAck a;
    while (acks.try_pop(a)) {
    }
    log.drain();
  }
  void push(LoopCommand c) { ASSERT_TRUE(commands.try_push(c)); }
};

Pose pose_of(const Telemetry& t) {
  Pose p;
  for (int i = 0; i < 6; ++i) p[i] = t.pose[static_cast<std::size_t>(i)];
  return p;
}

/// Distance of `p` from the segment start->end in pose space, and its position along it (0..1).
double off_line(const Pose& p, const Pose& start, const Pose& end, double& along) {
  const Pose d = end - start;
  along = d.squaredNorm() > 0 ? (p - start).dot(d) / d.squaredNorm() : 0.0;
  return (p - start - along * d).norm();
}

TEST(FaultStops, EachFaultClassEndsAsSpecified) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  const LegLimits limits = bench().config.rig.geometry.limits;
  const double qs_decel =
      bench().config.simulation.servo.max_acceleration;  // the drives' quick-stop ramp
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> spreads_t, spreads_d;
  for (std::uint64_t n = 0; n < args.count; ++n) {
    const Kind kind = static_cast<Kind>(rng() % static_cast<unsigned>(Kind::kCount));
    const std::size_t drive = rng() % kLegs;
    const int fault_at = 50 + static_cast<int>(rng() % 400);  // cycles into the move
    SCOPED_TRACE(::testing::Message() << "case " << n << " seed " << args.seed << ": " << name(kind)
                                      << " on drive " << drive << " at cycle " << fault_at);
    Session s;
    LoopCommand enable;
    enable.kind = LoopCommand::Kind::kEnable;
    s.push(enable);
    for (int i = 0; i < 200 && s.t().power != PowerState::kEnabled; ++i) s.cycle();
    ASSERT_EQ(s.t().power, PowerState::kEnabled) << to_string(s.t().fault) << ": " << s.hal.last_error();

    // A random move from rest (a line in pose space), a little faster or slower.
    const Pose start = pose_of(s.t());
    Pose target = bench().config.rig.geometry.neutral_pose;
    for (int i = 0; i < 3; ++i) target[i] += (unit(rng) - 0.5) * 0.12;
    for (int i = 3; i < 6; ++i) target[i] += (unit(rng) - 0.5) * 0.08;
    auto checked =
        bench().model.planner->validate_move({target, unit(rng) < 0.5 ? 0.0 : 1.0 + unit(rng), 7}, start);
    ASSERT_TRUE(checked.ok()) << checked.reason;
    LoopCommand move;
    move.kind = LoopCommand::Kind::kMove;
    move.move = checked.value;
    s.push(move);
    s.rows.clear();
    for (int i = 0; i < fault_at; ++i) s.cycle();

    auto& drives = s.hal.drives();
    auto* bus = s.hal.virtual_bus();
    ASSERT_NE(bus, nullptr);
    const std::size_t fault_row = s.rows.size();
    std::uint64_t overruns_left = 0;
    switch (kind) {
      case Kind::kDriveFault:
        drives.fault_now(drive, 0x2310);
        break;
      case Kind::kEmcyWarning:
        drives.warn_now(drive, 0x8120);
        break;
      case Kind::kEmcyError:
        drives.warn_now(drive, 0x4310);
        break;  // drive temperature: an error by default
      case Kind::kFeedbackLate:
        bus->faults().drop_matching(0x181 + static_cast<std::uint32_t>(drive), 0x7FF);
        break;
      case Kind::kReboot:
        drives.power_cycle(drive, s.clock);
        break;
      case Kind::kFollowingError:
        bus->faults().drop_matching(0x201 + static_cast<std::uint32_t>(drive), 0x7FF);
        break;
      case Kind::kShutdown:
        s.controller->request_shutdown();
        break;
      case Kind::kOverruns:
        overruns_left = bench().config.supervision.overrun_cycles;
        break;
      case Kind::kCount:
        break;
    }
    int quick_since = -1;
    for (int i = 0; i < 3000; ++i) {
      if (overruns_left > 0) {
        ++s.timing.overruns;
        --overruns_left;
      }
      s.cycle();
      const auto& t = s.t();
      if (t.power == PowerState::kQuickStop && quick_since < 0) quick_since = i;
      const bool quick_done = quick_since >= 0 && i - quick_since > 300;  // 0.6 s of braking on the ramp
      if (kind == Kind::kShutdown ? t.finished : (t.power == PowerState::kDisabled || quick_done)) break;
    }
    const Telemetry& end = s.t();

    if (kind == Kind::kFollowingError && end.fault == FaultReason::kNone) {
      // The move ended before the drive fell behind by the limit: nothing to judge.
      continue;
    }
    if (keeps_path(kind)) {
      if (kind == Kind::kShutdown) {
        EXPECT_TRUE(end.finished);
        EXPECT_EQ(end.fault, FaultReason::kNone);
      } else {
        EXPECT_EQ(end.fault_stop, hal::StopClass::kPathStop) << to_string(end.fault);
        EXPECT_EQ(end.fault, kind == Kind::kEmcyWarning    ? FaultReason::kEmcyWarning
                             : kind == Kind::kFeedbackLate ? FaultReason::kDriveLost
                                                           : FaultReason::kOverruns);
        if (kind != Kind::kOverruns) {
          EXPECT_EQ(end.fault_drive, static_cast<int>(drive));
        }
      }
      EXPECT_EQ(end.power, PowerState::kDisabled) << to_string(end.power);
      // The pose never leaves the line and never goes back; legs within the limits by finite differences.
      double last_along = -1.0;
      const double dt = 0.002;
      for (std::size_t r = 0; r < s.rows.size(); ++r) {
        const Telemetry& t = s.rows[r].t;
        if (t.planner_status == planner::Status::kNotReset) break;  // disabled: the planner is off
        double along = 0.0;
        ASSERT_LT(off_line(pose_of(t), start, target, along), 1e-6) << "row " << r;
        ASSERT_GE(along, last_along - 1e-9) << "row " << r;
        last_along = along;
        for (std::size_t i = 0; i < kLegs; ++i) {
          ASSERT_GE(t.legs[i], limits.stroke_min) << "row " << r;
          ASSERT_LE(t.legs[i], limits.stroke_max) << "row " << r;
          if (r >= 1) {
            const double v = (t.legs[i] - s.rows[r - 1].t.legs[i]) / dt;
            ASSERT_LE(std::abs(v), limits.velocity * (1 + 1e-6) + 1e-9) << "leg " << i << " row " << r;
          }
          if (r >= 2) {
            const double a = (t.legs[i] - 2 * s.rows[r - 1].t.legs[i] + s.rows[r - 2].t.legs[i]) / (dt * dt);
            ASSERT_LE(std::abs(a), limits.acceleration * (1 + 1e-3) + 1e-6) << "leg " << i << " row " << r;
          }
        }
      }
      // Disabled on the command: every leg within the settle tolerance of its command (but the one whose
      // feedback stopped: its last TPDO is old).
      for (std::size_t i = 0; i < kLegs; ++i) {
        if (kind == Kind::kFeedbackLate && i == drive) continue;
        EXPECT_NEAR(end.actual[i], end.legs[i], 1e-4) << "leg " << i;
      }
      EXPECT_EQ(end.settle_timeouts, 0u);
    } else {
      EXPECT_EQ(end.fault_stop, hal::StopClass::kQuickStop) << to_string(end.fault);
      EXPECT_EQ(end.power, PowerState::kQuickStop);
      const FaultReason want = kind == Kind::kReboot           ? FaultReason::kDriveRebooted
                               : kind == Kind::kFollowingError ? FaultReason::kFollowingError
                                                               : FaultReason::kDriveFault;
      EXPECT_EQ(end.fault, want);
      EXPECT_EQ(end.fault_drive, static_cast<int>(drive));
      // All six stop on the same ramp: per leg, the stop time and distance from the fault, and the
      // deceleration of the actual position by finite differences (skip the rebooted drive: its power
      // stage went off with the power, it stands at once).
      // The stop runs from the cycle the fault was latched (detection may take a while: a following error
      // needs its limit and time).
      std::size_t latch_row = fault_row;
      while (latch_row + 1 < s.rows.size() && s.rows[latch_row].t.fault == FaultReason::kNone) ++latch_row;
      ASSERT_GE(latch_row, 1u);
      double t_min = 1e9, t_max = 0, d_min = 1e9, d_max = 0, peak_decel = 0, v_fastest = 0;
      for (std::size_t i = 0; i < kLegs; ++i) {
        if (kind == Kind::kReboot && i == drive) continue;
        const double x0 = s.rows[latch_row].t.actual[i];
        std::size_t stop_row = s.rows.size() - 1;
        for (std::size_t r = latch_row + 2; r < s.rows.size(); ++r) {
          const double v = (s.rows[r].t.actual[i] - s.rows[r - 1].t.actual[i]) / 0.002;
          if (std::abs(v) < 1e-4) {
            stop_row = r;
            break;
          }
        }
        for (std::size_t r = latch_row + 2; r <= stop_row; ++r) {
          const double a =
              (s.rows[r].t.actual[i] - 2 * s.rows[r - 1].t.actual[i] + s.rows[r - 2].t.actual[i]) /
              (0.002 * 0.002);
          EXPECT_LE(std::abs(a), qs_decel * 1.05 + 0.05) << "leg " << i << " row " << r;
          peak_decel = std::max(peak_decel, std::abs(a));
        }
        v_fastest = std::max(
            v_fastest, std::abs(s.rows[latch_row].t.actual[i] - s.rows[latch_row - 1].t.actual[i]) / 0.002);
        const double stop_t = static_cast<double>(stop_row - latch_row) * 0.002;
        const double dist = std::abs(s.rows[stop_row].t.actual[i] - x0);
        t_min = std::min(t_min, stop_t);
        t_max = std::max(t_max, stop_t);
        d_min = std::min(d_min, dist);
        d_max = std::max(d_max, dist);
      }
      // A leg that was moving brakes on the ramp, not harder and not by coasting.
      if (v_fastest > 0.03) {
        EXPECT_GT(peak_decel, 0.5 * qs_decel) << "fastest leg " << v_fastest << " m/s";
      }
      spreads_t.push_back(t_max - t_min);
      spreads_d.push_back(d_max - d_min);
      std::printf(
          "case %llu %s drive %zu: detected after %.1f ms, stop time %.1f..%.1f ms, distance %.2f..%.2f mm, "
          "fastest leg %.3f m/s\n",
          static_cast<unsigned long long>(n), name(kind), drive,
          static_cast<double>(latch_row - fault_row) * 2.0, t_min * 1e3, t_max * 1e3, d_min * 1e3,
          d_max * 1e3, v_fastest);
    }
    if (::testing::Test::HasFatalFailure()) return;
  }
  if (!spreads_t.empty()) {
    std::printf("quick stops: %zu, worst spread of stop times %.1f ms, of distances %.2f mm\n",
                spreads_t.size(), *std::max_element(spreads_t.begin(), spreads_t.end()) * 1e3,
                *std::max_element(spreads_d.begin(), spreads_d.end()) * 1e3);
  }
}

}  // namespace
}  // namespace stewart::daemon

STEWART_PROPERTY_MAIN()
