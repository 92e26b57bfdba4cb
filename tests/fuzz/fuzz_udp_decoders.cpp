// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the UDP input decoders (axis string in every encoding and byte order plus the text
// form, DOF packet, JSON datagram). The first byte picks the decoder, the rest is the packet. Any
// packet must give exactly one of a reason or a sample, never a crash or hang; a decoded sample has
// finite values, axis values inside their channel's range, and a valid axis packet re-encodes to the
// same values (within one quantum).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "stewart/inputs/axis_format.hpp"
#include "stewart/inputs/dof_packet.hpp"
#include "stewart/inputs/json_datagram.hpp"

namespace {

using namespace stewart::inputs;
using stewart::Axis;

std::vector<AxisFormat> make_formats() {
  std::vector<AxisFormat> formats;
  const std::vector<AxisChannel> channels = {
      {Axis::kRoll, -0.26, 0.26, "R"}, {Axis::kPitch, -0.2, 0.2, "P"}, {Axis::kHeave, -0.08, 0.08, "H"},
      {Axis::kYaw, -0.3, 0.3, "Y"},    {Axis::kSurge, -0.1, 0.1, "X"}, {Axis::kSway, -0.05, 0.09, "W"}};
  for (AxisEncoding e : {AxisEncoding::kU8, AxisEncoding::kU16, AxisEncoding::kU24, AxisEncoding::kU32,
                         AxisEncoding::kFloat32, AxisEncoding::kText}) {
    for (ByteOrder o : {ByteOrder::kBig, ByteOrder::kLittle}) {
      AxisFormat f;
      f.encoding = e;
      f.byte_order = o;
      f.header = o == ByteOrder::kBig ? "A" : "";
      f.trailer = "\n";
      if (full_scale(e) > 0) {
        f.raw_min = 0;
        f.raw_max = full_scale(e);
      } else if (e == AxisEncoding::kText && o == ByteOrder::kLittle) {
        f.raw_min = 0;
        f.raw_max = 1023;  // integer text values
      }
      f.separator = e == AxisEncoding::kText && o == ByteOrder::kBig ? "," : "";
      f.terminator = e == AxisEncoding::kText ? ";" : "";
      f.channels = channels;
      f.start = "START";
      f.stop = "STOP";
      formats.push_back(f);
    }
  }
  return formats;
}

void check_finite(const InputSample& s) {
  for (double v : s.values) {
    if (!std::isfinite(v)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<AxisFormat> formats = make_formats();
  if (size == 0) return 0;
  const std::span<const std::uint8_t> packet(data + 1, size - 1);
  const std::size_t pick = data[0] % (formats.size() + 2);
  DecodeResult r;
  if (pick == formats.size()) {
    r = decode_dof_packet(packet);
  } else if (pick == formats.size() + 1) {
    r = decode_json_datagram(packet);
    if (r.ok() && (r.sample.kind != InputSample::Kind::kAbsolutePose || !std::isfinite(r.sample.time)))
      std::abort();
  } else {
    const AxisFormat& f = formats[pick];
    r = decode_axis_packet(packet, f);
    if (r.ok() && r.sample.kind == InputSample::Kind::kAxisValues) {
      for (const AxisChannel& c : f.channels) {
        const double v = r.sample.values[static_cast<std::size_t>(c.axis)];
        if (!(v >= c.min - 1e-9 && v <= c.max + 1e-9)) std::abort();
      }
      std::uint8_t out[512];
      const std::size_t n = encode_axis_packet(r.sample.values, f, out);
      if (n == 0) std::abort();
      const DecodeResult again = decode_axis_packet(std::span<const std::uint8_t>(out, n), f);
      if (!again.ok()) std::abort();
      for (const AxisChannel& c : f.channels) {
        const std::size_t a = static_cast<std::size_t>(c.axis);
        if (std::abs(again.sample.values[a] - r.sample.values[a]) > (c.max - c.min) * 1e-3) std::abort();
      }
    }
  }
  if (r.ok()) {
    check_finite(r.sample);
  } else if (r.error >= DecodeError::kCount) {
    std::abort();
  }
  return 0;
}
