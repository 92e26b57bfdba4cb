// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The inputs.udp config section: a typical motion-software setup, the defaults, and errors that name
// file:line:key.
#include <gtest/gtest.h>

#include "stewart/config/config_error.hpp"
#include "stewart/inputs/udp_input_config.hpp"
#include "support/error_of.hpp"

namespace stewart::inputs {
namespace {

UdpInputConfig parse(const std::string& yaml) {
  return parse_udp_input_config(ConfigNode::parse(yaml, "stewartd.yaml").at("udp"));
}
std::string error_of(const std::string& yaml) {
  return test::error_of<ConfigError>([&] { parse(yaml); });
}

TEST(UdpInputConfig, OffByDefaultLoopbackOnly) {
  const UdpInputConfig c = parse("udp: {}\n");
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.bind, "127.0.0.1");
  ASSERT_EQ(c.allow.size(), 2u);
  EXPECT_EQ(c.allow[0].to_string(), "127.0.0.1/32");
  EXPECT_EQ(c.allow[1].to_string(), "::1/128");
  EXPECT_EQ(c.max_rate_hz, 1000.0);
  EXPECT_EQ(c.receive_buffer_kib, 256);
  EXPECT_FALSE(c.engage_park);
  EXPECT_EQ(parse("udp: {receive_buffer_kib: 1024}\n").receive_buffer_kib, 1024);
}

TEST(UdpInputConfig, TypicalMotionSoftwareSetup) {
  const UdpInputConfig c = parse(R"(udp:
  enabled: true
  bind: 0.0.0.0
  port: 4123
  allow: [192.168.1.20, 10.1.0.0/16]
  max_rate_hz: 500
  engage_park: true
  format: axis
  axis:
    encoding: u16
    byte_order: little
    header: [0xAA, 0x55]
    trailer: "\r\n"
    start: START
    stop: STOP
    axes:
      - {axis: surge, min: -0.1, max: 0.1}
      - {axis: roll, min: -15, max: 15}
)");
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.port, 4123);
  EXPECT_EQ(c.allow[1].to_string(), "10.1.0.0/16");
  EXPECT_EQ(c.format, PacketFormat::kAxis);
  EXPECT_EQ(c.axis.encoding, AxisEncoding::kU16);
  EXPECT_EQ(c.axis.byte_order, ByteOrder::kLittle);
  EXPECT_EQ(c.axis.header, "\xAA\x55");
  EXPECT_EQ(c.axis.trailer, "\r\n");
  EXPECT_EQ(c.axis.raw_max, 65535.0);
  ASSERT_EQ(c.axis.channels.size(), 2u);
  EXPECT_EQ(c.axis.channels[1].axis, Axis::kRoll);
  EXPECT_NEAR(c.axis.channels[1].max, 15 * 3.14159265358979 / 180, 1e-12);  // degrees in the file
  EXPECT_EQ(c.axis.start, "START");
}

TEST(UdpInputConfig, TextFormAndOtherFormats) {
  const UdpInputConfig t = parse(R"(udp:
  port: 5000
  axis:
    encoding: text
    separator: ","
    terminator: "\n"
    raw_range: [0, 1023]
    axes: [{axis: heave, min: -0.05, max: 0.05, prefix: H}]
)");
  EXPECT_EQ(t.axis.raw_min, 0.0);
  EXPECT_EQ(t.axis.raw_max, 1023.0);
  EXPECT_EQ(t.axis.channels[0].prefix, "H");
  EXPECT_EQ(parse("udp: {enabled: true, port: 5000, format: dof}\n").format, PacketFormat::kDof);
  EXPECT_EQ(parse("udp: {enabled: true, port: 5000, format: json}\n").format, PacketFormat::kJson);
}

TEST(UdpInputConfig, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of("udp: {enabled: true, format: dof}\n"),
            "stewartd.yaml:1: udp.port: missing required key");
  EXPECT_EQ(error_of("udp:\n  port: 70000\n"), "stewartd.yaml:2: udp.port: 70000 is outside 1..65535");
  EXPECT_EQ(
      error_of("udp:\n  bind: localhost\n"),
      "stewartd.yaml:2: udp.bind: 'localhost' is not an IPv4 or IPv6 address (host names are not resolved)");
  EXPECT_EQ(
      error_of("udp:\n  allow:\n    - 192.168.1.5/24\n"),
      "stewartd.yaml:3: udp.allow[0]: '192.168.1.5/24': host bits are set after the /24 prefix (did you mean "
      "192.168.1.0/24?)");
  EXPECT_EQ(error_of("udp:\n  receive_buffer_kib: 2\n"),
            "stewartd.yaml:2: udp.receive_buffer_kib: 2 is outside 4..65536 KiB");
  EXPECT_EQ(error_of("udp:\n  format: csv\n"),
            "stewartd.yaml:2: udp.format: 'csv': expected axis, json or dof");
  EXPECT_EQ(error_of("udp:\n  format: dof\n  axis: {encoding: u8}\n"),
            "stewartd.yaml:3: udp.axis: only taken with format: axis (format is dof)");
  EXPECT_EQ(error_of("udp:\n  enabled: true\n  port: 1\n  axis:\n    encoding: u12\n"),
            "stewartd.yaml:5: udp.axis.encoding: 'u12': expected u8, u16, u24, u32, f32 or text");
  EXPECT_EQ(error_of("udp:\n  port: 1\n  axis:\n    encoding: u8\n    axes:\n      - {axis: surge, min: 0.1, "
                     "max: -0.1}\n"),
            "stewartd.yaml:6: udp.axis.axes[0].max: must be above min (0.1 m), got -0.1 m");
  EXPECT_EQ(
      error_of(
          "udp:\n  port: 1\n  axis:\n    encoding: u8\n    axes:\n      - {axis: roll, min: -10, max: 10}\n"
          "      - {axis: roll, min: -10, max: 10}\n"),
      "stewartd.yaml:7: udp.axis.axes[1].axis: roll is mapped twice");
  EXPECT_EQ(
      error_of(
          "udp:\n  port: 1\n  axis:\n    encoding: u8\n    axes:\n      - {axis: lift, min: -1, max: 1}\n"),
      "stewartd.yaml:6: udp.axis.axes[0].axis: 'lift': expected surge, sway, heave, roll, pitch or yaw");
  EXPECT_EQ(error_of("udp:\n  port: 1\n  axis:\n    encoding: u8\n    header: [1, 256]\n    axes: []\n"),
            "stewartd.yaml:5: udp.axis.header[1]: byte value 256 outside 0..255");
  EXPECT_EQ(error_of("udp:\n  port: 1\n  axis:\n    encoding: u8\n    separator: ','\n"),
            "stewartd.yaml:5: udp.axis.separator: unknown key (allowed: encoding, byte_order, header, "
            "trailer, axes, "
            "start, stop)");
  EXPECT_EQ(
      error_of("udp:\n  port: 1\n  axis:\n    encoding: text\n    axes: [{axis: roll, min: -1, max: 1}, "
               "{axis: yaw, min: -1, max: 1}]\n"),
      "stewartd.yaml:4: udp.axis: text form: set a separator or a prefix on every axis after the first");
  EXPECT_EQ(
      error_of(
          "udp:\n  engage_park: true\n  port: 1\n  axis:\n    encoding: u8\n    axes: [{axis: roll, min: -1, "
          "max: 1}]\n"),
      "stewartd.yaml:2: udp.engage_park: true, but axis.start and axis.stop are both empty");
}

}  // namespace
}  // namespace stewart::inputs
