// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-drivesim's stdin commands, applied to simulated drives that a master is running.
#include <gtest/gtest.h>

#include "drivesim_commands.hpp"
#include "rig.hpp"

using namespace stewart;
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
