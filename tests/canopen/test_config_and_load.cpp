// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Bus-load formula, the canopen config section (file:line:key errors) and the interpolation period
// encoding. The CiA 402 profile's own tests (units, state machine) are in tests/cia402.
#include <gtest/gtest.h>
#include "support/error_of.hpp"

#include <cmath>
#include <functional>

#include "hal/canopen/bus_load.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/virtual/simulation_config.hpp"

using namespace stewart::canopen;
using stewart::ConfigError;
using stewart::ConfigNode;

namespace {
const char* kSection = R"(canopen:
  interface: vcan0
  cycle_us: 2000
  master_node_id: 100
  counts_per_revolution: 10000
  lead: 0.005
  offset: 1.4
  drives:
    - {node_id: 11}
    - {node_id: 12, offset: 1.41}
    - {node_id: 13}
    - {node_id: 14, lead: 0.01}
    - {node_id: 15}
    - {node_id: 16, counts_per_revolution: 4096}
simulation:
  max_velocity: 0.3
)";

std::string error_of(const std::function<void()>& f) {
  return stewart::test::error_of<ConfigError>(f);
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kSection;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

CanopenConfig parse(const std::string& text) {
  return parse_canopen_config(ConfigNode::parse(text, "rig.yaml").at("canopen"));
}

stewart::sim::SimulationConfig parse_simulation(const std::string& text) {
  return stewart::sim::parse_simulation_config(ConfigNode::parse(text, "rig.yaml").at("simulation"));
}
}  // namespace

TEST(BusLoad, WorstCaseFrameLengthsFromDesign) {
  EXPECT_EQ(worst_case_frame_bits(8), 135u);
  EXPECT_EQ(worst_case_frame_bits(6), 115u);
  EXPECT_EQ(worst_case_frame_bits(0), 55u);
  EXPECT_EQ(worst_case_frame_bits(1), 65u);
}

TEST(BusLoad, SixBytePdosAt500HzLeaveRoomEightBytePdosDoNot) {
  BusLoadInput in;  // 1 Mbit/s, 2 ms, 6 drives, 6-byte PDOs
  in.master_heartbeat_ms = in.drive_heartbeat_ms = 0;
  BusLoad load = compute_bus_load(in);
  EXPECT_EQ(load.cyclic_bits, 55u + 12u * 115u);
  EXPECT_NEAR(load.cyclic, 0.7175, 1e-12);
  in.rpdo_bytes = in.tpdo_bytes = 8;
  EXPECT_NEAR(compute_bus_load(in).cyclic, 0.8375, 1e-12);
  // heartbeats of the master and six drives every 20 ms: 7 x 65 bits / 20 ms = 2.275 %
  in = BusLoadInput{};
  load = compute_bus_load(in);
  EXPECT_NEAR(load.heartbeat, 7 * 65 / 20000.0, 1e-12);
  EXPECT_NEAR(load.total, load.cyclic + load.heartbeat, 1e-15);
  EXPECT_LT(load.total, kMaxBusLoad);
  in.cycle_us = 1000;  // 1 kHz does not fit
  EXPECT_GT(compute_bus_load(in).total, 1.0);
}

TEST(CanopenConfig, ParsesEverythingWithOverrides) {
  const CanopenConfig c = parse(kSection);
  EXPECT_EQ(c.interface, "vcan0");
  EXPECT_EQ(c.master_node_id, 100);
  EXPECT_EQ(c.drives[0].node_id, 11);
  EXPECT_EQ(c.drives[5].node_id, 16);
  EXPECT_DOUBLE_EQ(c.drives[0].units.offset, 1.4);
  EXPECT_DOUBLE_EQ(c.drives[1].units.offset, 1.41);
  EXPECT_DOUBLE_EQ(c.drives[3].units.lead, 0.01);
  EXPECT_DOUBLE_EQ(c.drives[5].units.counts_per_revolution, 4096);
  EXPECT_DOUBLE_EQ(c.drives[5].units.lead, 0.005);
  EXPECT_EQ(c.sdo_retries, 2u);
  EXPECT_DOUBLE_EQ(parse_simulation(kSection).servo.max_velocity, 0.3);
}

// The simulated drives' section sits beside canopen, not in it: the old place is refused with a
// pointer to the new one.
TEST(CanopenConfig, SimulationInsideCanopenSaysWhereItMoved) {
  EXPECT_EQ(error_of([&] { parse(with("    - {node_id: 16, counts_per_revolution: 4096}\nsimulation:",
                                      "    - {node_id: 16, counts_per_revolution: 4096}\n  simulation:")); }),
            "rig.yaml:16: canopen.simulation: the simulated drives have a top-level `simulation:` section of "
            "their own (hal/virtual/simulation_config.hpp): move it there, out of canopen");
}

TEST(CanopenConfig, PositionReferenceParsesAndRefusesWhatCannotWork) {
  const std::string incremental =
      "  position_reference:\n"
      "    encoder: incremental\n"
      "    homing: {method: 3, switch_speed: 0.03, zero_speed: 0.004, acceleration: 0.2, home_position: "
      "1.5,\n"
      "             timeout_s: 40, sequence: one_at_a_time}\n"
      "  drives:\n";
  const CanopenConfig c = parse(with("  drives:\n", incremental));
  EXPECT_EQ(c.reference.encoder, EncoderKind::kIncremental);
  EXPECT_EQ(c.reference.homing.method, homing_method::kHomeSwitchIndex);
  EXPECT_DOUBLE_EQ(c.reference.homing.zero_speed, 0.004);
  EXPECT_DOUBLE_EQ(c.reference.homing.timeout, 40.0);
  EXPECT_TRUE(c.reference.homing.one_at_a_time);
  EXPECT_DOUBLE_EQ(c.home_position(2), 1.5);
  EXPECT_EQ(parse(kSection).reference.encoder, EncoderKind::kAbsolute);
  const auto bad = [&](const std::string& from, const std::string& to) {
    std::string text = with("  drives:\n", incremental);
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    return error_of([&] { parse(text); });
  };
  EXPECT_NE(bad("method: 3", "method: 6").find("homing method 6 not supported"), std::string::npos);
  EXPECT_NE(bad("method: 3", "method: 6").find("rig.yaml:"), std::string::npos);
  EXPECT_NE(bad("zero_speed: 0.004", "zero_speed: 0.05").find("is above switch_speed"), std::string::npos);
  EXPECT_NE(bad("sequence: one_at_a_time", "sequence: all").find("together | one_at_a_time"),
            std::string::npos);
  EXPECT_NE(bad("encoder: incremental", "encoder: absolute").find("only incremental encoders are homed"),
            std::string::npos);
  EXPECT_NE(bad("encoder: incremental", "encoder: resolver").find("absolute | incremental"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              parse(with("  drives:\n", "  position_reference: {encoder: incremental}\n  drives:\n"));
            }).find("needs a homing section"),
            std::string::npos);
}

TEST(CanopenConfig, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of([&] { parse(with("    - {node_id: 13}", "    - {node_id: 12}")); }),
            "rig.yaml:11: canopen.drives[2].node_id: node id 12 already used by drive 1");
  EXPECT_EQ(error_of([&] { parse(with("    - {node_id: 15}", "    - {node_id: 100}")); }),
            "rig.yaml:13: canopen.drives[4].node_id: node id 100 is the master's own id (master_node_id)");
  EXPECT_EQ(error_of([&] { parse(with("    - {node_id: 15}", "    - {node_id: 128}")); }),
            "rig.yaml:13: canopen.drives[4].node_id: node id 128 outside 1..127");
  EXPECT_EQ(error_of([&] {
              parse(with("  lead: 0.005", "  laed: 0.005"));
            }).rfind("rig.yaml:6: canopen.laed: unknown key", 0),
            0u);
  EXPECT_EQ(error_of([&] { parse(with("    - {node_id: 16, counts_per_revolution: 4096}\n", "")); }),
            "rig.yaml:9: canopen.drives: expected a sequence of exactly 6 drives (leg 0..5)");
  EXPECT_EQ(error_of([&] { parse(with("  cycle_us: 2000", "  cycle_us: 2001")); }),
            "rig.yaml:3: canopen.cycle_us: 2001 us cannot be written to 0x60C2 (value 1..255 times "
            "10^-3..10^-6 s)");
  EXPECT_EQ(error_of([&] {
              parse(with("  cycle_us: 2000", "  cycle_us: 1000"));
            }).rfind("rig.yaml:3: canopen.cycle_us: bus load 1", 0),
            0u);
  EXPECT_NE(error_of([&] {
              parse(with("  master_node_id: 100", "  master_node_id: 100\n  drive_consumer_timeout_ms: 20"));
            }).find("canopen.drive_consumer_timeout_ms: 20 ms must be longer than master_heartbeat_ms"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              parse_simulation(with("  max_velocity: 0.3", "  max_velocity: -1"));
            }).find("simulation.max_velocity"),
            std::string::npos);
}

namespace {
const char* kObjects = R"(canopen:
  drive_objects:
    abort_connection: quick_stop
    error_behaviour: pre_operational
    quick_stop_option: 5
    fault_reaction_option: 1
    quick_stop_deceleration: 0.8
    following_error_window: 0.01
    following_error_timeout_ms: 50
    position_limit_margin: 0.0002
    max_velocity: 0.22
  identity: {vendor_id: 0x000000AB, product_code: 1234}
  sdo:
    - {index: 0x2000, sub: 0, type: string, value: "leg drive"}
    - {index: 0x2001, sub: 1, type: i8, value: -5}
    - {index: 0x1010, sub: 1, type: u32, value: 0x65766173, verify: false}
  drives:
    - {node_id: 1, serial: 0x1001}
    - {node_id: 2, sdo: [{index: 0x2001, sub: 4, type: u32, value: 0xFFFFFFFF}]}
    - {node_id: 3}
    - {node_id: 4}
    - {node_id: 5}
    - {node_id: 6}
)";

std::string objects_with(const std::string& from, const std::string& to) {
  std::string s = kObjects;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

void parse_and_check(const std::string& text, double stroke_margin = 0.001) {
  const ConfigNode section = ConfigNode::parse(text, "rig.yaml").at("canopen");
  CanopenConfig c = parse_canopen_config(section);
  c.command_margin = stroke_margin;
  check_drive_objects(c, section);
}
}  // namespace

TEST(CanopenConfig, DriveObjectsIdentityAndTypedSdoLists) {
  const CanopenConfig c = parse(kObjects);
  EXPECT_EQ(c.objects.abort_connection, AbortConnection::kQuickStop);
  EXPECT_EQ(c.objects.error_behaviour, ErrorBehaviour::kPreOperational);
  EXPECT_EQ(c.objects.quick_stop_option, 5);
  EXPECT_EQ(c.objects.fault_reaction_option, 1);
  EXPECT_DOUBLE_EQ(c.objects.quick_stop_deceleration, 0.8);
  EXPECT_TRUE(std::isnan(c.objects.profile_deceleration));  // derived from the leg limits later
  EXPECT_DOUBLE_EQ(c.objects.following_error_window, 0.01);
  EXPECT_EQ(c.objects.following_error_timeout_ms, 50);
  EXPECT_EQ(c.identity.vendor_id, 0xABu);
  EXPECT_EQ(c.identity.product_code, 1234u);
  EXPECT_FALSE(c.identity.revision);
  EXPECT_EQ(c.drives[0].serial, 0x1001u);
  EXPECT_FALSE(c.drives[1].serial);
  ASSERT_EQ(c.sdo.size(), 3u);
  EXPECT_EQ(c.sdo[0].bytes, (std::vector<std::uint8_t>{'l', 'e', 'g', ' ', 'd', 'r', 'i', 'v', 'e'}));
  EXPECT_EQ(c.sdo[1].bytes, (std::vector<std::uint8_t>{0xFB}));
  EXPECT_EQ(c.sdo[1].source, "rig.yaml:15");
  EXPECT_FALSE(c.sdo[2].verify);
  EXPECT_EQ(c.sdo[2].bytes, (std::vector<std::uint8_t>{0x73, 0x61, 0x76, 0x65}));  // "save"
  ASSERT_EQ(c.drives[1].sdo.size(), 1u);
  EXPECT_EQ(c.drives[1].sdo[0].bytes, (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_NO_THROW(parse_and_check(kObjects));
}

TEST(CanopenConfig, DriveObjectErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of([&] { parse(objects_with("abort_connection: quick_stop", "abort_connection: stop")); }),
            "rig.yaml:3: canopen.drive_objects.abort_connection: 'stop': expected no_action | fault | "
            "disable_voltage | "
            "quick_stop");
  EXPECT_EQ(error_of([&] {
              parse(objects_with("quick_stop_option: 5", "quick_stop_option: 3"));
            }).rfind("rig.yaml:5: canopen.drive_objects.quick_stop_option: 3: expected 0 (disable)", 0),
            0u);
  EXPECT_EQ(error_of([&] {
              parse(objects_with("fault_reaction_option: 1", "fault_reaction_option: 4"));
            }).rfind("rig.yaml:6: canopen.drive_objects.fault_reaction_option: 4: expected", 0),
            0u);
  EXPECT_EQ(
      error_of([&] { parse(objects_with("vendor_id: 0x000000AB", "vendor_id: 0x1FFFFFFFF")); }),
      "rig.yaml:12: canopen.identity.vendor_id: value 0x1FFFFFFFF outside the allowed range [0, 4294967295]");
  EXPECT_EQ(error_of([&] { parse(objects_with("type: i8, value: -5", "type: i8, value: -129")); }),
            "rig.yaml:15: canopen.sdo[1].value: value -129 outside the allowed range [-128, 127]");
  EXPECT_EQ(error_of([&] { parse(objects_with("type: i8, value: -5", "type: int8, value: -5")); }),
            "rig.yaml:15: canopen.sdo[1].type: 'int8': expected i8 | u8 | i16 | u16 | i32 | u32 | string");
  EXPECT_EQ(error_of([&] { parse(objects_with("type: i8, value: -5", "type: i8, value: five")); }),
            "rig.yaml:15: canopen.sdo[1].value: expected an integer (or 0x hex), got 'five'");
  EXPECT_EQ(error_of([&] { parse(objects_with("{index: 0x2001, sub: 1,", "{index: 0x2000, sub: 0,")); }),
            "rig.yaml:15: canopen.sdo[1].index: 0x2000:00 already written by the entry at rig.yaml:14");
  EXPECT_EQ(
      error_of([&] { parse(objects_with("sub: 4, type: u32", "sub: 1, type: u32")); })
          .rfind("rig.yaml:19: canopen.drives[1].sdo: 0x2001:01 is also in the common sdo list (rig.yaml:15)",
                 0),
      0u);
  EXPECT_EQ(
      error_of([&] { parse(objects_with("{node_id: 1, serial: 0x1001}", "{node_id: 1, serial: -1}")); }),
      "rig.yaml:18: canopen.drives[0].serial: value -1 outside the allowed range [0, 4294967295]");
  // against the rig: software limits outside what the planner commands, no velocity cap below the limit
  EXPECT_EQ(error_of([&] { parse_and_check(kObjects, 0.0002); }),
            "rig.yaml:10: canopen.drive_objects.position_limit_margin: 0.0002 m must be below "
            "planner.stroke_margin "
            "(0.0002 m), or the drives clamp targets the planner may command");
  EXPECT_EQ(error_of([&] { parse_and_check(objects_with("max_velocity: 0.22", "max_velocity: 0.15")); }),
            "rig.yaml:11: canopen.drive_objects.max_velocity: 0.15 m/s is below the leg velocity limit 0.2 "
            "m/s: the "
            "drives would cap commanded motion");
  // a default that does not fit the rig is reported on the section with the key it comes from
  EXPECT_EQ(
      error_of([&] { parse_and_check(objects_with("    position_limit_margin: 0.0002\n", ""), 0.0004); }),
      "rig.yaml:3: canopen.drive_objects: position_limit_margin: 0.0005 m must be below "
      "planner.stroke_margin "
      "(0.0004 m), or the drives clamp targets the planner may command");
}

TEST(InterpolationPeriod, ExactEncodings) {
  InterpolationPeriod ip;
  ASSERT_TRUE(interpolation_period(2000, ip));
  EXPECT_EQ(ip.value, 2);
  EXPECT_EQ(ip.exponent, -3);
  ASSERT_TRUE(interpolation_period(500, ip));
  EXPECT_EQ(ip.value, 5);
  EXPECT_EQ(ip.exponent, -4);
  ASSERT_TRUE(interpolation_period(250, ip));
  EXPECT_EQ(ip.value, 25);
  EXPECT_EQ(ip.exponent, -5);
  EXPECT_FALSE(interpolation_period(2001, ip));
  EXPECT_FALSE(interpolation_period(1'000'000, ip));
}

