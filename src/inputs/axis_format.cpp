// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/axis_format.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <system_error>

#include "byte_codec.hpp"

namespace stewart::inputs {
namespace {

using Bytes = std::span<const std::uint8_t>;

bool equals(Bytes packet, const std::string& literal) noexcept {
  return !literal.empty() && packet.size() == literal.size() &&
         std::memcmp(packet.data(), literal.data(), literal.size()) == 0;
}

bool starts_with(Bytes bytes, std::size_t at, const std::string& literal) noexcept {
  return bytes.size() >= at + literal.size() &&
         std::memcmp(bytes.data() + at, literal.data(), literal.size()) == 0;
}

/// kBadHeader when the packet does not begin with the header, kTooShort when it ends inside it.
DecodeError check_header(Bytes p, const std::string& header) noexcept {
  const std::size_t n = std::min(p.size(), header.size());
  if (n > 0 && std::memcmp(p.data(), header.data(), n) != 0) return DecodeError::kBadHeader;
  return p.size() < header.size() ? DecodeError::kTooShort : DecodeError::kNone;
}

/// Maps a raw value onto the channel's range; kOutOfRange outside [raw_min, raw_max].
DecodeError to_axis(double raw, const AxisFormat& f, const AxisChannel& c, double& out) noexcept {
  if (!std::isfinite(raw)) return DecodeError::kNotFinite;
  if (raw < f.raw_min || raw > f.raw_max) return DecodeError::kOutOfRange;
  out = c.min + (raw - f.raw_min) / (f.raw_max - f.raw_min) * (c.max - c.min);
  return DecodeError::kNone;
}

/// The raw value of `value` on the channel's range, clipped to [raw_min, raw_max].
double to_raw(double value, const AxisFormat& f, const AxisChannel& c) noexcept {
  double fraction = (value - c.min) / (c.max - c.min);
  if (!std::isfinite(fraction)) fraction = 0.5;
  fraction = std::clamp(fraction, 0.0, 1.0);
  return f.raw_min + fraction * (f.raw_max - f.raw_min);
}

DecodeError decode_binary(Bytes p, const AxisFormat& f, AxisValues& values) noexcept {
  const std::size_t width = value_bytes(f.encoding);
  const std::size_t need = f.header.size() + width * f.channels.size() + f.trailer.size();
  if (const DecodeError e = check_header(p, f.header); e != DecodeError::kNone) return e;
  if (p.size() < need) return DecodeError::kTooShort;
  if (p.size() > need) return DecodeError::kTooLong;
  if (!starts_with(p, need - f.trailer.size(), f.trailer)) return DecodeError::kBadTrailer;
  const bool big = f.byte_order == ByteOrder::kBig;
  const std::uint8_t* at = p.data() + f.header.size();
  for (const AxisChannel& c : f.channels) {
    const double raw = f.encoding == AxisEncoding::kFloat32
                           ? static_cast<double>(detail::read_float32(at, big))
                           : static_cast<double>(detail::read_unsigned(at, width, big));
    at += width;
    const DecodeError e = to_axis(raw, f, c, values[static_cast<std::size_t>(c.axis)]);
    if (e != DecodeError::kNone) return e;
  }
  return DecodeError::kNone;
}

DecodeError decode_text(Bytes p, const AxisFormat& f, AxisValues& values) noexcept {
  if (const DecodeError e = check_header(p, f.header); e != DecodeError::kNone) return e;
  if (p.size() < f.header.size() + f.trailer.size()) return DecodeError::kTooShort;
  const std::size_t end = p.size() - f.trailer.size();
  if (!starts_with(p, end, f.trailer)) return DecodeError::kBadTrailer;
  const char* const text = reinterpret_cast<const char*>(p.data());
  std::size_t at = f.header.size();
  const Bytes body = p.first(end);
  for (std::size_t i = 0; i < f.channels.size(); ++i) {
    const AxisChannel& c = f.channels[i];
    if (i > 0) {
      if (at >= end) return DecodeError::kTooShort;
      if (!starts_with(body, at, f.separator)) return DecodeError::kBadSeparator;
      at += f.separator.size();
    }
    if (!starts_with(body, at, c.prefix))
      return at >= end ? DecodeError::kTooShort : DecodeError::kBadSeparator;
    at += c.prefix.size();
    if (at >= end) return DecodeError::kTooShort;
    if (text[at] == '+') ++at;  // from_chars takes no plus sign; senders often write one
    double raw = 0;
    const auto [next, ec] = std::from_chars(text + at, text + end, raw);
    if (ec == std::errc::result_out_of_range) return DecodeError::kOutOfRange;
    if (ec != std::errc{}) return at >= end ? DecodeError::kTooShort : DecodeError::kBadNumber;
    at = static_cast<std::size_t>(next - text);
    const DecodeError e = to_axis(raw, f, c, values[static_cast<std::size_t>(c.axis)]);
    if (e != DecodeError::kNone) return e;
  }
  if (!starts_with(body, at, f.terminator)) {
    return end - at < f.terminator.size() ? DecodeError::kTooShort : DecodeError::kBadSeparator;
  }
  at += f.terminator.size();
  return at == end ? DecodeError::kNone : DecodeError::kTooLong;
}

/// Appends `literal`; false when it does not fit.
bool put(std::span<std::uint8_t> out, std::size_t& at, std::string_view literal) noexcept {
  if (out.size() - at < literal.size()) return false;
  std::memcpy(out.data() + at, literal.data(), literal.size());
  at += literal.size();
  return true;
}

bool integral_raw_range(const AxisFormat& f) noexcept {
  return f.raw_min == std::floor(f.raw_min) && f.raw_max == std::floor(f.raw_max) &&
         f.raw_max - f.raw_min >= 100;
}

}  // namespace

const char* to_string(AxisEncoding encoding) noexcept {
  switch (encoding) {
    case AxisEncoding::kU8:
      return "u8";
    case AxisEncoding::kU16:
      return "u16";
    case AxisEncoding::kU24:
      return "u24";
    case AxisEncoding::kU32:
      return "u32";
    case AxisEncoding::kFloat32:
      return "f32";
    case AxisEncoding::kText:
      return "text";
  }
  return "unknown";
}

std::size_t value_bytes(AxisEncoding encoding) noexcept {
  switch (encoding) {
    case AxisEncoding::kU8:
      return 1;
    case AxisEncoding::kU16:
      return 2;
    case AxisEncoding::kU24:
      return 3;
    case AxisEncoding::kU32:
    case AxisEncoding::kFloat32:
      return 4;
    case AxisEncoding::kText:
      return 0;
  }
  return 0;
}

double full_scale(AxisEncoding encoding) noexcept {
  switch (encoding) {
    case AxisEncoding::kU8:
      return 255.0;
    case AxisEncoding::kU16:
      return 65535.0;
    case AxisEncoding::kU24:
      return 16777215.0;
    case AxisEncoding::kU32:
      return 4294967295.0;
    case AxisEncoding::kFloat32:
    case AxisEncoding::kText:
      return 0.0;
  }
  return 0.0;
}

DecodeResult decode_axis_packet(std::span<const std::uint8_t> packet, const AxisFormat& format) noexcept {
  DecodeResult result;
  if (equals(packet, format.start)) {
    result.sample.kind = InputSample::Kind::kEngage;
    return result;
  }
  if (equals(packet, format.stop)) {
    result.sample.kind = InputSample::Kind::kPark;
    return result;
  }
  result.sample.kind = InputSample::Kind::kAxisValues;
  result.error = format.encoding == AxisEncoding::kText ? decode_text(packet, format, result.sample.values)
                                                        : decode_binary(packet, format, result.sample.values);
  if (!result.ok()) result.sample.values = {};
  return result;
}

std::size_t encode_axis_packet(const AxisValues& values, const AxisFormat& f,
                               std::span<std::uint8_t> out) noexcept {
  std::size_t at = 0;
  if (!put(out, at, f.header)) return 0;
  const bool big = f.byte_order == ByteOrder::kBig;
  const std::size_t width = value_bytes(f.encoding);
  for (std::size_t i = 0; i < f.channels.size(); ++i) {
    const AxisChannel& c = f.channels[i];
    const double raw = to_raw(values[static_cast<std::size_t>(c.axis)], f, c);
    if (f.encoding == AxisEncoding::kText) {
      if ((i > 0 && !put(out, at, f.separator)) || !put(out, at, c.prefix)) return 0;
      char number[32];
      const auto [end, ec] =
          integral_raw_range(f)
              ? std::to_chars(number, number + sizeof(number), std::llround(raw))
              : std::to_chars(number, number + sizeof(number), raw, std::chars_format::fixed, 6);
      if (ec != std::errc{} ||
          !put(out, at, std::string_view(number, static_cast<std::size_t>(end - number))))
        return 0;
      continue;
    }
    if (out.size() - at < width) return 0;
    if (f.encoding == AxisEncoding::kFloat32) {
      detail::write_float32(out.data() + at, static_cast<float>(raw), big);
    } else {
      detail::write_unsigned(out.data() + at, static_cast<std::uint32_t>(std::llround(raw)), width, big);
    }
    at += width;
  }
  if (f.encoding == AxisEncoding::kText && !put(out, at, f.terminator)) return 0;
  if (!put(out, at, f.trailer)) return 0;
  return at;
}

}  // namespace stewart::inputs
