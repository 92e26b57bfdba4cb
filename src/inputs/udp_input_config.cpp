// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/udp_input_config.hpp"

#include <arpa/inet.h>

#include <cmath>

#include <fmt/format.h>

namespace stewart::inputs {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxTranslation = 1.0;  // [m] sanity bound on an axis range
constexpr double kMaxRotationDeg = 90.0;

/// A literal byte string: a YAML string taken as its bytes, or a list of byte values 0..255.
std::string literal_bytes(const ConfigNode& parent, const std::string& key) {
  const auto node = parent.find(key);
  if (!node) return {};
  if (!node->is_sequence()) return node->as_string();
  std::string bytes;
  for (std::size_t i = 0; i < node->size(); ++i) {
    const ConfigNode b = node->at(i);
    const int v = b.as_int();
    if (v < 0 || v > 255) throw b.error(fmt::format("byte value {} outside 0..255", v));
    bytes.push_back(static_cast<char>(v));
  }
  if (bytes.size() > 64) throw node->error("longer than 64 bytes");
  return bytes;
}

AxisEncoding parse_encoding(const ConfigNode& node) {
  const std::string name = node.get_string("encoding");
  for (AxisEncoding e : {AxisEncoding::kU8, AxisEncoding::kU16, AxisEncoding::kU24, AxisEncoding::kU32,
                         AxisEncoding::kFloat32, AxisEncoding::kText}) {
    if (name == to_string(e)) return e;
  }
  throw node.error_at("encoding", fmt::format("'{}': expected u8, u16, u24, u32, f32 or text", name));
}

AxisChannel parse_channel(const ConfigNode& node, bool text) {
  if (text) {
    node.expect_only({"axis", "min", "max", "prefix"});
  } else {
    node.expect_only({"axis", "min", "max"});
  }
  AxisChannel c;
  const std::string name = node.get_string("axis");
  const auto axis = axis_from_string(name);
  if (!axis)
    throw node.error_at("axis", fmt::format("'{}': expected surge, sway, heave, roll, pitch or yaw", name));
  c.axis = *axis;
  const bool rotation = is_rotation(c.axis);
  const double bound = rotation ? kMaxRotationDeg : kMaxTranslation;
  const char* unit = rotation ? "deg" : "m";
  c.min = node.get_double_in("min", -bound, bound);
  c.max = node.get_double_in("max", -bound, bound);
  if (!(c.max > c.min)) {
    throw node.error_at("max", fmt::format("must be above min ({} {}), got {} {}", c.min, unit, c.max, unit));
  }
  if (rotation) {
    c.min *= kPi / 180.0;
    c.max *= kPi / 180.0;
  }
  if (text) c.prefix = literal_bytes(node, "prefix");
  return c;
}

AxisFormat parse_axis_format(const ConfigNode& node) {
  AxisFormat f;
  f.encoding = parse_encoding(node);
  const bool text = f.encoding == AxisEncoding::kText;
  if (text) {
    node.expect_only(
        {"encoding", "header", "trailer", "separator", "terminator", "raw_range", "axes", "start", "stop"});
  } else if (f.encoding == AxisEncoding::kFloat32) {
    node.expect_only({"encoding", "byte_order", "header", "trailer", "raw_range", "axes", "start", "stop"});
  } else {
    node.expect_only({"encoding", "byte_order", "header", "trailer", "axes", "start", "stop"});
  }
  if (!text) {
    const std::string order = node.get_string("byte_order", "big");
    if (order == "big") {
      f.byte_order = ByteOrder::kBig;
    } else if (order == "little") {
      f.byte_order = ByteOrder::kLittle;
    } else {
      throw node.error_at("byte_order", fmt::format("'{}': expected big or little", order));
    }
  }
  f.header = literal_bytes(node, "header");
  f.trailer = literal_bytes(node, "trailer");
  f.start = literal_bytes(node, "start");
  f.stop = literal_bytes(node, "stop");
  if (!f.start.empty() && f.start == f.stop) throw node.error_at("stop", "must differ from start");
  if (text) {
    f.separator = literal_bytes(node, "separator");
    f.terminator = literal_bytes(node, "terminator");
  }
  if (const double full = full_scale(f.encoding); full > 0) {
    f.raw_min = 0.0;
    f.raw_max = full;
  } else if (const auto range = node.find("raw_range")) {
    const auto r = range->as_doubles(2);
    if (!(r[1] > r[0]))
      throw range->error(fmt::format("[{}, {}]: the second value must be above the first", r[0], r[1]));
    f.raw_min = r[0];
    f.raw_max = r[1];
  }
  const ConfigNode axes = node.at("axes");
  if (!axes.is_sequence() || axes.size() == 0 || axes.size() > kAxes) {
    throw axes.error(
        "expected a list of 1..6 axes in packet order, e.g. [{axis: surge, min: -0.1, max: 0.1}]");
  }
  bool used[kAxes] = {};
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const ConfigNode entry = axes.at(i);
    AxisChannel c = parse_channel(entry, text);
    if (used[static_cast<std::size_t>(c.axis)]) {
      throw entry.error_at("axis", fmt::format("{} is mapped twice", to_string(c.axis)));
    }
    used[static_cast<std::size_t>(c.axis)] = true;
    f.channels.push_back(std::move(c));
  }
  if (text && f.channels.size() > 1 && f.separator.empty()) {
    bool prefixed = true;
    for (std::size_t i = 1; i < f.channels.size(); ++i) prefixed = prefixed && !f.channels[i].prefix.empty();
    if (!prefixed) throw node.error("text form: set a separator or a prefix on every axis after the first");
  }
  return f;
}

}  // namespace

const char* to_string(PacketFormat format) noexcept {
  switch (format) {
    case PacketFormat::kAxis:
      return "axis";
    case PacketFormat::kJson:
      return "json";
    case PacketFormat::kDof:
      return "dof";
  }
  return "unknown";
}

UdpInputConfig parse_udp_input_config(const ConfigNode& node) {
  node.expect_only({"enabled", "bind", "port", "allow", "max_rate_hz", "burst", "receive_buffer_kib",
                    "engage_park", "format", "axis"});
  UdpInputConfig c;
  c.enabled = node.get_bool("enabled", false);
  c.bind = node.get_string("bind", c.bind);
  unsigned char scratch[16];
  if (inet_pton(AF_INET, c.bind.c_str(), scratch) != 1 && inet_pton(AF_INET6, c.bind.c_str(), scratch) != 1) {
    throw node.error_at(
        "bind", fmt::format("'{}' is not an IPv4 or IPv6 address (host names are not resolved)", c.bind));
  }
  if (node.has("port") || c.enabled) {
    const int port = node.get_int("port");
    if (port < 1 || port > 65535) throw node.error_at("port", fmt::format("{} is outside 1..65535", port));
    c.port = static_cast<std::uint16_t>(port);
  }
  std::string error;
  if (const auto allow = node.find("allow")) {
    if (!allow->is_sequence() || allow->size() == 0) {
      throw allow->error(
          "expected a non-empty list of addresses or networks, e.g. [127.0.0.1, 192.168.1.0/24]");
    }
    for (std::size_t i = 0; i < allow->size(); ++i) {
      const ConfigNode entry = allow->at(i);
      const auto net = IpNetwork::parse(entry.as_string(), error);
      if (!net) throw entry.error(error);
      c.allow.push_back(*net);
    }
  } else {
    c.allow.push_back(*IpNetwork::parse("127.0.0.1/32", error));
    c.allow.push_back(*IpNetwork::parse("::1/128", error));
  }
  c.max_rate_hz = node.get_double_in("max_rate_hz", 1.0, 100000.0, c.max_rate_hz);
  c.burst = node.get_double_in("burst", 1.0, 10000.0, c.burst);
  if (node.has("receive_buffer_kib")) {
    const int kib = node.get_int("receive_buffer_kib");
    if (kib < 4 || kib > 65536) {
      throw node.error_at("receive_buffer_kib", fmt::format("{} is outside 4..65536 KiB", kib));
    }
    c.receive_buffer_kib = kib;
  }
  c.engage_park = node.get_bool("engage_park", false);
  const std::string format = node.get_string("format", "axis");
  if (format == "axis") {
    c.format = PacketFormat::kAxis;
  } else if (format == "json") {
    c.format = PacketFormat::kJson;
  } else if (format == "dof") {
    c.format = PacketFormat::kDof;
  } else {
    throw node.error_at("format", fmt::format("'{}': expected axis, json or dof", format));
  }
  if (c.format == PacketFormat::kAxis) {
    if (node.has("axis") || c.enabled) c.axis = parse_axis_format(node.at("axis"));
  } else if (node.has("axis")) {
    throw node.error_at("axis", fmt::format("only taken with format: axis (format is {})", format));
  }
  if (c.engage_park && c.format == PacketFormat::kAxis && c.axis.start.empty() && c.axis.stop.empty()) {
    throw node.error_at("engage_park", "true, but axis.start and axis.stop are both empty");
  }
  return c;
}

}  // namespace stewart::inputs
