// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The simulated drive acts on the drive objects the master writes, as a real CiA 402 drive does:
// 0x6007 on the master's heartbeat loss, 0x1029, 0x605A / 0x605E with their ramps (measured from the
// drive's velocity), the following error window and time-out, the software position limits, the
// velocity caps, and a power loss that brings every object back to its factory value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hal/canopen/emcy.hpp"
#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
using stewart::test::CanopenRig;
using State = cia402::State;
using std::chrono::microseconds;

namespace {
constexpr double kDt = 0.002;

/// Boots, enables and moves every leg at 0.12 m/s for 0.4 s (alternating directions).
LegVector boot_and_move(CanopenRig& rig) {
  rig.boot();
  EXPECT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  LegVector target = base;
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < static_cast<int>(kLegs); ++i) target[i] = base[i] + (i % 2 ? 1 : -1) * 0.12 * k * kDt;
    EXPECT_EQ(rig.cycle(target), CycleResult::kOk) << rig.master().last_error();
  }
  return target;
}

/// What a drive did after the master stopped: states, velocity and position every 2 ms.
struct Trace {
  std::vector<State> state;
  std::vector<double> velocity, position;

  void record(const sim::DriveSnapshot& s) {
    state.push_back(s.state);
    velocity.push_back(s.velocity);
    position.push_back(s.position);
  }

  /// First sample that left operation enabled, or -1.
  int left_operation() const {
    for (std::size_t k = 0; k < state.size(); ++k) {
      if (state[k] != State::kOperationEnabled) return static_cast<int>(k);
    }
    return -1;
  }
  /// Deceleration [m/s^2] of the ramp that starts at sample `from`: the slope of |v| between the sample
  /// after it and the last one still moving (exact for a constant-deceleration ramp).
  double deceleration(int from) const {
    const auto a = static_cast<std::size_t>(from + 1);
    std::size_t b = a;
    for (std::size_t k = a; k < velocity.size() && velocity[k] != 0.0; ++k) b = k;
    if (b <= a + 5) return 0.0;  // too short a ramp to measure
    return (std::abs(velocity[a]) - std::abs(velocity[b])) / (static_cast<double>(b - a) * kDt);
  }
};

/// A config where the drives notice a dead master after 12 ms (master heartbeat every 5 ms), so they are
/// still moving when they react and the ramp can be measured.
CanopenConfig fast_detection() {
  CanopenConfig c = CanopenRig::default_config();
  c.master_heartbeat_ms = 5;
  c.drive_consumer_timeout_ms = 12;
  return c;
}

/// A rig booted from `config` with every drive enabled (`enabled`), and the target of every leg where it
/// stands except `leg`, stepped by `step` [m].
struct SteppedRig {
  SteppedRig(const test::CanopenRigConfig& config, std::size_t leg, double step) : rig(config) {
    rig.boot();
    enabled = rig.enable_all();
    target = rig.actual();
    target[static_cast<Eigen::Index>(leg)] += step;
  }
  CanopenRig rig;
  bool enabled = false;
  LegVector target;
};

/// The master goes silent (kill -9): only the drives run, for `cycles` periods.
Trace kill_master(CanopenRig& rig, std::size_t leg, int cycles) {
  Trace t;
  for (int k = 0; k < cycles; ++k) {
    rig.advance(microseconds{2000});
    t.record(rig.drives().snapshot(leg));
  }
  return t;
}

/// Drive `leg` after the master dies mid-move: a rig from `config`, boot_and_move(), kill_master().
Trace after_master_loss(const test::CanopenRigConfig& config, std::size_t leg, int cycles) {
  CanopenRig rig(config);
  boot_and_move(rig);
  return kill_master(rig, leg, cycles);
}

/// fast_detection() with 0x6007 = quick stop and 0x605A = `option`.
CanopenConfig quick_stop_on_loss(std::int16_t option) {
  CanopenConfig c = fast_detection();
  c.objects.abort_connection = AbortConnection::kQuickStop;
  c.objects.quick_stop_option = option;
  return c;
}
}  // namespace

TEST(SimulatedDriveAbortConnection, NoActionKeepsFollowingTheLastCommand) {
  CanopenConfig c = CanopenRig::default_config();
  c.objects.abort_connection = AbortConnection::kNoAction;
  CanopenRig rig(c);
  const LegVector last = boot_and_move(rig);
  const Trace t = kill_master(rig, 0, 200);
  EXPECT_EQ(t.left_operation(), -1);              // still enabled, 0.4 s after the master died
  // Standing on the last target a SYNC handed it: the RPDO of the master's final cycle waits for the SYNC
  // that would have started the next one (one cycle of latency), so leg 1 stops one step (0.12 m/s x 2 ms,
  // moving down) short of the last target sent.
  EXPECT_NEAR(t.position.back(), last[0] + 0.12 * kDt, 2e-6);
  EXPECT_EQ(rig.drives().snapshot(0).last_error, emcy_code::kHeartbeat);  // the loss is reported all the same
}

TEST(SimulatedDriveAbortConnection, FaultRunsTheFaultReactionOnTheQuickStopRamp) {
  // defaults: 0x6007 fault, 0x605E quick-stop ramp at the leg limit 0.6 m/s^2
  const Trace t = after_master_loss(fast_detection(), 0, 300);
  const int k = t.left_operation();
  ASSERT_GE(k, 0);
  // detection: 0x1016 time-out 12 ms after the last heartbeat (sent every 5 ms)
  EXPECT_GE((k + 1) * kDt, 0.007);
  EXPECT_LE((k + 1) * kDt, 0.014);
  EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kFaultReactionActive);
  EXPECT_NEAR(t.deceleration(k), 0.6, 0.02);
  EXPECT_EQ(t.state.back(), State::kFault);
  EXPECT_EQ(t.velocity.back(), 0.0);
  const double v0 = std::abs(t.velocity[static_cast<std::size_t>(k)]);
  const double distance = std::abs(t.position.back() - t.position[static_cast<std::size_t>(k)]);
  EXPECT_NEAR(distance, v0 * v0 / (2 * 0.6), 0.002);  // v^2 / 2a
  std::printf("0x6007 = 1: detected after %.0f ms, stopped from %.3f m/s in %.1f mm\n", k * kDt * 1e3, v0,
              distance * 1e3);
}

namespace {
double ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }
}  // namespace

// The drive-side record of a dead master (what stewart-drivesim's `stops` prints): detection after the
// 0x1016 time-out, the stop on the 0x6085 ramp from the velocity at detection, the state at rest.
TEST(SimulatedDriveHeartbeatLoss, RecordsDetectionAndTheStopOnTheQuickStopRamp) {
  CanopenRig rig(fast_detection());  // heartbeat 5 ms, consumer 12 ms; 0x6007 fault, 0x605E quick-stop ramp
  boot_and_move(rig);
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_FALSE(rig.drives().snapshot(i).heartbeat_loss.detected);
  kill_master(rig, 0, 300);
  constexpr double a = 0.6;  // [m/s^2] 0x6085: the leg acceleration limit
  double stop_lo = 1e9, stop_hi = 0, dist_lo = 1e9, dist_hi = 0;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    const sim::HeartbeatLoss& h = s.heartbeat_loss;
    ASSERT_TRUE(h.detected) << "leg " << i;
    EXPECT_EQ(h.abort_connection, 1);
    EXPECT_EQ(h.consumer_timeout_ms, 12);
    // More than the time-out after the last heartbeat, within one 2 ms step of the drives' clock.
    EXPECT_GT(ms(h.detected_at - h.last_heartbeat), 12.0) << "leg " << i;
    EXPECT_LE(ms(h.detected_at - h.last_heartbeat), 14.0) << "leg " << i;
    const double v = std::abs(h.velocity_at_detection);
    EXPECT_GT(v, 0.05) << "leg " << i << " is still moving when it detects the loss";
    ASSERT_TRUE(h.at_rest) << "leg " << i;
    EXPECT_EQ(h.rest_state, State::kFault) << "leg " << i;
    EXPECT_EQ(s.state, State::kFault);
    // On the ramp: v / a to rest, v^2 / 2a far (one 2 ms step of resolution).
    const double stop = ms(h.rest_at - h.detected_at) * 1e-3;
    const double distance = std::abs(h.rest_position - h.position_at_detection);
    EXPECT_NEAR(stop, v / a, 2 * kDt) << "leg " << i;
    EXPECT_NEAR(distance, v * v / (2 * a), v * 2 * kDt) << "leg " << i;
    EXPECT_NEAR(h.rest_position, s.position, 1e-9);
    stop_lo = std::min(stop_lo, stop);
    stop_hi = std::max(stop_hi, stop);
    dist_lo = std::min(dist_lo, distance);
    dist_hi = std::max(dist_hi, distance);
  }
  // Every leg moved at 0.12 m/s: the same ramp gives the same stop, within two steps.
  EXPECT_LE(stop_hi - stop_lo, 2 * kDt + 1e-9);
  std::printf("heartbeat loss, six legs from 0.12 m/s: stop %.0f-%.0f ms, %.1f-%.1f mm after the detection\n",
              stop_lo * 1e3, stop_hi * 1e3, dist_lo * 1e3, dist_hi * 1e3);
  // The record stays until a power-on.
  rig.drives().power_off(0);
  rig.drives().power_on(0, rig.now());
  EXPECT_FALSE(rig.drives().snapshot(0).heartbeat_loss.detected);
  EXPECT_TRUE(rig.drives().snapshot(1).heartbeat_loss.detected);
}

// With a consumer time-out longer than the servo needs to settle on the last target (500 ms here; the
// vcan rig's is 2 s), the drive stands before it notices: the standstill began before the detection, and
// the ramp has nothing left to stop. Settling from 0.12 m/s takes the servo's own braking at its
// hardware acceleration (1 m/s^2, above the 0.6 m/s^2 of 0x6085): at the default 100 ms time-out the drive
// still moves at about 0.03 m/s when it detects. 0x6007 = 0 leaves it in operation enabled.
TEST(SimulatedDriveHeartbeatLoss, ADriveHoldingItsLastTargetIsAtRestBeforeItDetects) {
  for (const auto option : {AbortConnection::kFault, AbortConnection::kNoAction}) {
    CanopenConfig c = CanopenRig::default_config();
    c.objects.abort_connection = option;
    c.drive_consumer_timeout_ms = 500;
    CanopenRig rig(c);
    boot_and_move(rig);
    kill_master(rig, 0, 400);
    const auto s = rig.drives().snapshot(3);
    const sim::HeartbeatLoss& h = s.heartbeat_loss;
    ASSERT_TRUE(h.detected && h.at_rest);
    EXPECT_GT(ms(h.detected_at - h.last_heartbeat), 500.0);
    EXPECT_LE(ms(h.detected_at - h.last_heartbeat), 502.0);
    EXPECT_LT(h.rest_at, h.detected_at);
    EXPECT_GT(ms(h.rest_at - h.last_heartbeat), 0.0);
    std::printf("0x6007 = %d, holding the last target: at rest %.0f ms after the last heartbeat, %.1f mm from there\n",
                static_cast<int>(option), ms(h.rest_at - h.last_heartbeat),
                1e3 * std::abs(h.rest_position - h.position_at_heartbeat));
    EXPECT_LT(std::abs(h.velocity_at_detection), 1e-4);
    EXPECT_GT(std::abs(h.velocity_at_heartbeat), 0.05);
    EXPECT_EQ(h.rest_state, option == AbortConnection::kFault ? State::kFault : State::kOperationEnabled);
  }
}

TEST(SimulatedDriveAbortConnection, DisableVoltageStopsOnTheBrakeAtOnce) {
  CanopenConfig c = fast_detection();
  c.objects.abort_connection = AbortConnection::kDisableVoltage;
  const Trace t = after_master_loss(c, 0, 100);
  const int k = t.left_operation();
  ASSERT_GE(k, 0);
  EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kSwitchOnDisabled);
  EXPECT_EQ(t.velocity[static_cast<std::size_t>(k)], 0.0);
  EXPECT_EQ(t.position.back(), t.position[static_cast<std::size_t>(k)]);
}

TEST(SimulatedDriveAbortConnection, QuickStopUsesTheQuickStopOption) {
  struct Case {
    std::int16_t option;
    double deceleration;
    State end;
  };
  for (const Case& q : {Case{6, 0.6, State::kQuickStopActive}, Case{2, 0.6, State::kSwitchOnDisabled},
                        Case{5, 0.3, State::kQuickStopActive}, Case{1, 0.3, State::kSwitchOnDisabled}}) {
    const Trace t = after_master_loss(quick_stop_on_loss(q.option), 1, 400);
    const int k = t.left_operation();
    ASSERT_GE(k, 0) << q.option;
    EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kQuickStopActive) << q.option;
    EXPECT_NEAR(t.deceleration(k), q.deceleration, 0.02) << q.option;
    EXPECT_EQ(t.state.back(), q.end) << q.option;
    EXPECT_EQ(t.velocity.back(), 0.0) << q.option;
    EXPECT_EQ(t.position.back(), t.position[t.position.size() - 20]) << q.option;  // holding still
  }
  // 0: no ramp at all
  const Trace t = after_master_loss(quick_stop_on_loss(0), 1, 100);
  const int k = t.left_operation();
  ASSERT_GE(k, 0);
  EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kSwitchOnDisabled);
  EXPECT_EQ(t.velocity[static_cast<std::size_t>(k)], 0.0);
}

TEST(SimulatedDriveErrorBehaviour, NmtStateAfterTheHeartbeatLoss) {
  for (const auto& [behaviour, nmt] : {std::pair{ErrorBehaviour::kPreOperational, NmtState::kPreOperational},
                                       std::pair{ErrorBehaviour::kNoChange, NmtState::kOperational},
                                       std::pair{ErrorBehaviour::kStopped, NmtState::kStopped}}) {
    CanopenConfig c = CanopenRig::default_config();
    c.objects.error_behaviour = behaviour;
    CanopenRig rig(c);
    boot_and_move(rig);
    kill_master(rig, 0, 100);
    EXPECT_EQ(rig.drives().snapshot(0).nmt, nmt) << static_cast<int>(behaviour);
  }
}

TEST(SimulatedDriveFaultReaction, OptionPicksTheRamp) {
  for (const auto& [option, deceleration] : {std::pair<std::int16_t, double>{2, 0.6}, {1, 0.3}, {0, 0.0}}) {
    CanopenConfig c = CanopenRig::default_config();
    c.objects.fault_reaction_option = option;
    CanopenRig rig(c);
    const LegVector last = boot_and_move(rig);
    rig.drives().fault_now(3, 0x2310);
    Trace t;
    for (int k = 0; k < 300; ++k) {
      rig.cycle(last);  // the master keeps running and holding the last target
      t.record(rig.drives().snapshot(3));
    }
    const int k = t.left_operation();
    ASSERT_GE(k, 0);
    if (option == 0) {
      EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kFault);
      EXPECT_EQ(t.velocity[static_cast<std::size_t>(k)], 0.0);
    } else {
      EXPECT_EQ(t.state[static_cast<std::size_t>(k)], State::kFaultReactionActive);
      EXPECT_NEAR(t.deceleration(k), deceleration, 0.02) << option;
    }
    EXPECT_EQ(t.state.back(), State::kFault);
    EXPECT_EQ(rig.master().drive(3).failure.kind, FailureKind::kEmcy);
  }
}

TEST(SimulatedDriveFollowingError, WindowAndTimeOut) {
  CanopenConfig c = CanopenRig::default_config();
  c.objects.following_error_window = 0.005;
  c.objects.following_error_timeout_ms = 100;
  {
    // a 6 mm step: above the 5 mm window for about 45 ms (1 mm at the drive's 1 m/s^2), less than 100 ms
    SteppedRig s(c, 0, 0.006);
    ASSERT_TRUE(s.enabled);
    for (int k = 0; k < 150; ++k) s.rig.cycle(s.target);
    EXPECT_FALSE(s.rig.master().any_fault()) << s.rig.master().last_error();
    EXPECT_NEAR(s.rig.drives().snapshot(0).position, s.target[0], 1e-5);
  }
  {
    // a 10 cm step with a 40 ms time-out: fault 40 ms after the step, EMCY 0x8611, statusword bit 13
    c.objects.following_error_timeout_ms = 40;
    SteppedRig s(c, 0, 0.1);
    ASSERT_TRUE(s.enabled);
    CanopenRig& rig = s.rig;
    int faulted = -1;
    for (int k = 0; k < 100 && faulted < 0; ++k) {
      rig.cycle(s.target);
      if (rig.drives().snapshot(0).state != State::kOperationEnabled) faulted = k;
    }
    ASSERT_GE(faulted, 0);
    // the step is applied at the SYNC of cycle 0 and counted from the first period it is followed
    EXPECT_GE((faulted + 1) * kDt, 0.040 - 1e-9);
    EXPECT_LE((faulted + 1) * kDt, 0.042 + 1e-9);
    for (int k = 0; k < 3; ++k) rig.cycle(s.target);
    EXPECT_EQ(rig.drives().snapshot(0).last_error, emcy_code::kFollowingError);
    EXPECT_NE(rig.master().drive(0).statusword & cia402::statusword::kFollowingError, 0);
    EXPECT_EQ(rig.master().drive(0).failure.code, emcy_code::kFollowingError);
  }
  {
    // time-out 0: the 6 mm step faults at once
    c.objects.following_error_timeout_ms = 0;
    SteppedRig s(c, 0, 0.006);
    ASSERT_TRUE(s.enabled);
    for (int k = 0; k < 3; ++k) s.rig.cycle(s.target);
    EXPECT_EQ(s.rig.drives().snapshot(0).last_error, emcy_code::kFollowingError);
  }
}

TEST(SimulatedDriveLimits, SoftwarePositionLimitClampsAndSetsBit11) {
  SteppedRig stepped(CanopenRig::default_config(), 2, 0.0);
  ASSERT_TRUE(stepped.enabled);
  CanopenRig& rig = stepped.rig;
  const double max = rig.config().limits.stroke_max - rig.config().objects.position_limit_margin;
  // walk leg 2 to 5 mm beyond the software limit at 0.1 m/s
  LegVector& target = stepped.target;
  const double start = target[2];
  const int steps = static_cast<int>((max + 0.005 - start) / (0.1 * kDt)) + 1;
  for (int k = 0; k < steps + 150; ++k) {
    target[2] = std::min(start + 0.1 * kDt * k, max + 0.005);
    rig.cycle(target);
  }
  const auto s = rig.drives().snapshot(2);
  const double count = 1.0 / rig.config().drives[2].units.counts_per_metre();
  EXPECT_NEAR(s.position, max, 2 * count);
  EXPECT_TRUE(s.internal_limit);
  EXPECT_NE(rig.master().drive(2).statusword & (1u << 11), 0);
  EXPECT_EQ(s.state, State::kOperationEnabled);
  // back inside: the bit clears
  target[2] = max - 0.001;
  for (int k = 0; k < 100; ++k) rig.cycle(target);
  EXPECT_FALSE(rig.drives().snapshot(2).internal_limit);
  EXPECT_EQ(rig.master().drive(2).statusword & (1u << 11), 0);
  EXPECT_NEAR(rig.drives().snapshot(2).position, max - 0.001, 2 * count);
}

TEST(SimulatedDriveLimits, MaxVelocityCapsTheDrive) {
  CanopenConfig c = CanopenRig::default_config();
  c.limits.velocity = 0.05;
  c.objects.max_velocity = 0.06;  // 0x607F and 0x6080 below the hardware's 0.25 m/s
  c.objects.following_error_window = 0.5;
  SteppedRig s(c, 5, 0.03);
  ASSERT_TRUE(s.enabled);
  double fastest = 0;
  for (int k = 0; k < 400; ++k) {
    s.rig.cycle(s.target);
    fastest = std::max(fastest, std::abs(s.rig.drives().snapshot(5).velocity));
  }
  EXPECT_LE(fastest, 0.06 + 1e-9);
  EXPECT_GE(fastest, 0.0599);
  EXPECT_NEAR(s.rig.drives().snapshot(5).position, s.target[5], 1e-5);
}

TEST(SimulatedDrivePower, PowerLossLosesTheConfigurationAndTheRebootAnnouncesItself) {
  CanopenConfig c = CanopenRig::default_config();
  c.objects.abort_connection = AbortConnection::kQuickStop;
  CanopenRig rig(c);
  const LegVector last = boot_and_move(rig);
  const double before = rig.drives().snapshot(2).position;
  rig.drives().power_off(2);
  for (int k = 0; k < 100; ++k) rig.cycle(last);
  auto s = rig.drives().snapshot(2);
  EXPECT_FALSE(s.powered);
  EXPECT_EQ(s.velocity, 0.0);  // the brake holds it
  EXPECT_NEAR(s.position, before, 0.12 * kDt);
  EXPECT_TRUE(rig.master().drive(2).failure) << "the master noticed the drive is gone";
  // power back: boot-up message, every object at its factory value
  auto& tester = rig.bus().add_endpoint("tester");
  rig.drives().power_on(2, rig.now());
  can::CanFrame f;
  bool boot_up = false;
  while (!tester.receive(f, {})) boot_up = boot_up || (f.id == 0x703 && f.dlc == 1 && f.data[0] == 0);
  EXPECT_TRUE(boot_up);
  s = rig.drives().snapshot(2);
  EXPECT_EQ(s.objects.abort_connection, 1);  // factory, not the configured 3
  EXPECT_EQ(s.mode, 0);
  EXPECT_EQ(s.nmt, NmtState::kPreOperational);
  // a full configuration brings the configured values back
  rig.master().configure();
  rig.master().activate();
  EXPECT_EQ(rig.drives().snapshot(2).objects.abort_connection, 3);
  EXPECT_EQ(rig.drives().snapshot(2).mode, cia402::kModeCsp);
}
