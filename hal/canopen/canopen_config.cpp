// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/canopen_config.hpp"

#include <fmt/format.h>

#include "hal/canopen/drive_objects.hpp"

namespace stewart::canopen {

CanopenConfig::CanopenConfig() {
  for (std::size_t i = 0; i < kLegs; ++i) drives[i].node_id = static_cast<NodeId>(i + 1);
}

BusLoadInput CanopenConfig::bus_load_input() const noexcept {
  BusLoadInput in;
  in.bitrate = bitrate;
  in.cycle_us = cycle_us;
  in.drives = static_cast<std::uint32_t>(kLegs);
  in.master_heartbeat_ms = master_heartbeat_ms;
  in.drive_heartbeat_ms = drive_heartbeat_ms;
  return in;
}

namespace {
/// The typed values a `sdo:` entry can carry: config name, range and size on the wire (little-endian).
struct SdoTypeInfo {
  SdoType type;
  const char* name;
  std::int64_t lo, hi;
  std::size_t size;  ///< bytes; 0 = variable (string)
};
constexpr SdoTypeInfo kSdoTypes[] = {
    {SdoType::kI8, "i8", -128, 127, 1},
    {SdoType::kU8, "u8", 0, 0xFF, 1},
    {SdoType::kI16, "i16", -32768, 32767, 2},
    {SdoType::kU16, "u16", 0, 0xFFFF, 2},
    {SdoType::kI32, "i32", -2147483648ll, 2147483647ll, 4},
    {SdoType::kU32, "u32", 0, 0xFFFFFFFFll, 4},
    {SdoType::kString, "string", 0, 0, 0},
};

const SdoTypeInfo& info_of(SdoType type) noexcept {
  for (const auto& t : kSdoTypes)
    if (t.type == type) return t;
  return kSdoTypes[std::size(kSdoTypes) - 1];
}
}  // namespace

const char* to_string(SdoType type) noexcept { return info_of(type).name; }

const char* to_string(EncoderKind kind) noexcept {
  return kind == EncoderKind::kIncremental ? "incremental" : "absolute";
}

bool supported_homing_method(std::int8_t method) noexcept {
  namespace m = homing_method;
  return method == m::kNegativeLimitIndex || method == m::kHomeSwitchIndex ||
         method == m::kNegativeLimitEdge || method == m::kHomeSwitchEdge ||
         method == m::kCurrentPositionOld || method == m::kCurrentPosition;
}

bool interpolation_period(std::uint32_t cycle_us, InterpolationPeriod& out) noexcept {
  std::uint32_t divisor = 1000;  // exponent -3: value in ms
  for (int exponent = -3; exponent >= -6; --exponent, divisor /= 10) {
    if (cycle_us % divisor == 0 && cycle_us / divisor >= 1 && cycle_us / divisor <= 255) {
      out.value = static_cast<std::uint8_t>(cycle_us / divisor);
      out.exponent = static_cast<std::int8_t>(exponent);
      return true;
    }
  }
  return false;
}

std::int64_t integer_of(const ConfigNode& node, std::int64_t lo, std::int64_t hi) {
  const std::string text = node.as_string();
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used, 0);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size())
    throw node.error(fmt::format("expected an integer (or 0x hex), got '{}'", text));
  if (v < lo || v > hi)
    throw node.error(fmt::format("value {} outside the allowed range [{}, {}]", text, lo, hi));
  return v;
}

std::uint32_t u32_of(const ConfigNode& node) {
  return static_cast<std::uint32_t>(integer_of(node, 0, 0xFFFFFFFFll));
}

namespace {
int int_in(const ConfigNode& node, const std::string& key, int lo, int hi, int fallback) {
  const int v = node.get_int(key, fallback);
  if (v < lo || v > hi)
    throw node.error_at(key, fmt::format("value {} outside the allowed range [{}, {}]", v, lo, hi));
  return v;
}

/// The value whose name is the node's text; the error lists every allowed name.
template <typename Range, typename NameOf, typename ValueOf>
auto pick_named(const ConfigNode& node, const Range& items, NameOf name_of, ValueOf value_of) {
  const std::string text = node.as_string();
  std::string allowed;
  for (const auto& item : items) {
    if (text == name_of(item)) return value_of(item);
    allowed += allowed.empty() ? name_of(item) : std::string(" | ") + name_of(item);
  }
  throw node.error(fmt::format("'{}': expected {}", text, allowed));
}

template <typename Enum>
Enum named_option(const ConfigNode& node, std::initializer_list<std::pair<const char*, Enum>> names) {
  return pick_named(node, names, [](const auto& p) { return p.first; }, [](const auto& p) { return p.second; });
}

SdoType sdo_type_of(const ConfigNode& node) {
  return pick_named(node, kSdoTypes, [](const SdoTypeInfo& t) { return t.name; },
                    [](const SdoTypeInfo& t) { return t.type; });
}

std::vector<SdoWrite> parse_sdo_list(const ConfigNode& list) {
  if (!list.is_sequence()) throw list.error("expected a sequence of {index, sub, type, value} entries");
  std::vector<SdoWrite> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode e = list.at(i);
    if (!e.is_map()) throw e.error("expected a map {index, sub, type, value[, verify]}");
    e.expect_only({"index", "sub", "type", "value", "verify"});
    SdoWrite w;
    w.index = static_cast<std::uint16_t>(integer_of(e.at("index"), 0x1000, 0xFFFF));
    w.sub = static_cast<std::uint8_t>(e.has("sub") ? integer_of(e.at("sub"), 0, 255) : 0);
    w.type = sdo_type_of(e.at("type"));
    w.verify = e.get_bool("verify", true);
    const ConfigNode value = e.at("value");
    w.text = value.as_string();
    w.source = fmt::format("{}:{}", e.file(), e.line());
    if (w.type == SdoType::kString) {
      if (w.text.size() > 1024) throw value.error("string longer than 1024 bytes");
      w.bytes.assign(w.text.begin(), w.text.end());
    } else {
      const SdoTypeInfo& t = info_of(w.type);
      const auto v = static_cast<std::uint64_t>(integer_of(value, t.lo, t.hi));
      for (std::size_t b = 0; b < t.size; ++b) w.bytes.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
    }
    for (const auto& earlier : out) {
      if (earlier.index == w.index && earlier.sub == w.sub) {
        throw e.error_at("index", fmt::format("0x{:04X}:{:02X} already written by the entry at {}", w.index,
                                              w.sub, earlier.source));
      }
    }
    out.push_back(std::move(w));
  }
  return out;
}

void parse_drive_objects(const ConfigNode& node, DriveObjectSettings& o) {
  if (!node.is_map()) throw node.error("expected a map");
  node.expect_only({"abort_connection", "error_behaviour", "quick_stop_option", "fault_reaction_option",
                    "quick_stop_deceleration", "profile_deceleration", "following_error_window",
                    "following_error_timeout_ms", "position_limit_margin", "max_velocity"});
  if (auto v = node.find("abort_connection")) {
    o.abort_connection =
        named_option<AbortConnection>(*v, {{"no_action", AbortConnection::kNoAction},
                                           {"fault", AbortConnection::kFault},
                                           {"disable_voltage", AbortConnection::kDisableVoltage},
                                           {"quick_stop", AbortConnection::kQuickStop}});
  }
  if (auto v = node.find("error_behaviour")) {
    o.error_behaviour =
        named_option<ErrorBehaviour>(*v, {{"pre_operational", ErrorBehaviour::kPreOperational},
                                          {"no_change", ErrorBehaviour::kNoChange},
                                          {"stopped", ErrorBehaviour::kStopped}});
  }
  if (auto v = node.find("quick_stop_option")) {
    const auto q = integer_of(*v, -32768, 32767);
    if (q != 0 && q != 1 && q != 2 && q != 5 && q != 6) {
      throw v->error(
          fmt::format("{}: expected 0 (disable), 1 / 2 (slow / quick-stop ramp, then disable) or 5 / 6 "
                      "(slow / quick-stop ramp, stay in quick stop active)",
                      q));
    }
    o.quick_stop_option = static_cast<std::int16_t>(q);
  }
  if (auto v = node.find("fault_reaction_option")) {
    const auto q = integer_of(*v, -32768, 32767);
    if (q < 0 || q > 2)
      throw v->error(fmt::format("{}: expected 0 (disable), 1 (slow-down ramp) or 2 (quick-stop ramp)", q));
    o.fault_reaction_option = static_cast<std::int16_t>(q);
  }
  o.quick_stop_deceleration =
      node.get_double_in("quick_stop_deceleration", 1e-3, 1e3, o.quick_stop_deceleration);
  o.profile_deceleration = node.get_double_in("profile_deceleration", 1e-3, 1e3, o.profile_deceleration);
  o.following_error_window =
      node.get_double_in("following_error_window", 1e-6, 1.0, o.following_error_window);
  o.following_error_timeout_ms = static_cast<std::uint16_t>(
      int_in(node, "following_error_timeout_ms", 0, 65535, o.following_error_timeout_ms));
  o.position_limit_margin = node.get_double_in("position_limit_margin", 0.0, 1.0, o.position_limit_margin);
  o.max_velocity = node.get_double_in("max_velocity", 1e-4, 100.0, o.max_velocity);
}

void parse_position_reference(const ConfigNode& node, PositionReferenceConfig& r) {
  if (!node.is_map()) throw node.error("expected a map {encoder[, homing]}");
  node.expect_only({"encoder", "homing"});
  if (auto v = node.find("encoder")) {
    r.encoder = named_option<EncoderKind>(
        *v, {{"absolute", EncoderKind::kAbsolute}, {"incremental", EncoderKind::kIncremental}});
  }
  const auto homing = node.find("homing");
  if (!homing) {
    if (r.encoder == EncoderKind::kIncremental)
      throw node.error("encoder: incremental needs a homing section (method, speeds, home_position)");
    return;
  }
  if (r.encoder != EncoderKind::kIncremental)
    throw node.error_at("homing", "only incremental encoders are homed (encoder is absolute)");
  if (!homing->is_map()) throw homing->error("expected a map");
  homing->expect_only(
      {"method", "switch_speed", "zero_speed", "acceleration", "home_position", "timeout_s", "sequence"});
  HomingSettings& h = r.homing;
  if (auto v = homing->find("method")) {
    const auto m = integer_of(*v, -128, 127);
    if (!supported_homing_method(static_cast<std::int8_t>(m))) {
      throw v->error(
          fmt::format("homing method {} not supported: expected 1 / 17 (negative limit switch with / "
                      "without index pulse), 3 / 19 (positive home switch with / without index "
                      "pulse) or 35 / 37 (current position)",
                      m));
    }
    h.method = static_cast<std::int8_t>(m);
  }
  h.switch_speed = homing->get_double_in("switch_speed", 1e-5, 1.0, h.switch_speed);
  h.zero_speed = homing->get_double_in("zero_speed", 1e-5, 1.0, h.zero_speed);
  h.acceleration = homing->get_double_in("acceleration", 1e-4, 100.0, h.acceleration);
  h.home_position = homing->get_double("home_position", h.home_position);
  h.timeout = homing->get_double_in("timeout_s", 0.01, 3600.0, h.timeout);
  if (auto v = homing->find("sequence")) {
    h.one_at_a_time = named_option<bool>(*v, {{"together", false}, {"one_at_a_time", true}});
  }
  if (h.zero_speed > h.switch_speed) {
    throw homing->error_at("zero_speed",
                           fmt::format("{} m/s is above switch_speed ({} m/s): the edge is searched "
                                       "slowly so that it is found precisely",
                                       h.zero_speed, h.switch_speed));
  }
}

DriveUnits parse_units(const ConfigNode& node, const DriveUnits& fallback) {
  DriveUnits u;
  u.counts_per_revolution = node.get_positive("counts_per_revolution", fallback.counts_per_revolution);
  u.lead = node.get_positive("lead", fallback.lead);
  u.offset = node.get_double("offset", fallback.offset);
  return u;
}
}  // namespace

CanopenConfig parse_canopen_config(const ConfigNode& section) {
  if (!section.is_map()) throw section.error("expected a map (the canopen section)");
  if (section.has("simulation")) {
    throw section.error_at("simulation", "the simulated drives have a top-level `simulation:` section of their own "
                                         "(hal/virtual/simulation_config.hpp): move it there, out of canopen");
  }
  section.expect_only({"interface",
                       "bitrate",
                       "cycle_us",
                       "master_node_id",
                       "master_heartbeat_ms",
                       "drive_heartbeat_ms",
                       "heartbeat_timeout_ms",
                       "drive_consumer_timeout_ms",
                       "sdo_timeout_ms",
                       "sdo_retries",
                       "boot_timeout_ms",
                       "enable_timeout_ms",
                       "tpdo_missing_cycles",
                       "counts_per_revolution",
                       "lead",
                       "offset",
                       "drive_objects",
                       "position_reference",
                       "identity",
                       "sdo",
                       "drives"});
  CanopenConfig c;
  c.interface = section.get_string("interface", c.interface);
  if (c.interface.empty()) throw section.error_at("interface", "must not be empty");
  c.bitrate =
      static_cast<std::uint32_t>(int_in(section, "bitrate", 10'000, 1'000'000, static_cast<int>(c.bitrate)));
  c.cycle_us =
      static_cast<std::uint32_t>(int_in(section, "cycle_us", 250, 1'000'000, static_cast<int>(c.cycle_us)));
  if (InterpolationPeriod ip; !interpolation_period(c.cycle_us, ip)) {
    throw section.error_at(
        "cycle_us",
        fmt::format("{} us cannot be written to 0x60C2 (value 1..255 times 10^-3..10^-6 s)", c.cycle_us));
  }
  c.master_node_id = static_cast<NodeId>(int_in(section, "master_node_id", 1, 127, c.master_node_id));
  c.master_heartbeat_ms =
      static_cast<std::uint16_t>(int_in(section, "master_heartbeat_ms", 1, 10'000, c.master_heartbeat_ms));
  c.drive_heartbeat_ms =
      static_cast<std::uint16_t>(int_in(section, "drive_heartbeat_ms", 1, 10'000, c.drive_heartbeat_ms));
  c.heartbeat_timeout_ms =
      static_cast<std::uint16_t>(int_in(section, "heartbeat_timeout_ms", 1, 60'000, c.heartbeat_timeout_ms));
  c.drive_consumer_timeout_ms = static_cast<std::uint16_t>(
      int_in(section, "drive_consumer_timeout_ms", 1, 60'000, c.drive_consumer_timeout_ms));
  c.sdo_timeout_ms = static_cast<std::uint32_t>(
      int_in(section, "sdo_timeout_ms", 1, 60'000, static_cast<int>(c.sdo_timeout_ms)));
  c.sdo_retries =
      static_cast<std::uint32_t>(int_in(section, "sdo_retries", 0, 10, static_cast<int>(c.sdo_retries)));
  c.boot_timeout_ms = static_cast<std::uint32_t>(
      int_in(section, "boot_timeout_ms", 1, 600'000, static_cast<int>(c.boot_timeout_ms)));
  c.enable_timeout_ms = static_cast<std::uint32_t>(
      int_in(section, "enable_timeout_ms", 1, 60'000, static_cast<int>(c.enable_timeout_ms)));
  c.tpdo_missing_cycles = static_cast<std::uint32_t>(
      int_in(section, "tpdo_missing_cycles", 1, 1000, static_cast<int>(c.tpdo_missing_cycles)));

  if (c.heartbeat_timeout_ms <= c.drive_heartbeat_ms) {
    throw section.error_at(
        "heartbeat_timeout_ms",
        fmt::format("{} ms must be longer than drive_heartbeat_ms ({} ms), or every drive is lost",
                    c.heartbeat_timeout_ms, c.drive_heartbeat_ms));
  }
  if (c.drive_consumer_timeout_ms <= c.master_heartbeat_ms) {
    throw section.error_at(
        "drive_consumer_timeout_ms",
        fmt::format("{} ms must be longer than master_heartbeat_ms ({} ms), or the drives quick-stop "
                    "while the master is alive",
                    c.drive_consumer_timeout_ms, c.master_heartbeat_ms));
  }
  if (static_cast<std::uint64_t>(c.heartbeat_timeout_ms) * 1000 < 2ull * c.cycle_us) {
    throw section.error_at("heartbeat_timeout_ms", "must cover at least two cycles");
  }

  if (auto objects = section.find("drive_objects")) parse_drive_objects(*objects, c.objects);
  if (auto reference = section.find("position_reference")) parse_position_reference(*reference, c.reference);
  if (auto identity = section.find("identity")) {
    if (!identity->is_map()) throw identity->error("expected a map {vendor_id, product_code[, revision]}");
    identity->expect_only({"vendor_id", "product_code", "revision"});
    if (auto v = identity->find("vendor_id")) c.identity.vendor_id = u32_of(*v);
    if (auto v = identity->find("product_code")) c.identity.product_code = u32_of(*v);
    if (auto v = identity->find("revision")) c.identity.revision = u32_of(*v);
  }
  if (auto sdo = section.find("sdo")) c.sdo = parse_sdo_list(*sdo);

  const DriveUnits defaults = parse_units(section, DriveUnits{});
  const ConfigNode drives = section.at("drives");
  if (!drives.is_sequence() || drives.size() != kLegs) {
    throw drives.error(fmt::format("expected a sequence of exactly {} drives (leg 0..5)", kLegs));
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    const ConfigNode d = drives.at(i);
    if (!d.is_map()) throw d.error("expected a map with node_id");
    d.expect_only({"node_id", "counts_per_revolution", "lead", "offset", "serial", "sdo", "home_position"});
    const int id = d.get_int("node_id");
    if (!valid_node_id(id)) throw d.error_at("node_id", fmt::format("node id {} outside 1..127", id));
    if (id == c.master_node_id) {
      throw d.error_at("node_id", fmt::format("node id {} is the master's own id (master_node_id)", id));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (c.drives[j].node_id == id) {
        throw d.error_at("node_id", fmt::format("node id {} already used by drive {}", id, j));
      }
    }
    c.drives[i].node_id = static_cast<NodeId>(id);
    c.drives[i].units = parse_units(d, defaults);
    if (auto serial = d.find("serial")) c.drives[i].serial = u32_of(*serial);
    if (d.has("home_position")) {
      if (c.reference.encoder != EncoderKind::kIncremental)
        throw d.error_at("home_position", "only incremental encoders are homed (position_reference.encoder)");
      c.drives[i].home_position = d.get_double("home_position");
    }
    if (auto sdo = d.find("sdo")) {
      c.drives[i].sdo = parse_sdo_list(*sdo);
      for (const auto& w : c.drives[i].sdo) {
        for (const auto& common : c.sdo) {
          if (common.index == w.index && common.sub == w.sub) {
            throw sdo->error(
                fmt::format("0x{:04X}:{:02X} is also in the common sdo list ({}): write it in one place",
                            w.index, w.sub, common.source));
          }
        }
      }
    }
  }

  const BusLoad load = compute_bus_load(c.bus_load_input());
  if (load.total > kMaxBusLoad) {
    throw section.error_at("cycle_us",
                           fmt::format("bus load {:.1f} % (cyclic {:.1f} % + heartbeats {:.1f} %) at {} us "
                                       "and {} bit/s exceeds {:.0f} %",
                                       100 * load.total, 100 * load.cyclic, 100 * load.heartbeat, c.cycle_us,
                                       c.bitrate, 100 * kMaxBusLoad));
  }
  return c;
}

void check_drive_objects(const CanopenConfig& config, const ConfigNode& section) {
  const ResolvedDriveObjects r = resolve_drive_objects(config);
  const auto& s = r.settings;
  const auto& l = config.limits;
  const auto objects = section.find("drive_objects");
  const auto error = [&](const char* key, const std::string& message) {
    if (objects && objects->has(key)) return objects->error_at(key, message);
    return objects ? objects->error(fmt::format("{}: {}", key, message))
                   : section.error(fmt::format("drive_objects.{} (default): {}", key, message));
  };
  if (s.position_limit_margin >= config.command_margin) {
    throw error(
        "position_limit_margin",
        fmt::format(
            "{} m must be below planner.stroke_margin ({} m), or the drives clamp targets the planner "
            "may command",
            s.position_limit_margin, config.command_margin));
  }
  if (r.position_min >= r.position_max) {
    throw error("position_limit_margin",
                fmt::format("leaves no stroke ({:.4f} .. {:.4f} m)", r.position_min, r.position_max));
  }
  if (s.max_velocity < l.velocity) {
    throw error("max_velocity",
                fmt::format("{} m/s is below the leg velocity limit {} m/s: the drives would cap "
                            "commanded motion",
                            s.max_velocity, l.velocity));
  }
  if (!(s.quick_stop_deceleration > 0) || !(s.profile_deceleration > 0)) {
    throw error("quick_stop_deceleration",
                "the decelerations must be positive (the leg acceleration limit is 0?)");
  }
  if (config.reference.encoder == EncoderKind::kIncremental) {
    const HomingSettings& h = config.reference.homing;
    const auto reference = section.find("position_reference");
    const auto homing_error = [&](const char* key, const std::string& message) {
      std::optional<ConfigNode> homing;
      if (reference) homing = reference->find("homing");
      if (homing && homing->has(key)) return homing->error_at(key, message);
      return section.error(fmt::format("position_reference.homing.{}: {}", key, message));
    };
    if (h.switch_speed > l.velocity) {
      throw homing_error("switch_speed", fmt::format("{} m/s is above the leg velocity limit {} m/s",
                                                     h.switch_speed, l.velocity));
    }
    if (h.acceleration > l.acceleration) {
      throw homing_error("acceleration", fmt::format("{} m/s^2 is above the leg acceleration limit {} m/s^2",
                                                     h.acceleration, l.acceleration));
    }
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double home = config.home_position(i);
      if (home < l.stroke_min || home > l.stroke_max) {
        throw homing_error("home_position",
                           fmt::format("leg {}: {:.4f} m is outside the stroke {:.4f} .. {:.4f} m", i, home,
                                       l.stroke_min, l.stroke_max));
      }
    }
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    try {
      (void)drive_object_writes(config, i);
    } catch (const std::invalid_argument& e) {
      throw error("position_limit_margin", e.what());
    }
  }
}

}  // namespace stewart::canopen
