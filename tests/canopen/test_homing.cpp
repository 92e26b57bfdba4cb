// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Position reference over the virtual bus: incremental encoders whose count means nothing at power-on,
// the homing objects written and read back, CiA 402 homing (home switch edge, index pulse, negative
// limit switch, current position) ending with the master's position equal to the true length, homing
// error and time-out named with the leg, enable refused until homed, the reference lost on power loss.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "hal/canopen/drive_objects.hpp"
#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
using stewart::test::CanopenRig;
using Reference = hal::ReferenceState;
using sim::DriveFaults;

namespace {
constexpr double kCount = 1.0 / 13107200.0;  ///< one encoder count of the default units [m]

/// Incremental encoders, home switch edge (19) at 1.55 m, the drives standing at `start`.
test::CanopenRigConfig incremental_config(double start = 1.5) {
  test::CanopenRigConfig c = CanopenRig::default_config();
  c.reference.encoder = EncoderKind::kIncremental;
  c.reference.homing.method = homing_method::kHomeSwitchEdge;
  c.reference.homing.switch_speed = 0.05;
  c.reference.homing.zero_speed = 0.005;
  c.reference.homing.acceleration = 0.2;
  c.reference.homing.home_position = 1.55;
  c.reference.homing.timeout = 30.0;
  c.simulation.initial_length = start;
  c.simulation.home_switch = 1.55;
  c.simulation.power_on_counts = 123456;  // wherever the leg stands
  return c;
}

std::string home_error(CanopenRig& rig) {
  try {
    rig.master().home_drives();
  } catch (const CanopenError& e) {
    return e.what();
  }
  return {};
}

/// Homes every drive and checks that the master's length is the true one afterwards.
void expect_homed_on_true_length(CanopenRig& rig) {
  ASSERT_EQ(home_error(rig), "");
  EXPECT_TRUE(rig.master().referenced());
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    EXPECT_EQ(rig.master().reference(i), Reference::kHomed) << "leg " << i;
    EXPECT_TRUE(s.homed);
    EXPECT_EQ(s.mode, cia402::kModeCsp) << "back in cyclic synchronous position";
    EXPECT_NE(s.state, cia402::State::kOperationEnabled) << "left disabled";
    EXPECT_NEAR(rig.master().drive(i).actual_position, s.position, 1.5 * kCount) << "leg " << i;
  }
}
}  // namespace

TEST(CanopenHoming, HomingObjectsAreWrittenAndReadBack) {
  test::CanopenRigConfig c = incremental_config();
  c.drives[3].home_position = 1.5512;
  CanopenRig rig(c);
  rig.boot();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto o = rig.drives().snapshot(i).objects;
    EXPECT_EQ(o.homing_method, 19);
    EXPECT_EQ(o.homing_switch_speed, 655360u);  // 0.05 m/s * 13107200 counts/m
    EXPECT_EQ(o.homing_zero_speed, 65536u);
    EXPECT_EQ(o.homing_acceleration, 2621440u);
    const double home = i == 3 ? 1.5512 : 1.55;
    EXPECT_EQ(o.home_offset, std::lround((home - 1.425) * 13107200.0)) << "leg " << i;
  }
  // Absolute encoders: no homing object is touched (the drives keep their factory values).
  CanopenRig absolute;
  absolute.boot();
  EXPECT_EQ(absolute.drives().snapshot(0).objects.homing_method, 0);
  EXPECT_EQ(absolute.master().reference(0), Reference::kAbsolute);
  EXPECT_TRUE(absolute.master().referenced());
}

TEST(CanopenHoming, ALockedHomingObjectRefusesTheStartWithTheObject) {
  CanopenRig rig(incremental_config());
  rig.power_on();
  DriveFaults f;
  f.ignore_write_index = object::kHomeOffset;
  rig.drives().set_faults(4, f);
  try {
    rig.master().configure();
    FAIL() << "configure() accepted a home offset the drive did not take";
  } catch (const CanopenError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("leg 4"), std::string::npos) << what;
    EXPECT_NE(what.find("0x607C:00 read back"), std::string::npos) << what;
  }
}

TEST(CanopenHoming, AnIncrementalCountMeansNothingUntilHomedAndEnableIsRefused) {
  CanopenRig rig(incremental_config(1.6));
  rig.boot();
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.master().reference(i), Reference::kNotHomed);
    EXPECT_EQ(rig.drives().snapshot(i).counts, 123456);
    // The count read as a length is far from where the leg stands.
    EXPECT_GT(std::abs(rig.master().drive(i).actual_position - 1.6), 0.1);
  }
  EXPECT_FALSE(rig.master().referenced());
  EXPECT_FALSE(rig.enable_all(100));
  EXPECT_GE(rig.master().refused_enables(), 1u);
  for (std::size_t i = 0; i < kLegs; ++i)
    EXPECT_NE(rig.drives().snapshot(i).state, cia402::State::kOperationEnabled);
  hal::ActuatorFeedback fb;
  rig.master().fill_feedback(fb);
  EXPECT_FALSE(fb.referenced);
  EXPECT_EQ(fb.reference[2], Reference::kNotHomed);
}

TEST(CanopenHoming, HomeSwitchEdgeFromBelowAndAboveGivesTheTrueLengthAndRespectsTheSpeeds) {
  for (const double start : {1.5, 1.6}) {
    SCOPED_TRACE(start);
    CanopenRig rig(incremental_config(start));
    rig.boot();
    double peak_speed = 0.0;
    double peak_acceleration = 0.0;
    std::array<double, kLegs> last_velocity{};
    auto last = rig.now();
    rig.set_observer([&] {
      const double dt = std::chrono::duration<double>(rig.now() - last).count();
      for (std::size_t i = 0; i < kLegs; ++i) {
        const auto s = rig.drives().snapshot(i);
        peak_speed = std::max(peak_speed, std::abs(s.velocity));
        if (dt >= 0.002 - 1e-9) {
          peak_acceleration = std::max(peak_acceleration, std::abs(s.velocity - last_velocity[i]) / dt);
          last_velocity[i] = s.velocity;
        }
      }
      if (dt >= 0.002 - 1e-9) last = rig.now();
    });
    expect_homed_on_true_length(rig);
    rig.set_observer({});
    std::printf(
        "home switch edge from %.2f m: peak speed %.4f m/s (0x6099:1 0.05), peak acceleration %.3f m/s^2 "
        "(0x609A 0.2)\n",
        start, peak_speed, peak_acceleration);
    EXPECT_LE(peak_speed, 0.05 * 1.01);
    EXPECT_GT(peak_speed, start < 1.55 ? 0.04 : 0.004);  // from below: the fast switch search
    EXPECT_LE(peak_acceleration, 0.2 * 1.1);
    // The reference is the switch edge: 1.55 m reads as 1.55 m, the leg stopped just past it.
    for (std::size_t i = 0; i < kLegs; ++i) EXPECT_NEAR(rig.drives().snapshot(i).position, 1.55, 0.003);
    // Homed: enable and follow a small move from where the legs stand.
    ASSERT_TRUE(rig.enable_all());
    const LegVector base = rig.actual();
    for (int k = 0; k < 300; ++k)
      ASSERT_EQ(rig.cycle(base + LegVector::Constant(0.00002 * k)), CycleResult::kOk);
    for (std::size_t i = 0; i < kLegs; ++i)
      EXPECT_NEAR(rig.drives().snapshot(i).position, base[static_cast<Eigen::Index>(i)] + 0.006, 0.001);
  }
}

TEST(CanopenHoming, IndexPulseLimitSwitchAndCurrentPositionMethods) {
  struct Case {
    std::int8_t method;
    double start;
    double home;  ///< true length of the reference
  };
  // Index pulses at 1.425 + 0.003 + k * 0.01; home switch edge 1.5537: the first pulse below it is 1.548.
  // Negative limit switch 1.44: its edge, or the first pulse above it (1.448). 37: where it stands.
  const Case cases[] = {{homing_method::kHomeSwitchIndex, 1.5, 1.548},
                        {homing_method::kHomeSwitchIndex, 1.6, 1.548},
                        {homing_method::kNegativeLimitEdge, 1.5, 1.44},
                        {homing_method::kNegativeLimitIndex, 1.5, 1.448},
                        {homing_method::kCurrentPosition, 1.6, 1.6}};
  for (const Case& k : cases) {
    SCOPED_TRACE(::testing::Message() << "method " << int{k.method} << " from " << k.start);
    test::CanopenRigConfig c = incremental_config(k.start);
    c.reference.homing.method = k.method;
    c.reference.homing.home_position = k.home;
    c.simulation.home_switch = 1.5537;
    c.simulation.negative_limit_switch = 1.44;
    c.simulation.index_phase = 0.003;
    CanopenRig rig(c);
    rig.boot();
    expect_homed_on_true_length(rig);
    // The homed count of the reference is 0x607C: the length the master computes at the reference is
    // the configured one, so the offset between true and reported length is below one count.
    for (std::size_t i = 0; i < kLegs; ++i) EXPECT_NEAR(rig.drives().snapshot(i).position, k.home, 0.003);
  }
}

TEST(CanopenHoming, ABrokenSwitchIsAHomingErrorNamingTheLeg) {
  test::CanopenRigConfig c = incremental_config(1.5);
  c.reference.homing.switch_speed = 0.1;
  c.reference.homing.zero_speed = 0.05;
  c.reference.homing.acceleration = 0.5;
  c.reference.homing.timeout = 60.0;
  CanopenRig rig(c);
  rig.boot();
  DriveFaults f;
  f.switch_dead = true;
  rig.drives().set_faults(2, f);
  const std::string what = home_error(rig);
  std::printf("%s\n", what.c_str());
  EXPECT_NE(what.find("leg 2"), std::string::npos) << what;
  EXPECT_NE(what.find("homing error"), std::string::npos) << what;
  EXPECT_NE(what.find("bit 13"), std::string::npos) << what;
  EXPECT_EQ(rig.master().reference(2), Reference::kError);
  EXPECT_FALSE(rig.master().referenced());
  const auto s = rig.drives().snapshot(2);
  EXPECT_TRUE(s.homing_error);
  EXPECT_FALSE(s.homed);
  // It ran to the end of the stroke and stopped there on the quick-stop ramp: 0.1 m/s at 0.6 m/s^2 is
  // 8.3 mm, plus the servo lag of 3.3 mm.
  EXPECT_NEAR(s.position, 2.1, 0.015);
  EXPECT_EQ(s.mode, cia402::kModeCsp);
  // The other legs found their switch.
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (i != 2) {
      EXPECT_EQ(rig.master().reference(i), Reference::kHomed) << "leg " << i;
    }
  }
  EXPECT_FALSE(rig.enable_all(100));
  // Repaired: homing again gives every leg its reference.
  rig.drives().set_faults(2, DriveFaults{});
  expect_homed_on_true_length(rig);
}

TEST(CanopenHoming, ATimeOutIsReportedWithTheLegAndTheDriveHalts) {
  test::CanopenRigConfig c = incremental_config(1.45);  // 0.1 m below the switch: 2 s at 0.05 m/s
  c.reference.homing.timeout = 0.5;
  c.reference.homing.one_at_a_time = true;
  CanopenRig rig(c);
  rig.boot();
  const std::string what = home_error(rig);
  std::printf("%s\n", what.c_str());
  EXPECT_NE(what.find("leg 0"), std::string::npos) << what;
  EXPECT_NE(what.find("within 5"), std::string::npos) << what;  // 500 .. 510 ms
  EXPECT_EQ(rig.master().reference(0), Reference::kTimeout);
  for (std::size_t i = 1; i < kLegs; ++i)
    EXPECT_EQ(rig.master().reference(i), Reference::kNotHomed) << "leg " << i;
  const auto s = rig.drives().snapshot(0);
  EXPECT_EQ(s.homing, sim::HomingPhase::kIdle);
  EXPECT_LT(std::abs(s.velocity), 1e-3) << "halted before it was disabled";
  EXPECT_EQ(s.mode, cia402::kModeCsp);
  EXPECT_FALSE(rig.master().referenced());
}

TEST(CanopenHoming, OneAtATimeMovesOneLegWhileTheOthersStand) {
  test::CanopenRigConfig c = incremental_config(1.5);
  c.reference.homing.one_at_a_time = true;
  CanopenRig rig(c);
  rig.boot();
  int most_moving = 0;
  rig.set_observer([&] {
    int moving = 0;
    for (std::size_t i = 0; i < kLegs; ++i) moving += std::abs(rig.drives().snapshot(i).velocity) > 1e-4;
    most_moving = std::max(most_moving, moving);
  });
  expect_homed_on_true_length(rig);
  rig.set_observer({});
  EXPECT_EQ(most_moving, 1);
}

TEST(CanopenHoming, PowerLossLosesTheReference) {
  CanopenRig rig(incremental_config(1.5));
  rig.boot();
  expect_homed_on_true_length(rig);
  rig.drives().power_cycle(1, rig.now());
  for (int k = 0; k < 5; ++k) rig.cycle(rig.actual());
  EXPECT_EQ(rig.master().reference(1), Reference::kNotHomed);
  EXPECT_EQ(rig.master().reference(0), Reference::kHomed);
  EXPECT_FALSE(rig.master().referenced());
  const auto s = rig.drives().snapshot(1);
  EXPECT_FALSE(s.homed);
  EXPECT_EQ(s.counts, 123456);
}
