// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/drive_objects.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace stewart::canopen {

namespace {
/// Share of the leg acceleration limit the slow-down ramp (0x6084) uses by default.
constexpr double kSlowDownShare = 0.5;
/// Velocity cap over the leg limit by default: the planner never commands more than the limit, the
/// drive's own position loop needs some headroom to catch up after a disturbance.
constexpr double kVelocityHeadroom = 1.2;

std::uint32_t rounded_u32(double value, const char* what) {
  const double r = std::round(value);
  if (!std::isfinite(r) || r < 0 || r > 4294967295.0) {
    throw std::invalid_argument(fmt::format("{} = {} does not fit an UNSIGNED32", what, value));
  }
  return static_cast<std::uint32_t>(r);
}
}  // namespace

const char* to_string(AbortConnection option) noexcept {
  switch (option) {
    case AbortConnection::kNoAction:
      return "no_action";
    case AbortConnection::kFault:
      return "fault";
    case AbortConnection::kDisableVoltage:
      return "disable_voltage";
    case AbortConnection::kQuickStop:
      return "quick_stop";
  }
  return "?";
}

const char* to_string(ErrorBehaviour behaviour) noexcept {
  switch (behaviour) {
    case ErrorBehaviour::kPreOperational:
      return "pre_operational";
    case ErrorBehaviour::kNoChange:
      return "no_change";
    case ErrorBehaviour::kStopped:
      return "stopped";
  }
  return "?";
}

const char* quick_stop_option_name(std::int16_t value) noexcept {
  switch (value) {
    case 0:
      return "disable drive function (coast onto the brake)";
    case 1:
      return "slow-down ramp, then switch on disabled";
    case 2:
      return "quick-stop ramp, then switch on disabled";
    case 5:
      return "slow-down ramp, stay in quick stop active";
    case 6:
      return "quick-stop ramp, stay in quick stop active";
    default:
      return "not supported by stewartd";
  }
}

const char* fault_reaction_option_name(std::int16_t value) noexcept {
  switch (value) {
    case 0:
      return "disable drive function (coast onto the brake)";
    case 1:
      return "slow-down ramp";
    case 2:
      return "quick-stop ramp";
    default:
      return "not supported by stewartd";
  }
}

const char* homing_method_name(std::int8_t method) noexcept {
  switch (method) {
    case homing_method::kNegativeLimitIndex:
      return "negative limit switch, then index pulse";
    case homing_method::kHomeSwitchIndex:
      return "positive home switch, then index pulse";
    case homing_method::kNegativeLimitEdge:
      return "negative limit switch edge";
    case homing_method::kHomeSwitchEdge:
      return "positive home switch edge";
    case homing_method::kCurrentPositionOld:
    case homing_method::kCurrentPosition:
      return "current position";
    default:
      return "not supported by stewartd";
  }
}

ResolvedDriveObjects resolve_drive_objects(const CanopenConfig& config) noexcept {
  ResolvedDriveObjects r;
  r.settings = config.objects;
  auto& s = r.settings;
  if (std::isnan(s.quick_stop_deceleration)) s.quick_stop_deceleration = config.limits.acceleration;
  if (std::isnan(s.profile_deceleration))
    s.profile_deceleration = kSlowDownShare * config.limits.acceleration;
  if (std::isnan(s.max_velocity)) s.max_velocity = kVelocityHeadroom * config.limits.velocity;
  r.position_min = config.limits.stroke_min + s.position_limit_margin;
  r.position_max = config.limits.stroke_max - s.position_limit_margin;
  return r;
}

std::string format_object_value(std::uint32_t raw, std::uint8_t size, bool is_signed) {
  if (!is_signed) return fmt::format("{}", raw);
  switch (size) {
    case 1:
      return fmt::format("{}", static_cast<std::int8_t>(raw & 0xFF));
    case 2:
      return fmt::format("{}", static_cast<std::int16_t>(raw & 0xFFFF));
    default:
      return fmt::format("{}", static_cast<std::int32_t>(raw));
  }
}

std::vector<ObjectWrite> drive_object_writes(const CanopenConfig& config, std::size_t leg) {
  const ResolvedDriveObjects r = resolve_drive_objects(config);
  const DriveObjectSettings& s = r.settings;
  const DriveUnits& u = config.drives.at(leg).units;
  const double cpm = u.counts_per_metre();
  const auto i16 = [](std::int16_t v) { return static_cast<std::uint32_t>(static_cast<std::uint16_t>(v)); };
  std::int32_t min_counts = 0;
  std::int32_t max_counts = 0;
  if (!u.to_counts(r.position_min, min_counts) || !u.to_counts(r.position_max, max_counts)) {
    throw std::invalid_argument(
        fmt::format("software position limits {:.4f} .. {:.4f} m are outside the int32 count "
                    "range of drive {}",
                    r.position_min, r.position_max, leg));
  }
  std::vector<ObjectWrite> w;
  w.push_back({object::kAbortConnection, 0, 2, true, i16(static_cast<std::int16_t>(s.abort_connection)),
               "abort connection option", to_string(s.abort_connection)});
  w.push_back({object::kErrorBehaviour, 1, 1, false, static_cast<std::uint32_t>(s.error_behaviour),
               "error behaviour (communication error)", to_string(s.error_behaviour)});
  w.push_back({object::kQuickStopOption, 0, 2, true, i16(s.quick_stop_option), "quick stop option",
               quick_stop_option_name(s.quick_stop_option)});
  w.push_back({object::kFaultReactionOption, 0, 2, true, i16(s.fault_reaction_option),
               "fault reaction option", fault_reaction_option_name(s.fault_reaction_option)});
  w.push_back({object::kProfileDeceleration, 0, 4, false, rounded_u32(s.profile_deceleration * cpm, "0x6084"),
               "profile deceleration", fmt::format("{:.3f} m/s^2", s.profile_deceleration)});
  w.push_back({object::kQuickStopDeceleration, 0, 4, false,
               rounded_u32(s.quick_stop_deceleration * cpm, "0x6085"), "quick stop deceleration",
               fmt::format("{:.3f} m/s^2", s.quick_stop_deceleration)});
  w.push_back({object::kFollowingErrorWindow, 0, 4, false,
               rounded_u32(s.following_error_window * cpm, "0x6065"), "following error window",
               fmt::format("{:.1f} mm", s.following_error_window * 1e3)});
  w.push_back({object::kFollowingErrorTimeout, 0, 2, false, s.following_error_timeout_ms,
               "following error time-out", fmt::format("{} ms", s.following_error_timeout_ms)});
  w.push_back({object::kSoftwarePositionLimit, 1, 4, true, static_cast<std::uint32_t>(min_counts),
               "software position limit min", fmt::format("{:.4f} m", r.position_min)});
  w.push_back({object::kSoftwarePositionLimit, 2, 4, true, static_cast<std::uint32_t>(max_counts),
               "software position limit max", fmt::format("{:.4f} m", r.position_max)});
  w.push_back({object::kMaxProfileVelocity, 0, 4, false, rounded_u32(s.max_velocity * cpm, "0x607F"),
               "max profile velocity", fmt::format("{:.3f} m/s", s.max_velocity)});
  w.push_back({object::kMaxMotorSpeed, 0, 4, false, rounded_u32(s.max_velocity / u.lead * 60.0, "0x6080"),
               "max motor speed [rpm]", fmt::format("{:.3f} m/s", s.max_velocity)});
  if (config.reference.encoder == EncoderKind::kIncremental) {
    const HomingSettings& h = config.reference.homing;
    std::int32_t home_counts = 0;
    if (!u.to_counts(config.home_position(leg), home_counts)) {
      throw std::invalid_argument(
          fmt::format("home position {:.4f} m is outside the int32 count range of drive {}",
                      config.home_position(leg), leg));
    }
    w.push_back({object::kHomingMethod, 0, 1, true,
                 static_cast<std::uint32_t>(static_cast<std::uint8_t>(h.method)), "homing method",
                 homing_method_name(h.method)});
    w.push_back({object::kHomingSpeeds, 1, 4, false, rounded_u32(h.switch_speed * cpm, "0x6099:1"),
                 "homing speed (switch)", fmt::format("{:.4f} m/s", h.switch_speed)});
    w.push_back({object::kHomingSpeeds, 2, 4, false, rounded_u32(h.zero_speed * cpm, "0x6099:2"),
                 "homing speed (zero)", fmt::format("{:.4f} m/s", h.zero_speed)});
    w.push_back({object::kHomingAcceleration, 0, 4, false, rounded_u32(h.acceleration * cpm, "0x609A"),
                 "homing acceleration", fmt::format("{:.3f} m/s^2", h.acceleration)});
    w.push_back({object::kHomeOffset, 0, 4, true, static_cast<std::uint32_t>(home_counts), "home offset",
                 fmt::format("{:.4f} m", config.home_position(leg))});
  }
  return w;
}

}  // namespace stewart::canopen
