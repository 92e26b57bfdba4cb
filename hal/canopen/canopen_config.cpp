#include "hal/canopen/canopen_config.hpp"

#include <fmt/format.h>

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

namespace {
int int_in(const ConfigNode& node, const std::string& key, int lo, int hi, int fallback) {
  const int v = node.get_int(key, fallback);
  if (v < lo || v > hi) throw node.error_at(key, fmt::format("value {} outside the allowed range [{}, {}]", v, lo, hi));
  return v;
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
  section.expect_only({"interface", "bitrate", "cycle_us", "master_node_id", "master_heartbeat_ms",
                       "drive_heartbeat_ms", "heartbeat_timeout_ms", "drive_consumer_timeout_ms", "sdo_timeout_ms",
                       "sdo_retries", "boot_timeout_ms", "enable_timeout_ms", "tpdo_missing_cycles",
                       "counts_per_revolution", "lead", "offset", "drives", "simulation"});
  CanopenConfig c;
  c.interface = section.get_string("interface", c.interface);
  if (c.interface.empty()) throw section.error_at("interface", "must not be empty");
  c.bitrate = static_cast<std::uint32_t>(int_in(section, "bitrate", 10'000, 1'000'000, static_cast<int>(c.bitrate)));
  c.cycle_us = static_cast<std::uint32_t>(int_in(section, "cycle_us", 250, 1'000'000, static_cast<int>(c.cycle_us)));
  if (InterpolationPeriod ip; !interpolation_period(c.cycle_us, ip)) {
    throw section.error_at("cycle_us", fmt::format("{} us cannot be written to 0x60C2 (value 1..255 times 10^-3..10^-6 s)",
                                                   c.cycle_us));
  }
  c.master_node_id = static_cast<NodeId>(int_in(section, "master_node_id", 1, 127, c.master_node_id));
  c.master_heartbeat_ms = static_cast<std::uint16_t>(int_in(section, "master_heartbeat_ms", 1, 10'000, c.master_heartbeat_ms));
  c.drive_heartbeat_ms = static_cast<std::uint16_t>(int_in(section, "drive_heartbeat_ms", 1, 10'000, c.drive_heartbeat_ms));
  c.heartbeat_timeout_ms = static_cast<std::uint16_t>(int_in(section, "heartbeat_timeout_ms", 1, 60'000, c.heartbeat_timeout_ms));
  c.drive_consumer_timeout_ms =
      static_cast<std::uint16_t>(int_in(section, "drive_consumer_timeout_ms", 1, 60'000, c.drive_consumer_timeout_ms));
  c.sdo_timeout_ms = static_cast<std::uint32_t>(int_in(section, "sdo_timeout_ms", 1, 60'000, static_cast<int>(c.sdo_timeout_ms)));
  c.sdo_retries = static_cast<std::uint32_t>(int_in(section, "sdo_retries", 0, 10, static_cast<int>(c.sdo_retries)));
  c.boot_timeout_ms = static_cast<std::uint32_t>(int_in(section, "boot_timeout_ms", 1, 600'000, static_cast<int>(c.boot_timeout_ms)));
  c.enable_timeout_ms = static_cast<std::uint32_t>(int_in(section, "enable_timeout_ms", 1, 60'000, static_cast<int>(c.enable_timeout_ms)));
  c.tpdo_missing_cycles = static_cast<std::uint32_t>(int_in(section, "tpdo_missing_cycles", 1, 1000, static_cast<int>(c.tpdo_missing_cycles)));

  if (c.heartbeat_timeout_ms <= c.drive_heartbeat_ms) {
    throw section.error_at("heartbeat_timeout_ms",
                           fmt::format("{} ms must be longer than drive_heartbeat_ms ({} ms), or every drive is lost",
                                       c.heartbeat_timeout_ms, c.drive_heartbeat_ms));
  }
  if (c.drive_consumer_timeout_ms <= c.master_heartbeat_ms) {
    throw section.error_at("drive_consumer_timeout_ms",
                           fmt::format("{} ms must be longer than master_heartbeat_ms ({} ms), or the drives quick-stop "
                                       "while the master is alive", c.drive_consumer_timeout_ms, c.master_heartbeat_ms));
  }
  if (static_cast<std::uint64_t>(c.heartbeat_timeout_ms) * 1000 < 2ull * c.cycle_us) {
    throw section.error_at("heartbeat_timeout_ms", "must cover at least two cycles");
  }

  const DriveUnits defaults = parse_units(section, DriveUnits{});
  const ConfigNode drives = section.at("drives");
  if (!drives.is_sequence() || drives.size() != kLegs) {
    throw drives.error(fmt::format("expected a sequence of exactly {} drives (leg 0..5)", kLegs));
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    const ConfigNode d = drives.at(i);
    if (!d.is_map()) throw d.error("expected a map with node_id");
    d.expect_only({"node_id", "counts_per_revolution", "lead", "offset"});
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
  }

  if (auto sim = section.find("simulation")) {
    if (!sim->is_map()) throw sim->error("expected a map");
    sim->expect_only({"natural_frequency", "damping", "max_velocity", "max_acceleration", "following_error_limit",
                      "initial_length"});
    auto& s = c.simulation;
    s.servo.natural_frequency = sim->get_positive("natural_frequency", s.servo.natural_frequency);
    s.servo.damping = sim->get_positive("damping", s.servo.damping);
    s.servo.max_velocity = sim->get_positive("max_velocity", s.servo.max_velocity);
    s.servo.max_acceleration = sim->get_positive("max_acceleration", s.servo.max_acceleration);
    s.following_error_limit = sim->get_positive("following_error_limit", s.following_error_limit);
    if (sim->has("initial_length")) s.initial_length = sim->get_double("initial_length");
  }

  const BusLoad load = compute_bus_load(c.bus_load_input());
  if (load.total > kMaxBusLoad) {
    throw section.error_at("cycle_us", fmt::format("bus load {:.1f} % (cyclic {:.1f} % + heartbeats {:.1f} %) at {} us "
                                                   "and {} bit/s exceeds {:.0f} %",
                                                   100 * load.total, 100 * load.cyclic, 100 * load.heartbeat, c.cycle_us,
                                                   c.bitrate, 100 * kMaxBusLoad));
  }
  return c;
}

}  // namespace stewart::canopen
