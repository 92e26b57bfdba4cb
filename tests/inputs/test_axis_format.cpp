// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The axis-string decoder against hand-written bytes: every width and byte order, float32, the text
// form, header / trailer mismatches, short and long packets, start / stop strings; then encode/decode
// round trips and hostile bytes (property: --count/--seed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "stewart/inputs/axis_format.hpp"
#include "support/property_args.hpp"

namespace stewart::inputs {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
using Bytes = std::vector<std::uint8_t>;

Bytes bytes(std::initializer_list<int> values) {
  Bytes b;
  for (int v : values) b.push_back(static_cast<std::uint8_t>(v));
  return b;
}
Bytes text(const std::string& s) {
  return Bytes(s.begin(), s.end());
}

/// surge +-0.1 m, roll +-10 deg: a two-axis binary format.
AxisFormat two_axes(AxisEncoding encoding, ByteOrder order, std::string header = "",
                    std::string trailer = "") {
  AxisFormat f;
  f.encoding = encoding;
  f.byte_order = order;
  f.header = std::move(header);
  f.trailer = std::move(trailer);
  if (full_scale(encoding) > 0) {
    f.raw_min = 0;
    f.raw_max = full_scale(encoding);
  }
  f.channels = {{Axis::kSurge, -0.1, 0.1, ""}, {Axis::kRoll, -10 * kDeg, 10 * kDeg, ""}};
  return f;
}

DecodeResult decode(const Bytes& b, const AxisFormat& f) {
  return decode_axis_packet(b, f);
}

double surge(const DecodeResult& r) {
  return r.sample.values[static_cast<std::size_t>(Axis::kSurge)];
}
double roll(const DecodeResult& r) {
  return r.sample.values[static_cast<std::size_t>(Axis::kRoll)];
}

TEST(AxisFormat, U8ZeroIsMinimumFullScaleIsMaximumOtherAxesNeutral) {
  const AxisFormat f = two_axes(AxisEncoding::kU8, ByteOrder::kBig, "AB", "\n");
  const DecodeResult r = decode(bytes({'A', 'B', 0x00, 0xFF, '\n'}), f);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  EXPECT_EQ(r.sample.kind, InputSample::Kind::kAxisValues);
  EXPECT_DOUBLE_EQ(surge(r), -0.1);
  EXPECT_DOUBLE_EQ(roll(r), 10 * kDeg);
  for (Axis a : {Axis::kSway, Axis::kHeave, Axis::kPitch, Axis::kYaw}) {
    EXPECT_EQ(r.sample.values[static_cast<std::size_t>(a)], 0.0) << to_string(a);
  }
  // 128 of 255: just above the middle.
  EXPECT_DOUBLE_EQ(surge(decode(bytes({'A', 'B', 128, 0, '\n'}), f)), -0.1 + 128.0 / 255.0 * 0.2);
}

TEST(AxisFormat, U16BigAndLittleEndian) {
  const Bytes b = bytes({0x12, 0x34, 0xFF, 0xFF});
  const DecodeResult big = decode(b, two_axes(AxisEncoding::kU16, ByteOrder::kBig));
  const DecodeResult little = decode(b, two_axes(AxisEncoding::kU16, ByteOrder::kLittle));
  ASSERT_TRUE(big.ok() && little.ok());
  EXPECT_DOUBLE_EQ(surge(big), -0.1 + 0x1234 / 65535.0 * 0.2);
  EXPECT_DOUBLE_EQ(surge(little), -0.1 + 0x3412 / 65535.0 * 0.2);
  EXPECT_DOUBLE_EQ(roll(big), 10 * kDeg);
}

TEST(AxisFormat, U24BigAndLittleEndian) {
  const Bytes b = bytes({0x01, 0x02, 0x03, 0x00, 0x00, 0x00});
  EXPECT_DOUBLE_EQ(surge(decode(b, two_axes(AxisEncoding::kU24, ByteOrder::kBig))),
                   -0.1 + 0x010203 / 16777215.0 * 0.2);
  EXPECT_DOUBLE_EQ(surge(decode(b, two_axes(AxisEncoding::kU24, ByteOrder::kLittle))),
                   -0.1 + 0x030201 / 16777215.0 * 0.2);
  EXPECT_DOUBLE_EQ(roll(decode(b, two_axes(AxisEncoding::kU24, ByteOrder::kBig))), -10 * kDeg);
}

TEST(AxisFormat, U32BigAndLittleEndian) {
  const Bytes b = bytes({0x80, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF});
  EXPECT_DOUBLE_EQ(surge(decode(b, two_axes(AxisEncoding::kU32, ByteOrder::kBig))),
                   -0.1 + 2147483648.0 / 4294967295.0 * 0.2);
  EXPECT_DOUBLE_EQ(surge(decode(b, two_axes(AxisEncoding::kU32, ByteOrder::kLittle))),
                   -0.1 + 128.0 / 4294967295.0 * 0.2);
  EXPECT_DOUBLE_EQ(roll(decode(b, two_axes(AxisEncoding::kU32, ByteOrder::kLittle))), 10 * kDeg);
}

TEST(AxisFormat, Float32MinusOneToOneAndRefusesNanAndOutOfRange) {
  const AxisFormat big = two_axes(AxisEncoding::kFloat32, ByteOrder::kBig);
  const AxisFormat little = two_axes(AxisEncoding::kFloat32, ByteOrder::kLittle);
  // -1.0f = BF 80 00 00, 0.5f = 3F 00 00 00
  const DecodeResult b = decode(bytes({0xBF, 0x80, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00}), big);
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(surge(b), -0.1);
  EXPECT_DOUBLE_EQ(roll(b), 5 * kDeg);
  const DecodeResult l = decode(bytes({0x00, 0x00, 0x80, 0xBF, 0x00, 0x00, 0x00, 0x00}), little);
  ASSERT_TRUE(l.ok());
  EXPECT_DOUBLE_EQ(surge(l), -0.1);
  EXPECT_DOUBLE_EQ(roll(l), 0.0);  // 0.0f: mid-range is neutral
  EXPECT_EQ(decode(bytes({0x7F, 0xC0, 0x00, 0x00, 0, 0, 0, 0}), big).error, DecodeError::kNotFinite);
  EXPECT_EQ(decode(bytes({0x7F, 0x80, 0x00, 0x00, 0, 0, 0, 0}), big).error, DecodeError::kNotFinite);
  EXPECT_EQ(decode(bytes({0x40, 0x00, 0x00, 0x00, 0, 0, 0, 0}), big).error,
            DecodeError::kOutOfRange);  // 2.0f
}

TEST(AxisFormat, BinaryHeaderTrailerAndLengthMismatchesHaveTheirReasons) {
  const AxisFormat f = two_axes(AxisEncoding::kU16, ByteOrder::kBig, "\xAA\x55", "\r\n");
  ASSERT_TRUE(decode(bytes({0xAA, 0x55, 0, 0, 0, 0, '\r', '\n'}), f).ok());
  EXPECT_EQ(decode(bytes({0xAA, 0x54, 0, 0, 0, 0, '\r', '\n'}), f).error, DecodeError::kBadHeader);
  EXPECT_EQ(decode(bytes({0x00}), f).error, DecodeError::kBadHeader);
  EXPECT_EQ(decode(bytes({0xAA}), f).error, DecodeError::kTooShort);
  EXPECT_EQ(decode(bytes({}), f).error, DecodeError::kTooShort);
  EXPECT_EQ(decode(bytes({0xAA, 0x55, 0, 0, 0, 0, '\r'}), f).error, DecodeError::kTooShort);
  EXPECT_EQ(decode(bytes({0xAA, 0x55, 0, 0, 0, 0, '\r', '\n', 0}), f).error, DecodeError::kTooLong);
  EXPECT_EQ(decode(bytes({0xAA, 0x55, 0, 0, 0, 0, '\n', '\r'}), f).error, DecodeError::kBadTrailer);
  // A failed decode carries no values.
  EXPECT_EQ(surge(decode(bytes({0xAA, 0x55, 0, 0, 0, 0, '\n', '\r'}), f)), 0.0);
}

AxisFormat text_format() {
  AxisFormat f;
  f.encoding = AxisEncoding::kText;
  f.header = "S~";
  f.trailer = "~E";
  f.separator = ",";
  f.terminator = "\n";
  f.raw_min = 0;
  f.raw_max = 1000;
  f.channels = {{Axis::kHeave, -0.05, 0.05, "H"}, {Axis::kPitch, -8 * kDeg, 8 * kDeg, "P"}};
  return f;
}

TEST(AxisFormat, TextFormWithHeaderPrefixSeparatorTerminatorTrailer) {
  const AxisFormat f = text_format();
  const DecodeResult r = decode(text("S~H250,P1000\n~E"), f);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  EXPECT_DOUBLE_EQ(r.sample.values[static_cast<std::size_t>(Axis::kHeave)], -0.025);
  EXPECT_DOUBLE_EQ(r.sample.values[static_cast<std::size_t>(Axis::kPitch)], 8 * kDeg);
  // Decimal fractions and an explicit plus sign.
  EXPECT_DOUBLE_EQ(decode(text("S~H+500.0,P0\n~E"), f).sample.values[static_cast<std::size_t>(Axis::kHeave)],
                   0.0);

  EXPECT_EQ(decode(text("X~H250,P1000\n~E"), f).error, DecodeError::kBadHeader);
  EXPECT_EQ(decode(text("S~H250,P1000\n~X"), f).error, DecodeError::kBadTrailer);
  EXPECT_EQ(decode(text("S~H250;P1000\n~E"), f).error, DecodeError::kBadSeparator);
  EXPECT_EQ(decode(text("S~H250,Q1000\n~E"), f).error, DecodeError::kBadSeparator);  // wrong axis prefix
  EXPECT_EQ(decode(text("S~H250,P1000~E"), f).error, DecodeError::kTooShort);        // no terminator
  EXPECT_EQ(decode(text("S~H250,P1000\r~E"), f).error, DecodeError::kBadSeparator);  // wrong terminator
  EXPECT_EQ(decode(text("S~H250~E"), f).error, DecodeError::kTooShort);              // one value missing
  EXPECT_EQ(decode(text("S~H250,P1000\n5~E"), f).error, DecodeError::kTooLong);
  EXPECT_EQ(decode(text("S~Hx,P1000\n~E"), f).error, DecodeError::kBadNumber);
  EXPECT_EQ(decode(text("S~H1001,P1000\n~E"), f).error, DecodeError::kOutOfRange);
  EXPECT_EQ(decode(text("S~Hnan,P1000\n~E"), f).error, DecodeError::kNotFinite);
  EXPECT_EQ(decode(text("S~H1e999,P1000\n~E"), f).error, DecodeError::kOutOfRange);
  EXPECT_EQ(decode(text("S~"), f).error, DecodeError::kTooShort);
}

TEST(AxisFormat, StartAndStopStringsAreEngageAndPark) {
  AxisFormat f = two_axes(AxisEncoding::kU8, ByteOrder::kBig);
  f.start = "START";
  f.stop = "STOP";
  EXPECT_EQ(decode(text("START"), f).sample.kind, InputSample::Kind::kEngage);
  EXPECT_EQ(decode(text("STOP"), f).sample.kind, InputSample::Kind::kPark);
  EXPECT_EQ(decode(text("STOPP"), f).error, DecodeError::kTooLong);
  EXPECT_EQ(decode(text("ST"), f).sample.kind, InputSample::Kind::kAxisValues);  // two u8 values
}

std::vector<AxisFormat> every_format() {
  std::vector<AxisFormat> formats;
  for (AxisEncoding e : {AxisEncoding::kU8, AxisEncoding::kU16, AxisEncoding::kU24, AxisEncoding::kU32,
                         AxisEncoding::kFloat32}) {
    for (ByteOrder o : {ByteOrder::kBig, ByteOrder::kLittle}) {
      AxisFormat f = two_axes(e, o, "H", "T");
      f.channels = {{Axis::kRoll, -15 * kDeg, 15 * kDeg, ""},
                    {Axis::kPitch, -12 * kDeg, 12 * kDeg, ""},
                    {Axis::kHeave, -0.08, 0.08, ""},
                    {Axis::kYaw, -20 * kDeg, 20 * kDeg, ""},
                    {Axis::kSurge, -0.1, 0.1, ""},
                    {Axis::kSway, -0.06, 0.09, ""}};
      formats.push_back(f);
    }
  }
  AxisFormat t = text_format();
  t.channels.push_back({Axis::kSway, -0.1, 0.1, "W"});
  formats.push_back(t);
  t.raw_min = -1;
  t.raw_max = 1;
  formats.push_back(t);
  return formats;
}

TEST(AxisFormat, EncodeDecodeRoundTripWithinOneQuantum) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  for (const AxisFormat& f : every_format()) {
    for (std::uint64_t k = 0; k < args.count / 20 + 1; ++k) {
      AxisValues v{};
      for (const auto& c : f.channels) {
        v[static_cast<std::size_t>(c.axis)] = std::uniform_real_distribution<double>(c.min, c.max)(rng);
      }
      std::uint8_t buffer[256];
      const std::size_t n = encode_axis_packet(v, f, buffer);
      ASSERT_GT(n, 0u);
      const DecodeResult r = decode_axis_packet(std::span<const std::uint8_t>(buffer, n), f);
      ASSERT_TRUE(r.ok()) << to_string(f.encoding) << " case " << k << " seed " << args.seed << ": "
                          << to_string(r.error);
      for (const auto& c : f.channels) {
        // Integers: half a step of the raw range; float32: its relative precision; text: 6 decimals.
        const double span = c.max - c.min;
        const double fs = full_scale(f.encoding);
        const double tol = fs > 0                                 ? span / fs * 0.5 + 1e-12
                           : f.encoding == AxisEncoding::kFloat32 ? span * 1e-7
                           : f.raw_max - f.raw_min >= 100         ? span / (f.raw_max - f.raw_min) * 0.5
                                                                  : span * 1e-6;
        EXPECT_NEAR(r.sample.values[static_cast<std::size_t>(c.axis)], v[static_cast<std::size_t>(c.axis)],
                    tol)
            << to_string(f.encoding) << " " << to_string(c.axis) << " case " << k;
      }
    }
  }
}

TEST(AxisFormat, HostileBytesGiveAReasonOrValuesInsideTheRanges) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed + 1);
  const auto formats = every_format();
  std::uint8_t buffer[64];
  for (std::uint64_t k = 0; k < args.count; ++k) {
    const AxisFormat& f = formats[k % formats.size()];
    const std::size_t n = rng() % sizeof(buffer);
    for (std::size_t i = 0; i < n; ++i) buffer[i] = static_cast<std::uint8_t>(rng());
    // Half the cases start from a valid packet with one byte changed or the length changed.
    std::size_t len = n;
    if (k % 2 == 0) {
      len = encode_axis_packet(AxisValues{}, f, buffer);
      if (len > 0) buffer[rng() % len] = static_cast<std::uint8_t>(rng());
      len = std::min<std::size_t>(sizeof(buffer), len + (rng() % 3) - 1);
    }
    const DecodeResult r = decode_axis_packet(std::span<const std::uint8_t>(buffer, len), f);
    if (!r.ok()) {
      ASSERT_NE(std::string(to_string(r.error)), "unknown");
      continue;
    }
    for (const auto& c : f.channels) {
      const double v = r.sample.values[static_cast<std::size_t>(c.axis)];
      ASSERT_TRUE(std::isfinite(v) && v >= c.min - 1e-12 && v <= c.max + 1e-12)
          << "case " << k << " seed " << args.seed << " " << to_string(c.axis) << " = " << v;
    }
  }
}

}  // namespace
}  // namespace stewart::inputs

STEWART_PROPERTY_MAIN()
