// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-drivesim's stdin commands, applied to simulated drives that a master is running.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "drivesim_commands.hpp"
#include "rig.hpp"

using namespace stewart;
using stewart::sim::drivesim_field;
using stewart::sim::run_drivesim_command;

TEST(DrivesimCommands, InjectFaultsThatTheMasterSees) {
  test::CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  auto r = run_drivesim_command(rig.drives(), "status");
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(std::count(r.text.begin(), r.text.end(), '\n'), 5);
  EXPECT_NE(r.text.find("leg 5 node   6 operational      operation enabled"), std::string::npos) << r.text;

  r = run_drivesim_command(rig.drives(), "fault 2 2310");
  ASSERT_TRUE(r.ok) << r.text;
  const LegVector hold = rig.actual();
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  EXPECT_EQ(rig.master().drive(2).failure.kind, canopen::FailureKind::kEmcy);
  EXPECT_EQ(rig.master().drive(2).failure.code, 0x2310u);

  ASSERT_TRUE(run_drivesim_command(rig.drives(), "heartbeat all off").ok);
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "enable-fail 4 on").ok);
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "abort 0 60c2 06090030").ok);
  EXPECT_TRUE(rig.drives().faults(3).no_heartbeat);
  EXPECT_TRUE(rig.drives().faults(4).fail_to_enable);
  EXPECT_FALSE(rig.drives().faults(3).fail_to_enable);
  EXPECT_EQ(rig.drives().faults(0).abort_index, 0x60C2);
  EXPECT_EQ(rig.drives().faults(0).abort_code, 0x06090030u);
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "clear all").ok);
  EXPECT_FALSE(rig.drives().faults(3).no_heartbeat);
  EXPECT_EQ(rig.drives().faults(0).abort_index, 0);
  EXPECT_TRUE(run_drivesim_command(rig.drives(), "quit").quit);
}

TEST(DrivesimCommands, BadInputIsNamedAndNothingIsApplied) {
  test::CanopenRig rig;
  const auto check = [&](const std::string& line, const std::string& message) {
    const auto r = run_drivesim_command(rig.drives(), line);
    EXPECT_FALSE(r.ok) << line;
    EXPECT_EQ(r.text, message) << line;
  };
  check("silent 9 on", "leg '9' is not 0..5 or all");
  check("silent 1 maybe", "expected on or off, got 'maybe'");
  check("fault 1 xyz", "EMCY code 'xyz' is not a hex number up to 0xFFFF");
  check("fault 1 12345", "EMCY code '12345' is not a hex number up to 0xFFFF");
  check("fault 1 0", "EMCY code 0 means 'no error'; give a fault code");
  check("abort 1 60c2", "'abort' takes 3 argument(s); see help");
  check("explode", "unknown command 'explode' (try help)");
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto f = rig.drives().faults(i);
    EXPECT_FALSE(f.silent || f.no_heartbeat || f.fail_to_enable || f.abort_index != 0);
  }
  EXPECT_TRUE(run_drivesim_command(rig.drives(), "").ok);
  EXPECT_NE(run_drivesim_command(rig.drives(), "help").text.find("enable-fail"), std::string::npos);
}

TEST(DrivesimCommands, PowerLossAndLockedParameter) {
  test::CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "ignore-write 1 6085").ok);
  EXPECT_EQ(rig.drives().faults(1).ignore_write_index, 0x6085);
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "power 2 off").ok);
  EXPECT_FALSE(rig.drives().snapshot(2).powered);
  const auto reply = run_drivesim_command(rig.drives(), "power 2 on");
  ASSERT_TRUE(reply.ok);
  EXPECT_EQ(reply.text, "powered on (boot-up sent; the drive needs a full configuration)");
  EXPECT_TRUE(rig.drives().snapshot(2).powered);
  EXPECT_EQ(rig.drives().snapshot(2).mode, 0);  // configuration lost
  EXPECT_FALSE(run_drivesim_command(rig.drives(), "power 2 up").ok);
}

namespace {
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (from <= text.size()) {
    const auto nl = text.find('\n', from);
    out.push_back(text.substr(from, nl == std::string::npos ? std::string::npos : nl - from));
    if (nl == std::string::npos) break;
    from = nl + 1;
  }
  return out;
}
}  // namespace

// `stops`: what each drive did when the master went silent, in key=value form for scripts; `objects`:
// what the master configured, and that a power cycle loses it.
TEST(DrivesimCommands, StopsAndObjectsReportTheDriveSide) {
  canopen::CanopenConfig c = test::CanopenRig::default_config();
  c.master_heartbeat_ms = 5;
  c.drive_consumer_timeout_ms = 12;
  test::CanopenRig rig(c);
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  auto r = run_drivesim_command(rig.drives(), "stops");
  ASSERT_TRUE(r.ok);
  auto lines = lines_of(r.text);
  ASSERT_EQ(lines.size(), kLegs) << r.text;
  EXPECT_EQ(lines[4], "leg=4 node=5 lost=0");

  r = run_drivesim_command(rig.drives(), "objects");
  ASSERT_TRUE(r.ok);
  lines = lines_of(r.text);
  ASSERT_EQ(lines.size(), kLegs) << r.text;
  EXPECT_EQ(drivesim_field(lines[2], "0x1016:1"), "0x007F000C") << lines[2];  // master node 127, 12 ms
  EXPECT_EQ(drivesim_field(lines[2], "0x6007"), "1");
  EXPECT_EQ(drivesim_field(lines[2], "0x605A"), "6");
  EXPECT_EQ(drivesim_field(lines[2], "0x6060"), "8");
  // The same values on every leg (the units are the same): only leg= and node= differ.
  const auto tail = [](const std::string& l) { return l.substr(l.find(" 0x1017")); };
  for (const auto& l : lines) EXPECT_EQ(tail(l), tail(lines[0]));
  const std::string configured = tail(lines[2]);

  // The master dies while the legs move at 0.12 m/s.
  const LegVector base = rig.actual();
  LegVector target = base;
  for (int k = 0; k < 100; ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) target[i] = base[i] + 0.12 * k * 0.002;
    rig.cycle(target);
  }
  for (int k = 0; k < 300; ++k) rig.advance(std::chrono::microseconds{2000});
  r = run_drivesim_command(rig.drives(), "stops");
  ASSERT_TRUE(r.ok);
  lines = lines_of(r.text);
  ASSERT_EQ(lines.size(), kLegs);
  std::printf("%s\n", lines[0].c_str());
  for (std::size_t i = 0; i < kLegs; ++i) {
    const std::string& l = lines[i];
    EXPECT_EQ(drivesim_field(l, "lost"), "1") << l;
    EXPECT_EQ(drivesim_field(l, "abort_connection"), "1") << l;
    EXPECT_EQ(drivesim_field(l, "consumer_ms"), "12") << l;
    const double detection = std::stod(drivesim_field(l, "detection_ms"));
    EXPECT_GT(detection, 12.0) << l;
    EXPECT_LE(detection, 14.0) << l;
    EXPECT_EQ(drivesim_field(l, "rest"), "1") << l;
    EXPECT_EQ(drivesim_field(l, "state"), "fault") << l;
    // From the velocity at detection (about 0.11 m/s: it settled towards its last target for 12 ms) on
    // the 0.6 m/s^2 ramp: v / a and v^2 / 2a after the detection.
    const double v = std::abs(std::stod(drivesim_field(l, "v_detection")));
    EXPECT_GT(v, 0.05) << l;
    EXPECT_NEAR(std::stod(drivesim_field(l, "stop_after_detection_ms")), 1e3 * v / 0.6, 4.0) << l;
    EXPECT_NEAR(std::stod(drivesim_field(l, "distance_after_detection_mm")), 1e3 * v * v / 1.2, 0.5) << l;
    EXPECT_GT(std::stod(drivesim_field(l, "stop_ms")), detection) << l;
    EXPECT_NEAR(std::stod(drivesim_field(l, "rest_position")), rig.drives().snapshot(i).position, 1e-6) << l;
  }

  // Power cycle of leg 2: factory values until the master configures it again.
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "power 2 off").ok);
  ASSERT_TRUE(run_drivesim_command(rig.drives(), "power 2 on").ok);
  lines = lines_of(run_drivesim_command(rig.drives(), "objects").text);
  EXPECT_NE(tail(lines[2]), configured);
  EXPECT_EQ(drivesim_field(lines[2], "0x605A"), "2") << lines[2];
  EXPECT_EQ(drivesim_field(lines[2], "0x1016:1"), "0x00000000") << lines[2];
  EXPECT_EQ(drivesim_field(lines_of(run_drivesim_command(rig.drives(), "stops").text)[2], "lost"), "0");
}

// stewart-drivesim --legs: a set serving legs 1 and 4 only. The other drives are absent from the bus
// (no boot-up, no SDO answer) and from the commands' output; naming one of them is an error, `all`
// means the served two.
TEST(DrivesimCommands, ASetServingSomeLegsRunsOnlyThoseDrives) {
  const test::CanopenRigConfig config = test::CanopenRig::default_config();
  can::VirtualBus bus("subset");
  can::CanBus& drive_side = bus.add_endpoint("drives");
  can::CanBus& tester = bus.add_endpoint("tester");
  sim::SimulatedDriveSet drives(drive_side, config, config.simulation, {false, true, false, false, true, false});
  auto now = std::chrono::steady_clock::time_point{} + std::chrono::seconds(1);
  drives.power_on(now);
  // An SDO upload of 0x1000 (device type) to every node.
  for (std::uint32_t node = 1; node <= kLegs; ++node) {
    can::CanFrame request;
    request.id = 0x600 + node;
    request.dlc = 8;
    request.data = {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0};
    ASSERT_FALSE(tester.send(request));
  }
  for (int k = 0; k < 10; ++k) {
    now += std::chrono::milliseconds(2);
    drives.step(now);
  }
  std::vector<std::uint32_t> boot_ups, sdo_answers;
  can::CanFrame frame;
  while (!tester.receive(frame, {})) {
    if (frame.id >= 0x701 && frame.id <= 0x706 && frame.dlc == 1 && frame.data[0] == 0) boot_ups.push_back(frame.id - 0x700);
    if (frame.id >= 0x581 && frame.id <= 0x586) sdo_answers.push_back(frame.id - 0x580);
  }
  EXPECT_EQ(boot_ups, (std::vector<std::uint32_t>{2, 5}));
  EXPECT_EQ(sdo_answers, (std::vector<std::uint32_t>{2, 5}));

  auto r = run_drivesim_command(drives, "status");
  ASSERT_TRUE(r.ok);
  const auto status = lines_of(r.text);
  ASSERT_EQ(status.size(), 2u) << r.text;
  EXPECT_EQ(status[0].rfind("leg 1 node   2", 0), 0u) << r.text;
  EXPECT_EQ(status[1].rfind("leg 4 node   5", 0), 0u) << r.text;
  r = run_drivesim_command(drives, "stops");
  EXPECT_EQ(r.text, "leg=1 node=2 lost=0\nleg=4 node=5 lost=0");
  r = run_drivesim_command(drives, "fault 3 2310");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.text, "leg 3 is not served by this drivesim (see --legs)");
  EXPECT_FALSE(run_drivesim_command(drives, "power 0 on").ok);
  EXPECT_FALSE(drives.snapshot(0).powered);
  ASSERT_TRUE(run_drivesim_command(drives, "fault all 2310").ok);
  for (int k = 0; k < 10; ++k) {
    now += std::chrono::milliseconds(2);
    drives.step(now);
  }
  EXPECT_EQ(drives.snapshot(1).state, cia402::State::kFault);
  EXPECT_EQ(drives.snapshot(4).state, cia402::State::kFault);
  EXPECT_NE(drives.snapshot(3).state, cia402::State::kFault);
  EXPECT_FALSE(drives.snapshot(3).powered);
}
