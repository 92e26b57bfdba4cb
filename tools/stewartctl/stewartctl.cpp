// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewartctl: talks to stewartd over its Unix socket using the shared protocol definition
// (src/daemon/protocol.hpp). Human-readable output by default, the daemon's JSON with --json.
// Exit status: 0 ok, 1 the daemon answered with an error, 2 usage or connection problem.



#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "daemon/client.hpp"
#include "daemon/protocol.hpp"
#include "monitor.hpp"

namespace {

using nlohmann::json;
using stewart::daemon::protocol::Command;
using Clock = std::chrono::steady_clock;
using stewart::daemon::Client;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string fmt_pose(const json& pose) {
  if (!pose.is_array() || pose.size() != 6) return "?";
  return fmt::format("x {:+.4f} y {:+.4f} z {:+.4f} m  roll {:+.3f} pitch {:+.3f} yaw {:+.3f} deg",
                     pose[0].get<double>(), pose[1].get<double>(), pose[2].get<double>(),
                     pose[3].get<double>() / kDeg, pose[4].get<double>() / kDeg, pose[5].get<double>() / kDeg);
}

void print_status(const json& st) {
  const auto& f = st["fault"];
  std::cout << fmt::format("{}   power {}   planner {}   backend {}{}\n",
                           st.contains("motion") ? st["motion"]["state"].get<std::string>() : "",
                           st["power"].get<std::string>(), st["planner"].get<std::string>(), st.value("backend", ""),
                           st.value("shutting_down", false) ? "   (shutting down)" : "");
  if (f["latched"].get<bool>()) {
    std::cout << fmt::format("FAULT {} (drive {}, state {}, EMCY 0x{:04X}) - `stewartctl reset` to clear\n",
                             f["reason"].get<std::string>(), f["drive"].get<int>(), f["drive_state"].get<std::string>(),
                             f["error_code"].get<int>());
  }
  std::cout << "pose     " << fmt_pose(st["pose"]) << "\n";
  const auto& t = st["target"];
  if (t["id"].get<std::uint64_t>() != 0) {
    std::cout << fmt::format("target   {}  ({})\n", fmt_pose(t["pose"]), t["reached"].get<bool>() ? "reached" : "moving");
  }
  const auto& p = st["path"];
  std::cout << fmt::format("path     s {:.4f}  sdot {:.4f} 1/s  lambda_v {:.2f}  kappa {:.2f}  level {}\n",
                           p["s"].get<double>(), p["sdot"].get<double>(), p["lambda_v"].get<double>(),
                           p["kappa"].get<double>(), p["level"].get<std::string>());
  std::cout << "legs    ";
  for (const auto& d : st["drives"]) {
    std::cout << fmt::format(" {:.4f}({})", d["actual"].get<double>(), d["state"].get<std::string>());
  }
  std::cout << "\n";
  const auto& l = st["loop"];
  std::cout << fmt::format(
      "loop     {} cycles at {:.1f} Hz, {} overruns; lateness p50/p99/max {:.3f}/{:.3f}/{:.3f} ms; "
      "compute p50/p99/max {:.3f}/{:.3f}/{:.3f} ms\n",
      l["cycles"].get<std::uint64_t>(), l["rate_hz"].get<double>(), l["overruns"].get<std::uint64_t>(),
      l["lateness_ms"]["p50"].get<double>(), l["lateness_ms"]["p99"].get<double>(),
      l["lateness_ms"]["max"].get<double>(), l["compute_ms"]["p50"].get<double>(),
      l["compute_ms"]["p99"].get<double>(), l["compute_ms"]["max"].get<double>());
  const auto& s = st["stream"];
  std::cout << fmt::format("stream   {} samples, {} rejected, {} time-outs; mode {}, lag {:.3f} s / {:.4f} m, "
                           "{} dropped, {} clipped\n",
                           s["samples"].get<std::uint64_t>(), s["rejected"].get<std::uint64_t>(),
                           s["timeouts"].get<std::uint64_t>(), s.value("mode", "?"), s.value("lag_s", 0.0),
                           s.value("lag_m", 0.0), s.value("dropped", 0), s.value("clipped", 0));
  if (st.contains("recorder") && st["recorder"]["recording"].get<bool>()) {
    std::cout << "record   -> " << st["recorder"]["path"].get<std::string>() << "\n";
  }
}

/// Prints a response; returns the exit status.
int report(const json& response, bool as_json) {
  const bool ok = response.value("ok", false);
  if (as_json) {
    std::cout << response.dump() << "\n";
  } else if (!ok) {
    const auto& e = response["error"];
    std::cerr << fmt::format("error {} ({}): {}\n", e["code"].get<std::string>(), e["number"].get<int>(),
                             e["message"].get<std::string>());
  } else if (response.contains("status")) {
    print_status(response["status"]);
  } else {
    json rest = response;
    rest.erase("ok");
    rest.erase("id");
    std::cout << (rest.empty() ? std::string("ok") : "ok " + rest.dump()) << "\n";
  }
  return ok ? 0 : 1;
}

json pose_json(const std::vector<double>& v, bool degrees) {
  json pose = json::array();
  for (std::size_t i = 0; i < 6; ++i) pose.push_back(i >= 3 && degrees ? v[i] * kDeg : v[i]);
  return pose;
}

/// Waits until the move `target_id` is reached (0 on success) or a fault is latched (1).
int wait_reached(Client& c, std::uint64_t target_id, double timeout_s, bool as_json) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  std::int64_t id = 1000;
  while (Clock::now() < deadline) {
    const json r = c.request(json{{"cmd", "status"}, {"id", id++}}, std::chrono::milliseconds(2000));
    const auto& st = r["status"];
    if (st["fault"]["latched"].get<bool>()) {
      std::cerr << "fault latched while moving: " << st["fault"]["reason"].get<std::string>() << "\n";
      return 1;
    }
    if (st["target"]["id"].get<std::uint64_t>() == target_id && st["target"]["reached"].get<bool>()) {
      if (!as_json) std::cout << "reached " << fmt_pose(st["pose"]) << "\n";
      return 0;
    }
    if (st["target"]["id"].get<std::uint64_t>() != target_id) {
      std::cerr << "another target replaced this move\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cerr << "target not reached within " << timeout_s << " s\n";
  return 1;
}

/// Follows `home_drives` until it has finished: prints each drive's reference state when it changes;
/// 0 when every drive is homed, 1 when one failed (the daemon's log names the leg and the figures).
int wait_homed(Client& c, double timeout_s, bool as_json) {
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(timeout_s);
  std::int64_t id = 1000;
  std::string shown;
  bool seen_homing = false;
  while (Clock::now() < deadline) {
    const json r = c.request(json{{"cmd", "status"}, {"id", id++}}, std::chrono::milliseconds(2000));
    const auto& st = r["status"];
    const bool homing = st["position_reference"]["homing"].get<bool>();
    const bool referenced = st["position_reference"]["referenced"].get<bool>();
    seen_homing = seen_homing || homing;
    std::string states;
    for (const auto& d : st["drives"])
      states += (states.empty() ? "" : " ") + d["reference"].get<std::string>();
    if (states != shown && !as_json) {
      std::cout << fmt::format("{:6.1f} s  {}\n", std::chrono::duration<double>(Clock::now() - start).count(),
                               states);
      shown = states;
    }
    // The loop hands the drives to the homing worker at the cycle after the answer.
    const bool started_or_late = seen_homing || Clock::now() - start > std::chrono::seconds(1);
    if (!homing && started_or_late) {
      if (as_json) std::cout << st["drives"].dump() << "\n";
      if (referenced) return 0;
      std::cerr << "homing failed: " << states << " (the daemon's log names the leg and the figures)\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::cerr << "homing not finished within " << timeout_s << " s\n";
  return 1;
}

struct Sample {
  double t;
  std::vector<double> pose;
};

std::vector<Sample> read_stream_file(const std::string& path, bool degrees) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open stream file " + path);
  std::vector<Sample> samples;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) continue;  // header
    for (char& ch : line) {
      if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
    }
    std::istringstream fields(line);
    Sample s;
    fields >> s.t;
    s.pose.resize(6);
    for (double& v : s.pose) fields >> v;
    if (!fields || !std::isfinite(s.t)) {
      throw std::runtime_error(fmt::format("{}:{}: expected 7 numbers: t x y z roll pitch yaw", path, number));
    }
    if (degrees) {
      for (std::size_t i = 3; i < 6; ++i) s.pose[i] *= kDeg;
    }
    if (!samples.empty() && s.t <= samples.back().t) {
      throw std::runtime_error(fmt::format("{}:{}: t = {} is not after the previous sample", path, number, s.t));
    }
    samples.push_back(std::move(s));
  }
  if (samples.empty()) throw std::runtime_error("no samples in " + path);
  return samples;
}

/// Errors the daemon would give every later sample of the stream too (the rig cannot take it, the drives
/// are off, a fault is latched, the daemon stops): sending the rest would only repeat them.
bool ends_the_stream(const std::string& code) {
  return code == "unsupported" || code == "not_enabled" || code == "fault_latched" || code == "not_homed" ||
         code == "shutting_down";
}

/// Sends the samples at the pace of their timestamps; collects the answers as they come. Stops sending
/// at the first error that ends the stream (ends_the_stream); other errors are counted and it goes on.
int stream(Client& c, const std::vector<Sample>& samples, const std::string& mode, const std::string& frame,
           bool as_json) {
  const auto start = Clock::now();
  std::uint64_t errors = 0, answered = 0, sent = 0;
  std::string first_error, ended_by;
  auto collect = [&](std::chrono::milliseconds wait) {
    while (auto r = c.receive(wait)) {
      ++answered;
      if (!r->value("ok", false)) {
        const json& error = (*r)["error"];
        if (errors++ == 0) first_error = error["message"].get<std::string>();
        const std::string code = error.value("code", "");
        if (ended_by.empty() && ends_the_stream(code)) ended_by = code;
      }
      wait = std::chrono::milliseconds(0);
    }
  };
  for (std::size_t i = 0; i < samples.size() && ended_by.empty(); ++i, ++sent) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(samples[i].t - samples[0].t)));
    json request{{"cmd", "stream"}, {"id", static_cast<std::int64_t>(i)}, {"t", samples[i].t},
                 {"pose", pose_json(samples[i].pose, false)}};
    if (!mode.empty()) request["mode"] = mode;
    if (frame != "absolute") request["frame"] = frame;
    c.send_line(request.dump());
    collect(std::chrono::milliseconds(0));
  }
  const auto deadline = Clock::now() + std::chrono::seconds(2);
  while (answered < sent && Clock::now() < deadline) collect(std::chrono::milliseconds(50));
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (as_json) {
    std::cout << json{{"ok", errors == 0 && sent == samples.size()}, {"sent", sent}, {"samples", samples.size()},
                      {"answered", answered}, {"errors", errors}, {"first_error", first_error},
                      {"stopped_by", ended_by}, {"seconds", seconds}}
                     .dump()
              << "\n";
  } else {
    std::cout << fmt::format("streamed {} of {} samples in {:.2f} s: {} answered, {} errors{}{}\n", sent,
                             samples.size(), seconds, answered, errors, errors ? " (first: " + first_error + ")" : "",
                             ended_by.empty() ? "" : "; stopped: " + ended_by + " ends the stream");
  }
  return errors == 0 && sent == samples.size() && answered == sent ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewartctl: command-line client of stewartd"};
  app.require_subcommand(1);
  std::string socket_path = "/tmp/stewartd.sock";
  if (const char* env = std::getenv("STEWARTD_SOCKET")) socket_path = env;
  bool as_json = false;
  double timeout_s = 15.0;
  app.add_option("-s,--socket", socket_path, "stewartd's command socket (env STEWARTD_SOCKET)")->capture_default_str();
  app.add_flag("--json", as_json, "print the daemon's JSON responses");
  app.add_option("--timeout", timeout_s, "seconds to wait for an answer")->capture_default_str();

  std::vector<std::pair<CLI::App*, Command>> simple;
  for (auto [name, command, help] : std::initializer_list<std::tuple<const char*, Command, const char*>>{
           {"hello", Command::kHello, "protocol version and daemon identity"},
           {"enable", Command::kEnable, "enable the six drives (waits until they are)"},
           {"disable", Command::kDisable, "stop on the path, then disable the drives"},
           {"reset", Command::kReset, "clear a latched fault (fault reset of the drives)"},
           {"stop", Command::kStop, "brake to rest on the current path"},
           {"engage", Command::kEngage, "enable if needed and move to the neutral pose (waits until there)"},
           {"park", Command::kPark, "move to the park pose at reduced limits and disable (waits until parked)"}}) {
    simple.emplace_back(app.add_subcommand(name, help), command);
  }
  auto* status = app.add_subcommand("status", "platform, drives, loop timing");
  bool watch = false;
  double interval = 0.5;
  status->add_flag("-w,--watch", watch, "repeat until interrupted");
  status->add_option("-i,--interval", interval, "seconds between updates with --watch")->capture_default_str();

  bool degrees = false, wait = false;
  double duration = 0.0;
  std::string frame = "absolute";
  auto* home_drives = app.add_subcommand("home-drives",
                                         "incremental encoders: CiA 402 homing of the six drives "
                                         "(disabled, at rest); waits and shows each drive's progress");
  bool no_wait = false;
  double homing_timeout_s = 600.0;
  home_drives->add_flag("--no-wait", no_wait, "return once homing has started");
  home_drives->add_option("--homing-timeout", homing_timeout_s, "seconds to follow the homing")
      ->capture_default_str();
  auto* home = app.add_subcommand("home", "move to the neutral pose");
  home->add_flag("--wait", wait, "return once the pose is reached");
  auto* move = app.add_subcommand("move", "move to a pose [m, rad] (or degrees with --deg)");
  std::vector<double> pose;
  move->add_option("pose", pose, "x y z roll pitch yaw (absolute) | surge sway heave roll pitch yaw (neutral)")
      ->expected(6)
      ->required();
  move->add_option("-f,--frame", frame, "absolute: the platform centre | neutral: the pivot relative to neutral")
      ->check(CLI::IsMember({"absolute", "neutral"}))
      ->capture_default_str();
  move->add_option("-d,--duration", duration, "seconds; 0 = as fast as the limits allow")->capture_default_str();
  move->add_flag("--deg", degrees, "angles in degrees");
  move->add_flag("--wait", wait, "return once the pose is reached");
  auto* stream_cmd = app.add_subcommand("stream", "send a timestamped pose file (t x y z roll pitch yaw per line)");
  std::string stream_file;
  stream_cmd->add_option("file", stream_file, "CSV or whitespace-separated, '#' comments")->required();
  stream_cmd->add_flag("--deg", degrees, "angles in degrees");
  bool follow = false, path_mode = false;
  stream_cmd->add_flag("--follow", follow, "follow mode: head for the newest sample, never build a backlog");
  stream_cmd->add_flag("--path", path_mode, "path mode: keep the path through the samples (default: the rig's "
                       "planner.stream_mode)")->excludes("--follow");
  stream_cmd->add_option("-f,--frame", frame, "absolute | neutral (columns t surge sway heave roll pitch yaw)")
      ->check(CLI::IsMember({"absolute", "neutral"}))
      ->capture_default_str();
  auto* record = app.add_subcommand("record", "record the run to CSV on the daemon's side");
  std::string action, record_path;
  record->add_option("action", action, "start | stop")->required()->check(CLI::IsMember({"start", "stop"}));
  record->add_option("path", record_path, "CSV file (start)");
  auto* inject = app.add_subcommand("inject-fault", "virtual backend only: fault a simulated drive");
  int drive = 0;
  std::string kind;
  inject->add_option("drive", drive, "0..5")->required();
  inject->add_option("kind", kind, "fault | no_heartbeat | silent | reboot | can_warning")->required();
  auto* monitor = app.add_subcommand("monitor", "live terminal view of status (q quits)");
  double monitor_interval = 0.1;
  monitor->add_option("-i,--interval", monitor_interval, "seconds between refreshes")->capture_default_str();
  auto* raw = app.add_subcommand("raw", "send one request line as given (for debugging)");
  std::string raw_line;
  raw->add_option("line", raw_line, "a JSON request")->required();

  CLI11_PARSE(app, argc, argv);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  if (monitor->parsed()) return stewartctl::run_monitor(socket_path, monitor_interval);
  try {
    Client c(socket_path);
    for (auto& [sub, command] : simple) {
      if (!sub->parsed()) continue;
      // Engage and park answer once the platform is there, which at reduced limits may take a while.
      const bool sequence = command == Command::kEngage || command == Command::kPark;
      return report(c.request(stewart::daemon::protocol::make_request(command, 1), sequence ? timeout * 10 : timeout),
                    as_json);
    }
    if (status->parsed()) {
      for (;;) {
        const json r = c.request(json{{"cmd", "status"}, {"id", 1}}, timeout);
        if (watch && !as_json) std::cout << "\x1b[H\x1b[2J";
        const int rc = report(r, as_json);
        if (!watch || rc != 0) return rc;
        std::cout.flush();
        std::this_thread::sleep_for(std::chrono::duration<double>(interval));
      }
    }
    if (home_drives->parsed()) {
      const int rc = report(c.request(json{{"cmd", "home_drives"}, {"id", 1}}, timeout), as_json);
      if (rc != 0 || no_wait) return rc;
      return wait_homed(c, homing_timeout_s, as_json);
    }
    if (home->parsed() || move->parsed()) {
      json request = json{{"cmd", home->parsed() ? "home" : "move"}, {"id", 1}};
      if (move->parsed()) {
        request["pose"] = pose_json(pose, degrees);
        if (frame != "absolute") request["frame"] = frame;
        if (duration > 0) request["duration"] = duration;
      }
      const json r = c.request(request, timeout);
      const int rc = report(r, as_json);
      if (rc != 0 || !wait) return rc;
      return wait_reached(c, r.value("target_id", std::uint64_t{0}), std::max(timeout_s, duration + 30.0), as_json);
    }
    if (stream_cmd->parsed()) {
      return stream(c, read_stream_file(stream_file, degrees), follow ? "follow" : (path_mode ? "path" : ""), frame,
                    as_json);
    }
    if (record->parsed()) {
      json request{{"cmd", "record"}, {"id", 1}, {"action", action}};
      if (action == "start") {
        if (record_path.empty()) throw std::runtime_error("record start needs a path");
        // The daemon runs elsewhere: give it an absolute path.
        request["path"] = std::filesystem::absolute(record_path).string();
      }
      return report(c.request(request, timeout), as_json);
    }
    if (inject->parsed()) {
      return report(c.request(json{{"cmd", "inject_fault"}, {"id", 1}, {"drive", drive}, {"kind", kind}}, timeout),
                    as_json);
    }
    if (raw->parsed()) {
      c.send_line(raw_line);
      auto r = c.receive(timeout);
      if (!r) throw std::runtime_error("no answer");
      return report(*r, as_json);
    }
  } catch (const std::exception& e) {
    std::cerr << "stewartctl: " << e.what() << "\n";
    return 2;
  }
  return 2;
}
