// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The simulated drive's set-point extrapolation (vendor object 0x2003, written by the master from the
// config's `sdo:` list): when the set-points stop, a drive that extrapolates keeps moving at the speed
// of the last two set-points for up to 0x2003 ms. A dead master then finds the drives still moving
// when their 0x1016 time-out fires, and their stop runs on the configured 0x6085 ramp (v / a, v^2 / 2a);
// a drive with 0x2003 = 0 (the factory value) holds its last target at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
using stewart::test::CanopenRig;

namespace {
constexpr double kDt = 0.002;    // [s] the cycle period
constexpr std::chrono::microseconds kPeriod{2000};
constexpr double kSpeed = 0.12;  // [m/s] of every leg when the master dies
constexpr double kRamp = 0.6;    // [m/s^2] 0x6085 of the default config: the leg acceleration limit

double ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

/// The default rig with 0x2003 = `extrapolation_ms` in the common sdo list and a `consumer_ms` time-out
/// (master heartbeat every 10 ms).
CanopenConfig extrapolating(std::uint16_t extrapolation_ms, std::uint16_t consumer_ms = 100) {
  CanopenConfig c = CanopenRig::default_config();
  c.master_heartbeat_ms = 10;
  c.drive_consumer_timeout_ms = consumer_ms;
  SdoWrite w;
  w.index = 0x2003;
  w.type = SdoType::kU16;
  w.bytes = {static_cast<std::uint8_t>(extrapolation_ms & 0xFF), static_cast<std::uint8_t>(extrapolation_ms >> 8)};
  w.text = std::to_string(extrapolation_ms);
  w.source = "test";
  c.sdo.push_back(w);
  return c;
}

/// Boots and enables, then accelerates every leg from rest at kRamp (alternating directions) and cruises
/// at kSpeed for 0.2 s; returns the last targets sent.
LegVector boot_and_accelerate(CanopenRig& rig) {
  rig.boot();
  EXPECT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  LegVector target = base;
  double travelled = 0.0, speed = 0.0;
  for (int cruise = 0; cruise < 100;) {
    speed = std::min(kSpeed, speed + kRamp * kDt);
    if (speed == kSpeed) ++cruise;
    travelled += speed * kDt;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(kLegs); ++i) target[i] = base[i] + (i % 2 ? travelled : -travelled);
    EXPECT_EQ(rig.cycle(target), CycleResult::kOk) << rig.master().last_error();
  }
  return target;
}
}  // namespace

TEST(SimulatedDriveSetpointExtrapolation, TheMasterWritesAndVerifiesIt) {
  CanopenRig rig(extrapolating(250));
  rig.boot();
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_EQ(rig.drives().snapshot(i).objects.setpoint_extrapolation_ms, 250);
  // The factory value of a drive that nobody configured: hold the last target.
  CanopenRig plain(CanopenRig::default_config());
  plain.boot();
  EXPECT_EQ(plain.drives().snapshot(0).objects.setpoint_extrapolation_ms, 0);
}

// A dead master: the drives extrapolate past the 100 ms time-out (limit 500 ms), so each detects the loss
// at full speed and stops on the 0x6085 ramp.
TEST(SimulatedDriveSetpointExtrapolation, ADeadMasterFindsTheDrivesMovingAndTheyStopOnTheQuickStopRamp) {
  CanopenRig rig(extrapolating(500));
  const LegVector last = boot_and_accelerate(rig);
  for (int k = 0; k < 500; ++k) rig.advance(kPeriod);  // the master is silent: 1 s
  double stop_lo = 1e9, stop_hi = 0, dist_lo = 1e9, dist_hi = 0;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    const sim::HeartbeatLoss& h = s.heartbeat_loss;
    ASSERT_TRUE(h.detected && h.at_rest) << "leg " << i;
    EXPECT_GT(ms(h.detected_at - h.last_heartbeat), 100.0);
    EXPECT_LE(ms(h.detected_at - h.last_heartbeat), 102.0);
    // Still at the set-point speed (the servo tracks a ramp of constant speed without error in velocity).
    EXPECT_NEAR(std::abs(h.velocity_at_detection), kSpeed, 0.002) << "leg " << i;
    // Past the last target by the extrapolated distance, less the position loop's lag behind a ramp
    // (2 zeta v / omega): the last heartbeat came 0-10 ms before the last set-point, the detection
    // 100-102 ms after the heartbeat.
    const sim::SimulatedDriveParams params = sim::drive_params(rig.config(), rig.simulation(), i);
    const double lag = 2 * params.servo.damping * kSpeed / params.servo.natural_frequency;
    const double beyond = (i % 2 ? 1 : -1) * (h.position_at_detection - last[static_cast<Eigen::Index>(i)]);
    EXPECT_GT(beyond, kSpeed * 0.088 - lag) << "leg " << i;
    EXPECT_LT(beyond, kSpeed * 0.104 - lag) << "leg " << i;
    // On the 0x6085 ramp from there: v / a and v^2 / 2a (one 2 ms step of resolution).
    const double v = std::abs(h.velocity_at_detection);
    const double stop = ms(h.rest_at - h.detected_at) * 1e-3;
    const double distance = std::abs(h.rest_position - h.position_at_detection);
    EXPECT_NEAR(stop, v / kRamp, 2 * kDt) << "leg " << i;
    EXPECT_NEAR(distance, v * v / (2 * kRamp), v * 2 * kDt) << "leg " << i;
    EXPECT_EQ(h.rest_state, cia402::State::kFault);
    stop_lo = std::min(stop_lo, stop);
    stop_hi = std::max(stop_hi, stop);
    dist_lo = std::min(dist_lo, distance);
    dist_hi = std::max(dist_hi, distance);
  }
  std::printf("0x2003 = 500 ms, consumer 100 ms, six legs at %.2f m/s: stop %.0f-%.0f ms, %.2f-%.2f mm after the "
              "detection (v/a %.0f ms, v^2/2a %.2f mm)\n",
              kSpeed, stop_lo * 1e3, stop_hi * 1e3, dist_lo * 1e3, dist_hi * 1e3, 1e3 * kSpeed / kRamp,
              1e3 * kSpeed * kSpeed / (2 * kRamp));
}

// The extrapolation ends after 0x2003 ms: 40 ms here, well before the 500 ms time-out. The drive then
// holds where the extrapolation ended (its demand stops there), stands before it detects the loss, and
// the ramp has nothing left to stop. (Its position loop, braking at the hardware's 1 m/s^2, overshoots
// the demand by about 2.5 mm and settles back on it within 0.3 s.)
TEST(SimulatedDriveSetpointExtrapolation, AShortExtrapolationEndsAndTheDriveHoldsBeforeItDetects) {
  CanopenRig rig(extrapolating(40, 500));
  const LegVector last = boot_and_accelerate(rig);
  for (int k = 0; k < 200; ++k) rig.advance(kPeriod);
  // 400 ms after the last set-point: the demand is the last received target (one step behind the last
  // one sent: that RPDO waited for a SYNC that never came) plus 40 ms at the set-point speed.
  const double demand = rig.drives().snapshot(0).target;
  EXPECT_NEAR(last[0] - demand, kSpeed * 0.040 - kSpeed * kDt, 1e-6);
  EXPECT_NEAR(rig.drives().snapshot(0).position, demand, 1e-5);  // the position loop settled on it
  for (int k = 0; k < 200; ++k) rig.advance(kPeriod);
  const sim::HeartbeatLoss& h = rig.drives().snapshot(0).heartbeat_loss;
  ASSERT_TRUE(h.detected && h.at_rest);
  EXPECT_LT(h.rest_at, h.detected_at);
  EXPECT_LT(std::abs(h.velocity_at_detection), 1e-4);
  EXPECT_NEAR(h.rest_position, demand, 1e-5);
}

// A late SYNC is not a dead master: the drive extrapolates through the gap and the next set-point it
// receives is its demand again (it follows the master, not its own guess).
TEST(SimulatedDriveSetpointExtrapolation, SetpointsThatResumeAreFollowedAgain) {
  CanopenRig rig(extrapolating(500));
  LegVector target = boot_and_accelerate(rig);
  for (int k = 0; k < 10; ++k) rig.advance(kPeriod);  // a 20 ms stall of the master
  // The demand went on without the master from the last target received (one step behind the last one
  // sent): 11 periods had no SYNC, of which the drive's free-running loop (it steps once more than two
  // periods are missing, then catches up) has run 9 to 11.
  const double ahead = target[0] - rig.drives().snapshot(0).target + kSpeed * kDt;
  EXPECT_GE(ahead, kSpeed * 9 * kDt - 1e-6);
  EXPECT_LE(ahead, kSpeed * 11 * kDt + 1e-6);
  // The master resumes where it stood (its planner did not advance while it stalled) and stops there.
  for (int k = 0; k < 300; ++k) ASSERT_EQ(rig.cycle(target), CycleResult::kOk) << rig.master().last_error();
  EXPECT_NEAR(rig.drives().snapshot(0).target, target[0], 1e-6);
  EXPECT_NEAR(rig.drives().snapshot(0).position, target[0], 1e-5);
  EXPECT_EQ(rig.drives().snapshot(0).state, cia402::State::kOperationEnabled);
}
