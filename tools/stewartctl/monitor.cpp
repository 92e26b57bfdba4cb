// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "monitor.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "daemon/client.hpp"

namespace stewartctl {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

volatile std::sig_atomic_t g_quit_signal = 0;
volatile std::sig_atomic_t g_resized = 0;

void on_quit_signal(int signal) {
  g_quit_signal = signal;
}
void on_resize(int) {
  g_resized = 1;
}

/// status[path...] as a number, or `fallback` when absent or not a number.
double num(const json& j, std::initializer_list<const char*> path, double fallback = 0.0) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return fallback;
    at = &(*at)[key];
  }
  return at->is_number() ? at->get<double>() : fallback;
}

std::string str(const json& j, std::initializer_list<const char*> path, const std::string& fallback = "-") {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return fallback;
    at = &(*at)[key];
  }
  if (at->is_string()) return at->get<std::string>();
  if (at->is_boolean()) return at->get<bool>() ? "yes" : "no";
  if (at->is_number()) return at->dump();
  return fallback;
}

double element(const json& j, std::initializer_list<const char*> path, std::size_t i,
               double fallback = std::nan("")) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return fallback;
    at = &(*at)[key];
  }
  if (!at->is_array() || i >= at->size() || !(*at)[i].is_number()) return fallback;
  return (*at)[i].get<double>();
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// [=====|.....] with the marker at fraction f of `width` cells; '?' when unknown.
std::string position_bar(double f, int width) {
  std::string bar(static_cast<std::size_t>(width), '.');
  if (!std::isfinite(f)) return "[" + std::string(static_cast<std::size_t>(width), '?') + "]";
  const int at = std::clamp(static_cast<int>(std::lround(f * (width - 1))), 0, width - 1);
  for (int i = 0; i < at; ++i) bar[static_cast<std::size_t>(i)] = '=';
  bar[static_cast<std::size_t>(at)] = '|';
  return "[" + bar + "]";
}

/// [####......] filled to `use` (0..1; above 1 shown full with '!').
std::string use_bar(double use, int width) {
  if (!std::isfinite(use)) return "[" + std::string(static_cast<std::size_t>(width), '?') + "]";
  const int n = std::clamp(static_cast<int>(std::lround(use * width)), 0, width);
  std::string bar(static_cast<std::size_t>(n), '#');
  bar += std::string(static_cast<std::size_t>(width - n), '.');
  if (use > 1.0 + 1e-9) bar.back() = '!';
  return "[" + bar + "]";
}

std::string pose_text(const json& st, std::initializer_list<const char*> path, bool neutral) {
  const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  if (neutral) {
    names[0] = "surge";
    names[1] = "sway";
    names[2] = "heave";
  }
  std::string out;
  for (std::size_t i = 0; i < 6; ++i) {
    const double v = element(st, path, i);
    if (!std::isfinite(v)) return "-";
    out +=
        i < 3 ? fmt::format("{} {:+.4f}  ", names[i], v) : fmt::format("{} {:+7.3f}  ", names[i], v / kDeg);
    if (i == 2) out += "m   ";
  }
  return out + "deg";
}

/// The scalar fields of an object as "key value" pairs (an input section whose layout this tool does
/// not know in detail).
std::string scalars(const json& object) {
  std::string out;
  for (const auto& [key, value] : object.items()) {
    if (value.is_number_float()) {
      out += fmt::format("{} {:.3g}  ", key, value.get<double>());
    } else if (value.is_number() || value.is_boolean()) {
      out += fmt::format("{} {}  ", key, value.dump());
    } else if (value.is_string()) {
      out += fmt::format("{} {}  ", key, value.get<std::string>());
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> render_monitor(const json& st, const MonitorRates& rates, int width,
                                        const std::string& socket) {
  std::vector<std::string> lines;
  const double uptime = num(st, {"loop", "uptime_s"});
  lines.push_back(fmt::format("stewartd monitor   {}   backend {}   up {:.1f} s   (q quits)", socket,
                              str(st, {"backend"}), uptime));
  lines.emplace_back();

  // State and fault.
  const bool fault = st.value("fault", json::object()).value("latched", false);
  lines.push_back(fmt::format("STATE    {:<9} power {}   planner {}{}", upper(str(st, {"motion", "state"})),
                              str(st, {"power"}), str(st, {"planner"}),
                              st.value("shutting_down", false) ? "   SHUTTING DOWN" : ""));
  if (fault) {
    lines.push_back(fmt::format(
        "FAULT    {} (drive {}, state {}, EMCY 0x{:04X}, {} so far) - reset to clear",
        str(st, {"fault", "reason"}), str(st, {"fault", "drive"}), str(st, {"fault", "drive_state"}),
        static_cast<unsigned>(num(st, {"fault", "error_code"})), str(st, {"fault", "count"})));
  } else {
    lines.push_back(fmt::format("FAULT    none ({} so far)", str(st, {"fault", "count"}, "0")));
  }
  if (st.contains("motion") && st["motion"].value("input_lost", false)) {
    lines.push_back("         input lost: holding the last target");
  }
  lines.emplace_back();

  // Legs against the stroke, with their velocity and acceleration use and the commanded jerk [m/s^3].
  const double lo = element(st, {"limits", "stroke"}, 0), hi = element(st, {"limits", "stroke"}, 1);
  const double vmax = num(st, {"limits", "velocity"}, std::nan("")),
               amax = num(st, {"limits", "acceleration"}, std::nan(""));
  lines.push_back(fmt::format("LEGS     stroke {:.3f} .. {:.3f} m   limits {:.3f} m/s, {:.3f} m/s^2", lo, hi,
                              vmax, amax));
  const int stroke_cells = std::clamp(width - 82, 10, 40);
  for (std::size_t i = 0; i < 6; ++i) {
    const double l = element(st, {"legs", "commanded"}, i);
    const double v = element(st, {"legs", "velocity"}, i);
    const double a = element(st, {"legs", "acceleration"}, i);
    const double j = element(st, {"legs", "jerk"}, i);
    const double v_use = std::abs(v) / vmax, a_use = std::abs(a) / amax;
    std::string drive = "-";
    if (st.contains("drives") && st["drives"].is_array() && i < st["drives"].size()) {
      drive = st["drives"][i].value("state", "-");
    }
    lines.push_back(fmt::format(" leg {}  {:<10} {} {:.4f} m  v {} {:3.0f}%  a {} {:3.0f}%  j {:7.1f}", i + 1,
                                drive, position_bar((l - lo) / (hi - lo), stroke_cells), l, use_bar(v_use, 10),
                                std::isfinite(v_use) ? v_use * 100 : 0.0, use_bar(a_use, 10),
                                std::isfinite(a_use) ? a_use * 100 : 0.0, std::isfinite(j) ? j : 0.0));
  }
  lines.emplace_back();

  // Pose vs target.
  lines.push_back("POSE     " + pose_text(st, {"pose"}, false));
  const double target_id = num(st, {"target", "id"});
  if (target_id != 0) {
    lines.push_back("TARGET   " + pose_text(st, {"target", "pose"}, false) +
                    (st["target"].value("reached", false) ? "  reached" : "  moving"));
  } else {
    lines.push_back("TARGET   - (stream or none)");
  }
  lines.push_back("NEUTRAL  " + pose_text(st, {"frame", "pose_neutral"}, true) + "  (pivot frame)");
  lines.push_back(fmt::format(
      "PATH     lambda_v {:.3f}   kappa {:.2f}   level {}   sdot {:.4f} 1/s   use v {:.0f}% a {:.0f}%",
      num(st, {"path", "lambda_v"}), num(st, {"path", "kappa"}), str(st, {"path", "level"}),
      num(st, {"path", "sdot"}), 100 * num(st, {"path", "velocity_ratio"}),
      100 * num(st, {"path", "acceleration_ratio"})));
  lines.emplace_back();

  // Input: the socket stream, the frame's clipping, and any other input section the daemon reports.
  const std::string lag = st.contains("stream") && st["stream"].contains("lag_ms")
                              ? fmt::format("{:.1f} ms", num(st, {"stream", "lag_ms"}))
                              : "-";
  lines.push_back(fmt::format("INPUT    stream: rate {}   samples {}   dropped {}   time-outs {}   lag {}",
                              rates.valid ? fmt::format("{:.1f} Hz", rates.input_rate_hz) : std::string("-"),
                              str(st, {"stream", "samples"}, "0"), str(st, {"stream", "rejected"}, "0"),
                              str(st, {"stream", "timeouts"}, "0"), lag));
  lines.push_back(fmt::format("         neutral frame: {} targets, {} clipped",
                              str(st, {"frame", "neutral_targets"}, "0"),
                              str(st, {"frame", "clipped_targets"}, "0")));
  if (st.contains("inputs") && st["inputs"].is_object()) {
    for (const auto& [name, section] : st["inputs"].items()) {
      if (section.is_object()) lines.push_back(fmt::format("         {}: {}", name, scalars(section)));
    }
  }
  lines.emplace_back();

  // Loop timing.
  lines.push_back(fmt::format(
      "LOOP     {} cycles at {:.1f} Hz   overruns {}   lateness p50/p99/max {:.3f} / {:.3f} / {:.3f} ms",
      str(st, {"loop", "cycles"}, "0"), num(st, {"loop", "rate_hz"}), str(st, {"loop", "overruns"}, "0"),
      num(st, {"loop", "lateness_ms", "p50"}), num(st, {"loop", "lateness_ms", "p99"}),
      num(st, {"loop", "lateness_ms", "max"})));
  lines.push_back(fmt::format("         compute p50/p99/max {:.3f} / {:.3f} / {:.3f} ms",
                              num(st, {"loop", "compute_ms", "p50"}), num(st, {"loop", "compute_ms", "p99"}),
                              num(st, {"loop", "compute_ms", "max"})));
  for (auto& line : lines) {
    if (static_cast<int>(line.size()) > width) line.resize(static_cast<std::size_t>(std::max(width, 0)));
  }
  return lines;
}

namespace {

/// The terminal in monitor mode for as long as it lives: alternate screen, hidden cursor, keys read one
/// by one without echo. The destructor restores all of it.
class Terminal {
 public:
  Terminal() {
    if (::isatty(STDIN_FILENO) && ::tcgetattr(STDIN_FILENO, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      restore_mode_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    }
    write_all("\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J");
  }
  ~Terminal() {
    write_all("\x1b[?25h\x1b[?1049l");
    if (restore_mode_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  static void write_all(const std::string& s) {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(STDOUT_FILENO, s.data() + done, s.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno != EINTR) {
        return;
      }
    }
  }

  static std::pair<int, int> size() {
    winsize w{};
    if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0 && w.ws_row > 0)
      return {w.ws_col, w.ws_row};
    return {100, 40};
  }

  /// Overwrites the screen with `lines` from the top left: no erase before drawing, so no flicker.
  static void draw(const std::vector<std::string>& lines) {
    const auto [cols, rows] = size();
    std::string frame = "\x1b[H";
    for (std::size_t i = 0; i < lines.size() && static_cast<int>(i) < rows; ++i) {
      if (i > 0) frame += "\r\n";
      frame += lines[i].substr(0, static_cast<std::size_t>(cols));
      frame += "\x1b[K";
    }
    frame += "\x1b[J";
    write_all(frame);
  }

 private:
  termios saved_{};
  bool restore_mode_ = false;
};

/// True when a quit key was read from stdin (within `timeout`).
bool wait_for_quit_key(std::chrono::milliseconds timeout) {
  pollfd fd{STDIN_FILENO, POLLIN, 0};
  const int n = ::poll(&fd, 1, static_cast<int>(timeout.count()));
  if (n <= 0 || !(fd.revents & POLLIN)) return false;
  char buffer[64];
  const ssize_t got = ::read(STDIN_FILENO, buffer, sizeof(buffer));
  for (ssize_t i = 0; i < got; ++i) {
    if (buffer[i] == 'q' || buffer[i] == 'Q' || buffer[i] == '\x1b' || buffer[i] == '\x03') return true;
  }
  return false;
}

}  // namespace

int run_monitor(const std::string& socket, double interval_s) {
  std::unique_ptr<stewart::daemon::Client> client;
  try {
    client = std::make_unique<stewart::daemon::Client>(socket);
  } catch (const std::exception& e) {
    std::cerr << "stewartctl: " << e.what() << "\n";
    return 2;
  }
  struct sigaction quit {};
  quit.sa_handler = on_quit_signal;
  sigemptyset(&quit.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(s, &quit, nullptr);
  struct sigaction resize {};
  resize.sa_handler = on_resize;
  sigemptyset(&resize.sa_mask);
  ::sigaction(SIGWINCH, &resize, nullptr);

  const auto interval =
      std::chrono::milliseconds(std::clamp(static_cast<long>(interval_s * 1000), 20L, 10000L));
  MonitorRates rates;
  std::deque<std::pair<Clock::time_point, double>> history;  // (time, stream samples) over the last second
  {
    Terminal terminal;
    std::int64_t id = 1;
    while (g_quit_signal == 0) {
      const auto frame_start = Clock::now();
      std::vector<std::string> lines;
      try {
        if (!client) client = std::make_unique<stewart::daemon::Client>(socket);
        const json r =
            client->request(json{{"cmd", "status"}, {"id", id++}}, std::chrono::milliseconds(1000));
        const json& st = r.contains("status") ? r["status"] : r;
        // The input rate over about one second (a 0.1 s window would jitter by 10 % at 100 Hz).
        history.emplace_back(frame_start, num(st, {"stream", "samples"}));
        while (history.size() > 2 && frame_start - history[1].first >= std::chrono::seconds(1))
          history.pop_front();
        const double dt = std::chrono::duration<double>(history.back().first - history.front().first).count();
        if (dt > 0) rates = {(history.back().second - history.front().second) / dt, true};
        lines = render_monitor(st, rates, Terminal::size().first, socket);
      } catch (const std::exception& e) {
        client.reset();
        history.clear();
        rates = {};
        lines = {fmt::format("stewartd monitor   {}   (q quits)", socket), "",
                 fmt::format("no status: {}", e.what()), "retrying every interval"};
      }
      Terminal::draw(lines);
      g_resized = 0;
      const auto elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - frame_start);
      if (wait_for_quit_key(std::max(std::chrono::milliseconds(1), interval - elapsed))) break;
    }
  }
  return g_quit_signal != 0 ? 128 + g_quit_signal : 0;
}

}  // namespace stewartctl
