// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// End-to-end position reference: the real stewartd on the virtual backend with incremental encoders
// refuses enable / engage until `home_drives` has run, homes through its socket with the progress in
// `status`, refuses homing while enabled; with absolute encoders that read an implausible pose it
// refuses to start, naming the leg and the figures.
#include <gtest/gtest.h>

#include <string>

#include "daemon_test_helpers.hpp"

namespace stewart::test {
namespace {

/// The virtual rig with incremental encoders: home switch edge at 1.80 m, the legs standing at 1.7625.
std::string incremental_config() {
  // position_reference ends the canopen section; the two simulation keys open the simulation section.
  return modified_config("\nsimulation:                       # the simulated drives (hal/virtual/simulation_config.hpp)\n",
                         "  position_reference:\n"
                         "    encoder: incremental\n"
                         "    homing: {method: 19, switch_speed: 0.05, zero_speed: 0.01, acceleration: 0.2,\n"
                         "             home_position: 1.80, timeout_s: 20, sequence: together}\n"
                         "\nsimulation:\n"
                         "  home_switch: 1.80\n"
                         "  power_on_counts: 1000\n");
}

TEST(DaemonHomeDrives, EnableIsRefusedUntilHomedThenHomingGivesTheTrueLengths) {
  DaemonProcess d(incremental_config());
  auto c = d.connect();
  json st = status(c);
  EXPECT_FALSE(st["position_reference"]["referenced"].get<bool>());
  for (const auto& dr : st["drives"]) EXPECT_EQ(dr["reference"], "not_homed");
  // The count of 1000 reads as 1.4251 m: the daemon must not believe it.
  EXPECT_NEAR(st["legs"]["actual"][0].get<double>(), 1.425 + 1000 / 13107200.0, 1e-6);

  const json refused = c.request({{"cmd", "enable"}});
  EXPECT_EQ(error_code(refused), "not_homed") << refused.dump();
  EXPECT_NE(refused.dump().find("run home-drives"), std::string::npos) << refused.dump();
  EXPECT_EQ(error_code(c.request({{"cmd", "engage"}})), "not_homed");
  EXPECT_EQ(status(c)["power"], "disabled");

  const json started = c.request({{"cmd", "home_drives"}});
  ASSERT_TRUE(started.value("ok", false)) << started.dump();
  EXPECT_EQ(error_code(c.request({{"cmd", "enable"}})), "not_homed");  // still homing
  st = wait_for(
      c, [](const json& s) { return s["position_reference"]["homing"].get<bool>(); }, 5s);
  EXPECT_TRUE(st["position_reference"]["homing"].get<bool>());
  st = wait_for(
      c, [](const json& s) { return !s["position_reference"]["homing"].get<bool>(); }, 30s);
  ASSERT_TRUE(st["position_reference"]["referenced"].get<bool>()) << st["drives"].dump() << d.log();
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(st["drives"][i]["reference"], "homed");
    // Standing just past the switch edge (found at 0.01 m/s, stopped at 0.2 m/s^2).
    EXPECT_NEAR(st["legs"]["actual"][i].get<double>(), 1.80, 0.003) << i;
  }
  enable(c);
  const json again = c.request({{"cmd", "home_drives"}});
  EXPECT_EQ(error_code(again), "bad_state") << again.dump();
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonHomeDrives, ImplausibleAbsolutePositionsRefuseTheStartNamingTheLeg) {
  // The drives report 2.15 m: beyond the 2.1 m end of the stroke.
  std::string output;
  const int rc =
      run_stewartd({"--config", modified_config("initial_length: 1.7625", "initial_length: 2.15")}, output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find("position reference: leg 0: absolute position 2.1500 m is outside the stroke"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("refusing to enable"), std::string::npos) << output;
  // Nothing to home with absolute encoders.
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  EXPECT_EQ(error_code(c.request({{"cmd", "home_drives"}})), "unsupported");
  EXPECT_EQ(status(c)["drives"][0]["reference"], "absolute");
  enable(c);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace stewart::test
