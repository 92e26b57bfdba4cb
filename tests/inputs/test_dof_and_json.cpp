// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The DOF packet and the JSON datagram against hand-written bytes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stewart/inputs/dof_packet.hpp"
#include "stewart/inputs/json_datagram.hpp"

namespace stewart::inputs {
namespace {

using Bytes = std::vector<std::uint8_t>;

double value(const DecodeResult& r, Axis a) {
  return r.sample.values[static_cast<std::size_t>(a)];
}

// roll 1.0, pitch 0.5, yaw -0.25 [rad], surge 0.125, sway -1.0, heave 2.0 [m] (float32 big-endian)
Bytes dof_bytes() {
  return {'S',  'T',  'W',  'D',  1,    0,    0,    0,    0x00, 0x01, 0x02, 0x03,
          0x3F, 0x80, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0xBE, 0x80, 0x00, 0x00,
          0x3E, 0x00, 0x00, 0x00, 0xBF, 0x80, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00};
}

TEST(DofPacket, DecodesHandWrittenBytes) {
  const Bytes b = dof_bytes();
  ASSERT_EQ(b.size(), kDofPacketBytes);
  const DecodeResult r = decode_dof_packet(b);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  EXPECT_EQ(r.sample.kind, InputSample::Kind::kAxisValues);
  EXPECT_TRUE(r.sample.has_sequence);
  EXPECT_EQ(r.sample.sequence, 0x00010203u);
  EXPECT_EQ(value(r, Axis::kRoll), 1.0);
  EXPECT_EQ(value(r, Axis::kPitch), 0.5);
  EXPECT_EQ(value(r, Axis::kYaw), -0.25);
  EXPECT_EQ(value(r, Axis::kSurge), 0.125);
  EXPECT_EQ(value(r, Axis::kSway), -1.0);
  EXPECT_EQ(value(r, Axis::kHeave), 2.0);
}

TEST(DofPacket, EncodeWritesTheDocumentedBytes) {
  AxisValues v{};
  v[static_cast<std::size_t>(Axis::kRoll)] = 1.0;
  v[static_cast<std::size_t>(Axis::kPitch)] = 0.5;
  v[static_cast<std::size_t>(Axis::kYaw)] = -0.25;
  v[static_cast<std::size_t>(Axis::kSurge)] = 0.125;
  v[static_cast<std::size_t>(Axis::kSway)] = -1.0;
  v[static_cast<std::size_t>(Axis::kHeave)] = 2.0;
  std::uint8_t out[40] = {};
  ASSERT_EQ(encode_dof_packet(0x00010203u, v, out), kDofPacketBytes);
  EXPECT_EQ(Bytes(out, out + kDofPacketBytes), dof_bytes());
  EXPECT_EQ(encode_dof_packet(1, v, std::span<std::uint8_t>(out, 35)), 0u);
}

TEST(DofPacket, EachDefectHasItsReason) {
  Bytes b = dof_bytes();
  EXPECT_EQ(decode_dof_packet(Bytes(b.begin(), b.end() - 1)).error, DecodeError::kTooShort);
  EXPECT_EQ(decode_dof_packet(Bytes{}).error, DecodeError::kTooShort);
  Bytes longer = b;
  longer.push_back(0);
  EXPECT_EQ(decode_dof_packet(longer).error, DecodeError::kTooLong);
  Bytes magic = b;
  magic[3] = 'X';
  EXPECT_EQ(decode_dof_packet(magic).error, DecodeError::kBadMagic);
  EXPECT_EQ(decode_dof_packet(Bytes{'A', 'B', 'C', 'D', 'E'}).error, DecodeError::kBadMagic);
  Bytes version = b;
  version[4] = 2;
  EXPECT_EQ(decode_dof_packet(version).error, DecodeError::kBadVersion);
  Bytes reserved = b;
  reserved[6] = 1;
  EXPECT_EQ(decode_dof_packet(reserved).error, DecodeError::kBadReserved);
  Bytes nan = b;
  nan[12 + 4 * 5] = 0x7F;  // heave: 7F 80 00 00 = +inf
  nan[13 + 4 * 5] = 0x80;
  EXPECT_EQ(decode_dof_packet(nan).error, DecodeError::kNotFinite);
}

DecodeResult json(const std::string& text) {
  return decode_json_datagram(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

TEST(JsonDatagram, TheFieldsOfAStreamSample) {
  const DecodeResult r = json(R"({"t": 12.5, "pose": [0.01, -0.02, 1.6, 0.03, -0.04, 0.05]})");
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  EXPECT_EQ(r.sample.kind, InputSample::Kind::kAbsolutePose);
  EXPECT_TRUE(r.sample.has_time);
  EXPECT_EQ(r.sample.time, 12.5);
  EXPECT_EQ(r.sample.values[2], 1.6);
  EXPECT_EQ(r.sample.values[5], 0.05);
  EXPECT_TRUE(json(R"({"cmd": "stream", "t": 1, "pose": [0, 0, 1.6, 0, 0, 0]})").ok());

  EXPECT_EQ(json(R"({"cmd": "move", "pose": [0, 0, 1.6, 0, 0, 0]})").error, DecodeError::kBadJson);
  EXPECT_EQ(json(R"({"cmd": "enable"})").error, DecodeError::kBadJson);
  EXPECT_EQ(json(R"({"t": 1})").error, DecodeError::kBadJson);
  EXPECT_EQ(json(R"({"t": 1, "pose": [0, 0, 1.6, 0, 0]})").error, DecodeError::kBadJson);
  EXPECT_EQ(json(R"({"t": 1, "pose": [0, 0, 1.6, 0, 0, 0], "frame": 3, "x": 1})").error,
            DecodeError::kBadJson);
  EXPECT_EQ(json(R"({"t": 1, "pose": [0, 0, NaN, 0, 0, 0]})").error, DecodeError::kNotFinite);
  EXPECT_EQ(json(R"({"t": 1, "pose": [0, 0, 1e999, 0, 0, 0]})").error, DecodeError::kNotFinite);
  EXPECT_EQ(json(R"({"t": 1, "pose": [0, 0, 11, 0, 0, 0]})").error, DecodeError::kOutOfRange);
  EXPECT_EQ(json(R"([1, 2])").error, DecodeError::kBadJson);
  EXPECT_EQ(json("{\"t\": 1, \"pose\": [0, 0, 1.6").error, DecodeError::kBadJson);
  EXPECT_EQ(json("").error, DecodeError::kBadJson);
}

}  // namespace
}  // namespace stewart::inputs
