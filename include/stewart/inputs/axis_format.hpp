// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The "axis string" format of motion software (FlyPT Mover, SimTools, SimHub and the like): every
// packet is [header] value value ... [trailer], one value per configured axis, either binary
// (8/16/24/32-bit unsigned, big or little endian, or float32) or text (decimal numbers with an optional
// per-axis prefix, a separator between values and a terminator). A raw value maps linearly onto the
// axis range: raw_min -> min, raw_max -> max, so with min = -max mid-range is the neutral pose. Two
// optional literal packets, `start` and `stop`, ask for engage and park.
//
// The format is built once at set-up (it owns strings); decode_axis_packet() and encode_axis_packet()
// only read it: noexcept, no allocation, any thread.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stewart/inputs/input_sample.hpp"

namespace stewart::inputs {

enum class AxisEncoding : std::uint8_t { kU8, kU16, kU24, kU32, kFloat32, kText };
const char* to_string(AxisEncoding encoding) noexcept;
/// Bytes per value of a binary encoding (0 for kText).
std::size_t value_bytes(AxisEncoding encoding) noexcept;

enum class ByteOrder : std::uint8_t { kBig, kLittle };

/// One value of the packet: which axis it drives and the axis range it spans.
struct AxisChannel {
  Axis axis = Axis::kSurge;
  double min = -0.1;   ///< axis value at raw_min [m or rad]
  double max = 0.1;    ///< axis value at raw_max [m or rad]
  std::string prefix;  ///< text form only: literal bytes before the number (e.g. "A")
};

struct AxisFormat {
  AxisEncoding encoding = AxisEncoding::kU16;
  ByteOrder byte_order = ByteOrder::kBig;  ///< binary encodings
  std::string header;                      ///< literal bytes at the start (may be empty)
  std::string trailer;                     ///< literal bytes at the end (may be empty)
  std::string separator;                   ///< text form: between two values
  std::string terminator;                  ///< text form: after the last value, before the trailer
  /// Raw value range. Integer encodings: 0 .. 2^bits - 1 (set by the config loader); float32 and
  /// text: configurable, default -1 .. 1. Values outside are refused (kOutOfRange), never clipped.
  double raw_min = -1.0;
  double raw_max = 1.0;
  std::vector<AxisChannel> channels;  ///< in packet order; each axis at most once
  std::string start;                  ///< the whole packet that means "engage" (empty: none)
  std::string stop;                   ///< the whole packet that means "park" (empty: none)
};

/// Full-scale raw value of an integer encoding (255, 65535, 16777215, 4294967295); 0 otherwise.
double full_scale(AxisEncoding encoding) noexcept;

/// Decodes one packet: kEngage / kPark for the start / stop strings, else kAxes with the channels'
/// axes set and the others 0 (neutral).
DecodeResult decode_axis_packet(std::span<const std::uint8_t> packet, const AxisFormat& format) noexcept;

/// Writes the packet for `values` into `out` (test senders, stewart-udp-send). Values outside a
/// channel's range are clipped to it. Returns the bytes written, 0 when `out` is too small.
std::size_t encode_axis_packet(const AxisValues& values, const AxisFormat& format,
                               std::span<std::uint8_t> out) noexcept;

}  // namespace stewart::inputs
