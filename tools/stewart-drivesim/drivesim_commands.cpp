// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "drivesim_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

#include "hal/canopen/emcy.hpp"

namespace stewart::sim {

namespace {
const char* kHelp =
    "commands:\n"
    "  status                       node, NMT state, CiA 402 state, position, velocity, last EMCY per drive\n"
    "  stops                        per drive: the master's last heartbeat loss, detection and stop (key=value)\n"
    "  objects                      per drive: the configured heartbeat and drive objects (key=value)\n"
    "  fault LEG|all [CODE]         fault now with EMCY CODE (hex, default 1000)\n"
    "  silent LEG|all on|off        stop answering anything (as if unplugged)\n"
    "  heartbeat LEG|all on|off     stop (off) / resume (on) the heartbeat only\n"
    "  enable-fail LEG|all on|off   refuse 'enable operation'\n"
    "  switch-dead LEG|all on|off   the home / limit switch never switches (homing ends in homing error)\n"
    "  device-type LEG|all HEX      report this 0x1000 value (0 = the real one)\n"
    "  abort LEG|all INDEX CODE     abort every SDO to INDEX with CODE (hex; INDEX 0 = off)\n"
    "  ignore-write LEG|all INDEX   confirm writes to INDEX but keep the old value (hex; 0 = off)\n"
    "  power LEG|all off|on         power loss (brake holds, configuration lost) / power back (boot-up)\n"
    "  clear LEG|all                remove every injected fault\n"
    "  quit";

struct Bad {
  std::string message;
};

/// The legs this drivesim serves, in order.
std::vector<std::size_t> served_legs(const SimulatedDriveSet& drives) {
  std::vector<std::size_t> legs;
  for (std::size_t i = 0; i < kLegs; ++i) {
    if (drives.serves(i)) legs.push_back(i);
  }
  return legs;
}

std::vector<std::size_t> legs_of(const SimulatedDriveSet& drives, const std::string& word) {
  if (word == "all") return served_legs(drives);
  if (word.size() == 1 && word[0] >= '0' && word[0] < static_cast<char>('0' + kLegs)) {
    const auto leg = static_cast<std::size_t>(word[0] - '0');
    if (!drives.serves(leg)) throw Bad{fmt::format("leg {} is not served by this drivesim (see --legs)", leg)};
    return {leg};
  }
  throw Bad{fmt::format("leg '{}' is not 0..5 or all", word)};
}

std::uint32_t hex_of(const std::string& word, const char* what, std::uint64_t max) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(word, &used, 16);
  } catch (const std::exception&) {
    used = 0;
  }
  if (word.empty() || used != word.size() || v > max) {
    throw Bad{fmt::format("{} '{}' is not a hex number up to 0x{:X}", what, word, max)};
  }
  return static_cast<std::uint32_t>(v);
}

/// A CiA 402 state name as one word ("operation enabled" -> operation_enabled).
std::string word_of(cia402::State state) {
  std::string s = cia402::to_string(state);
  for (char& c : s) {
    if (c == ' ') c = '_';
  }
  return s;
}

double ms_between(HeartbeatLoss::TimePoint from, HeartbeatLoss::TimePoint to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

/// A steady-clock instant [s since the clock's epoch].
double seconds_of(HeartbeatLoss::TimePoint t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); }

/// One `stops` line: times in ms from the master's last heartbeat (drive clock), distances in mm.
std::string stop_line(std::size_t leg, const DriveSnapshot& s) {
  const HeartbeatLoss& h = s.heartbeat_loss;
  std::string line = fmt::format("leg={} node={} lost={}", leg, s.node, h.detected ? 1 : 0);
  if (!h.detected) return line;
  line += fmt::format(" abort_connection={} consumer_ms={} detection_ms={:.1f} v_heartbeat={:+.5f} v_detection={:+.5f}",
                      h.abort_connection, h.consumer_timeout_ms, ms_between(h.last_heartbeat, h.detected_at),
                      h.velocity_at_heartbeat, h.velocity_at_detection);
  // The same instants on the steady clock, which every process of one machine shares: detections of
  // drives run by several drivesim processes compare there.
  line += fmt::format(" t_heartbeat_s={:.6f} t_detection_s={:.6f}", seconds_of(h.last_heartbeat),
                      seconds_of(h.detected_at));
  line += fmt::format(" rest={}", h.at_rest ? 1 : 0);
  if (!h.at_rest) return line + fmt::format(" state={}", word_of(s.state));
  // The standstill may have begun before the detection (a drive that holds its last target settles on it).
  const double after_heartbeat = std::max(0.0, ms_between(h.last_heartbeat, h.rest_at));
  const double after_detection = std::max(0.0, ms_between(h.detected_at, h.rest_at));
  line += fmt::format(
      " stop_ms={:.1f} stop_after_detection_ms={:.1f} distance_mm={:.3f} distance_after_detection_mm={:.3f}"
      " rest_position={:.6f} state={}",
      after_heartbeat, after_detection, 1e3 * std::abs(h.rest_position - h.position_at_heartbeat),
      1e3 * std::abs(h.rest_position - h.position_at_detection), h.rest_position, word_of(h.rest_state));
  return line;
}

/// One `objects` line: what the master configured (a rebooted drive shows its factory values).
std::string objects_line(std::size_t leg, const DriveSnapshot& s) {
  const DriveObjectValues& o = s.objects;
  return fmt::format(
      "leg={} node={} 0x1017={} 0x1016:1=0x{:08X} 0x6007={} 0x1029:1={} 0x605A={} 0x605E={} 0x6084={} 0x6085={}"
      " 0x6065={} 0x6066={} 0x607D:1={} 0x607D:2={} 0x607F={} 0x6080={} 0x6060={} 0x2003={}",
      leg, s.node, s.producer_heartbeat_ms, s.consumer_heartbeat, o.abort_connection, o.error_behaviour,
      o.quick_stop_option, o.fault_reaction_option, o.profile_deceleration, o.quick_stop_deceleration,
      o.following_error_window, o.following_error_timeout, o.position_min, o.position_max, o.max_profile_velocity,
      o.max_motor_speed, s.mode, o.setpoint_extrapolation_ms);
}

bool on_off(const std::string& word) {
  if (word == "on") return true;
  if (word == "off") return false;
  throw Bad{fmt::format("expected on or off, got '{}'", word)};
}
}  // namespace

std::string drivesim_field(const std::string& line, const std::string& key) {
  const std::string padded = " " + line;
  const std::string k = " " + key + "=";
  const auto at = padded.find(k);
  if (at == std::string::npos) return "";
  const auto from = at + k.size();
  const auto end = padded.find(' ', from);
  return padded.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

CommandReply run_drivesim_command(SimulatedDriveSet& drives, const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  CommandReply reply;
  if (w.empty()) return reply;
  const auto need = [&](std::size_t lo, std::size_t hi) {
    if (w.size() < lo || w.size() > hi) {
      throw Bad{fmt::format("'{}' takes {} argument(s); see help", w[0], lo == hi ? std::to_string(lo - 1)
                                                                                   : fmt::format("{}..{}", lo - 1, hi - 1))};
    }
  };
  try {
    const std::string& cmd = w[0];
    if (cmd == "help") {
      reply.text = kHelp;
    } else if (cmd == "quit" || cmd == "exit") {
      reply.quit = true;
    } else if (cmd == "status") {
      need(1, 1);
      for (const std::size_t i : served_legs(drives)) {
        const DriveSnapshot s = drives.snapshot(i);
        reply.text +=
            fmt::format("leg {} node {:3} {:16} {:22} pos {:.6f} m vel {:+.4f} m/s emcy 0x{:04X} ({}){}\n", i,
                        s.node, canopen::to_string(s.nmt), cia402::to_string(s.state), s.position,
                        s.velocity, s.last_error, canopen::emcy_code_name(s.last_error),
                        s.homed          ? ""
                        : s.homing_error ? " homing error"
                                         : " not homed");
      }
      if (!reply.text.empty()) reply.text.pop_back();
    } else if (cmd == "stops" || cmd == "objects") {
      need(1, 1);
      for (const std::size_t i : served_legs(drives)) {
        const DriveSnapshot s = drives.snapshot(i);
        reply.text += (cmd == "stops" ? stop_line(i, s) : objects_line(i, s)) + "\n";
      }
      if (!reply.text.empty()) reply.text.pop_back();
    } else if (cmd == "fault") {
      need(2, 3);
      const auto code = w.size() == 3 ? hex_of(w[2], "EMCY code", 0xFFFF) : 0x1000u;
      if (code == 0) throw Bad{"EMCY code 0 means 'no error'; give a fault code"};
      for (auto leg : legs_of(drives, w[1])) drives.fault_now(leg, static_cast<std::uint16_t>(code));
      reply.text = fmt::format("fault 0x{:04X} injected", code);
    } else if (cmd == "silent" || cmd == "heartbeat" || cmd == "enable-fail" || cmd == "switch-dead") {
      need(3, 3);
      const bool on = on_off(w[2]);
      for (auto leg : legs_of(drives, w[1])) {
        DriveFaults f = drives.faults(leg);
        if (cmd == "silent") f.silent = on;
        if (cmd == "heartbeat") f.no_heartbeat = !on;
        if (cmd == "enable-fail") f.fail_to_enable = on;
        if (cmd == "switch-dead") f.switch_dead = on;
        drives.set_faults(leg, f);
      }
      reply.text = "ok";
    } else if (cmd == "device-type") {
      need(3, 3);
      const auto value = hex_of(w[2], "device type", 0xFFFFFFFF);
      for (auto leg : legs_of(drives, w[1])) {
        DriveFaults f = drives.faults(leg);
        f.device_type = value;
        drives.set_faults(leg, f);
      }
      reply.text = "ok";
    } else if (cmd == "abort") {
      need(4, 4);
      const auto index = hex_of(w[2], "index", 0xFFFF);
      const auto code = hex_of(w[3], "abort code", 0xFFFFFFFF);
      for (auto leg : legs_of(drives, w[1])) {
        DriveFaults f = drives.faults(leg);
        f.abort_index = static_cast<std::uint16_t>(index);
        f.abort_code = code;
        drives.set_faults(leg, f);
      }
      reply.text = "ok";
    } else if (cmd == "ignore-write") {
      need(3, 3);
      const auto index = hex_of(w[2], "index", 0xFFFF);
      for (auto leg : legs_of(drives, w[1])) {
        DriveFaults f = drives.faults(leg);
        f.ignore_write_index = static_cast<std::uint16_t>(index);
        drives.set_faults(leg, f);
      }
      reply.text = "ok";
    } else if (cmd == "power") {
      need(3, 3);
      const bool on = on_off(w[2]);
      for (auto leg : legs_of(drives, w[1])) {
        if (on) {
          drives.power_on(leg, std::chrono::steady_clock::now());
        } else {
          drives.power_off(leg);
        }
      }
      reply.text = on ? "powered on (boot-up sent; the drive needs a full configuration)" : "powered off";
    } else if (cmd == "clear") {
      need(2, 2);
      for (auto leg : legs_of(drives, w[1])) drives.set_faults(leg, DriveFaults{});
      reply.text = "ok";
    } else {
      throw Bad{fmt::format("unknown command '{}' (try help)", cmd)};
    }
  } catch (const Bad& bad) {
    reply.ok = false;
    reply.text = bad.message;
  }
  return reply;
}

}  // namespace stewart::sim
