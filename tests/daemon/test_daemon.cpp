// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// End-to-end tests of stewartd: the real binary on the virtual backend (six simulated CiA 402 drives
// behind the CANopen master, in-process bus), driven only through its command socket.
#include <gtest/gtest.h>

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "daemon_process.hpp"
#include "daemon_test_helpers.hpp"

namespace stewart::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST(Daemon, EnableMoveStreamAndStreamTimeout) {
  // A 400 ms stream time-out: this shared test machine sometimes stalls a process for 100+ ms, which
  // would end the 100 Hz stream early with the shipped 100 ms.
  const std::string config = modified_config("stream_timeout_ms: 100", "stream_timeout_ms: 400");
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  const json hello = c.request({{"cmd", "hello"}, {"id", 42}});
  EXPECT_EQ(hello["protocol"], 1);
  EXPECT_EQ(hello["id"], 42);
  EXPECT_EQ(hello["backend"], "virtual:in-process");

  // Nothing moves before enable.
  EXPECT_EQ(error_code(c.request({{"cmd", "move"}, {"pose", pose(0, 0, 1.6, 0, 0, 0)}})), "not_enabled");
  enable(c);

  // A move with a duration: status shows the target reached, on the pose, with the drives following.
  const json target = pose(0.04, -0.03, 1.62, 0.02, -0.01, 0.03);
  const json r = c.request({{"cmd", "move"}, {"id", 2}, {"pose", target}, {"duration", 1.0}});
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  json st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); });
  ASSERT_TRUE(st["target"]["reached"].get<bool>()) << st.dump();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), target[i].get<double>(), 1e-6) << i;
  st = wait_for(c, [](const json& s) {
    for (const auto& dr : s["drives"]) {
      if (std::abs(dr["actual"].get<double>() - dr["commanded"].get<double>()) > 1e-4) return false;
    }
    return true;
  });
  for (const auto& dr : st["drives"]) {
    EXPECT_EQ(dr["state"], "enabled");
    EXPECT_NEAR(dr["actual"].get<double>(), dr["commanded"].get<double>(), 1e-4);  // encoder resolution + lag
  }
  EXPECT_EQ(st["counters"]["velocity_violation_cycles"], 0);

  // A stream at 100 Hz from the target back towards neutral, then silence: the daemon must come to rest
  // at the last sample (stream time-out), on the path.
  const int n = 60;
  std::array<double, 6> last{};
  for (int k = 0; k <= n; ++k) {
    const double a = 0.5 - 0.5 * std::cos(3.14159265358979 * k / n);  // smooth 0 -> 1
    json p = json::array();
    for (int i = 0; i < 6; ++i) {
      const double home = i == 2 ? 1.58 : 0.0;
      last[static_cast<std::size_t>(i)] = target[i].get<double>() + a * (home - target[i].get<double>()) * 0.5;
      p.push_back(last[static_cast<std::size_t>(i)]);
    }
    const json s = c.request({{"cmd", "stream"}, {"t", 0.01 * k}, {"pose", p}});
    ASSERT_TRUE(s.value("ok", false)) << s.dump();
    std::this_thread::sleep_for(10ms);
  }
  // Wait for the planner to finish, not only for sdot == 0: at rest at the end of the known part of the
  // curve (just short of the last sample) the time-out may already be counted before the final bit.
  st = wait_for(c, [](const json& s) {
    return s["stream"]["timeouts"].get<int>() >= 1 && s["planner"] == "finished";
  });
  EXPECT_EQ(st["stream"]["timeouts"], 1);
  EXPECT_EQ(st["stream"]["samples"], n + 1);
  EXPECT_EQ(st["stream"]["rejected"], 0);
  EXPECT_EQ(st["path"]["sdot"].get<double>(), 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), last[static_cast<std::size_t>(i)], 1e-6) << i;
  EXPECT_EQ(st["fault"]["latched"], false);

  // Home returns to the neutral pose.
  ASSERT_TRUE(c.request({{"cmd", "home"}}).value("ok", false));
  st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); });
  EXPECT_NEAR(st["pose"][2].get<double>(), 1.58, 1e-6);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, EveryBadInputGetsItsErrorAndTheLoopKeepsRunning) {
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  enable(c);
  const auto cycles_before = status(c)["loop"]["cycles"].get<std::uint64_t>();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"cmd\": \"status\"", "malformed_json"},
      {"[1, 2, 3]", "not_an_object"},
      {R"({"cmd":"jump"})", "unknown_command"},
      {R"({"cmd":"move"})", "missing_field"},
      {R"({"cmd":"move","pose":"home"})", "wrong_type"},
      {R"({"cmd":"move","pose":[0,0,NaN,0,0,0]})", "not_finite"},
      {R"({"cmd":"move","pose":[0,0,1e400,0,0,0]})", "not_finite"},
      {R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"duration":-2})", "out_of_range"},
      {R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"speed":2})", "unknown_field"},
      {R"({"cmd":"move","pose":[0,0,1.0,0,0,0]})", "outside_workspace"},     // legs too short
      {R"({"cmd":"move","pose":[0.9,0,1.6,0,0,0]})", "outside_workspace"},   // far outside
      {R"({"cmd":"stream","t":0.5,"pose":[0,0,2.5,0,0,0]})", "outside_workspace"},
      {R"({"cmd":"record","action":"start","path":"/nonexistent-dir/run.csv"})", "io_error"},
      {R"({"cmd":"inject_fault","drive":9,"kind":"fault"})", "out_of_range"},
  };
  for (const auto& [line, code] : cases) {
    c.send_line(line);
    const auto r = c.receive(10s);
    ASSERT_TRUE(r) << line;
    EXPECT_EQ(error_code(*r), code) << line << " -> " << r->dump();
    if (!r->value("ok", false)) {
      EXPECT_FALSE((*r)["error"]["message"].get<std::string>().empty());
    }
  }
  // Stream order: a sample not after the previous one.
  ASSERT_TRUE(c.request({{"cmd", "stream"}, {"t", 1.0}, {"pose", pose(0, 0, 1.58, 0, 0, 0)}}).value("ok", false));
  EXPECT_EQ(error_code(c.request({{"cmd", "stream"}, {"t", 0.9}, {"pose", pose(0, 0, 1.58, 0, 0, 0)}})),
            "stream_order");

  // An oversize line: one error, then the connection still works.
  c.send_line(std::string(100000, 'x'));
  auto r = c.receive(10s);
  ASSERT_TRUE(r);
  EXPECT_EQ(error_code(*r), "line_too_long");
  EXPECT_TRUE(c.request({{"cmd", "status"}})["ok"].get<bool>());

  // Flooding: 3000 requests in one burst. Every one is answered; beyond the budget with rate_limited.
  {
    auto flood = d.connect();
    std::string burst;
    for (int i = 0; i < 3000; ++i) burst += R"({"cmd":"hello"})" "\n";
    flood.send_line(burst.substr(0, burst.size() - 1));
    int answered = 0, limited = 0;
    while (auto a = flood.receive(5s)) {
      ++answered;
      if (error_code(*a) == "rate_limited") ++limited;
      if (answered == 3000) break;
    }
    EXPECT_EQ(answered, 3000);
    EXPECT_GT(limited, 0);
  }

  // Several clients at once.
  std::vector<std::unique_ptr<daemon::Client>> clients;
  for (int i = 0; i < 6; ++i) clients.push_back(std::make_unique<daemon::Client>(d.socket()));
  for (auto& client : clients) client->send_line(R"({"cmd":"hello","id":7})");
  for (auto& client : clients) {
    const auto a = client->receive(10s);
    ASSERT_TRUE(a);
    EXPECT_EQ((*a)["id"], 7);
  }

  // The socket has the configured mode.
  struct stat info {};
  ASSERT_EQ(::stat(d.socket().c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0660u);

  // The loop kept running and nothing moved or faulted.
  const json st = status(c);
  EXPECT_GT(st["loop"]["cycles"].get<std::uint64_t>(), cycles_before);
  EXPECT_EQ(st["power"], "enabled");
  EXPECT_EQ(st["fault"]["latched"], false);
  EXPECT_GE(st["clients"]["rate_limited"].get<int>(), 1);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

/// A connected, non-blocking raw socket to the daemon (for what daemon::Client hides: partial writes,
/// EAGAIN, not reading).
int raw_connect(const std::string& path, int* connect_errno = nullptr) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    if (connect_errno) *connect_errno = errno;
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Writes as much of `data` from `offset` as the socket takes now; returns the new offset.
std::size_t write_some(int fd, const std::string& data, std::size_t offset) {
  while (offset < data.size()) {
    const ssize_t n = ::send(fd, data.data() + offset, data.size() - offset, MSG_NOSIGNAL);
    if (n <= 0) break;
    offset += static_cast<std::size_t>(n);
  }
  return offset;
}

/// Reads what is there (waiting up to `wait` for the first byte) and appends complete lines to `lines`.
/// Returns false at end of stream.
bool read_lines(int fd, std::string& partial, std::vector<std::string>& lines,
                std::chrono::milliseconds wait) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(wait.count())) <= 0) return true;
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) return false;
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    partial.append(buffer, static_cast<std::size_t>(n));
    for (auto nl = partial.find('\n'); nl != std::string::npos; nl = partial.find('\n')) {
      lines.push_back(partial.substr(0, nl));
      partial.erase(0, nl + 1);
    }
  }
}

/// Checks that `lines` answer `count` pipelined status requests with ids 0..count-1: each is JSON, ok
/// answers carry the status and their ids in order, the others are rate_limited.
void expect_status_answers(const std::vector<std::string>& lines, int count) {
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(count));
  std::int64_t last_id = -1;
  int ok = 0;
  for (const auto& line : lines) {
    const json a = json::parse(line, nullptr, false);
    ASSERT_FALSE(a.is_discarded()) << "not JSON: " << line.substr(0, 200);
    if (a.value("ok", false)) {
      ASSERT_TRUE(a.contains("status")) << line.substr(0, 200);
      const auto id = a["id"].get<std::int64_t>();
      ASSERT_GT(id, last_id);
      last_id = id;
      ++ok;
    } else {
      ASSERT_EQ(error_code(a), "rate_limited") << line;
    }
  }
  EXPECT_GT(ok, 0);
}

TEST(Daemon, PipelinedRequestsAreAllAnsweredInOrder) {
  DaemonProcess d(virtual_config());
  constexpr int kRequests = 10000;
  std::string burst;
  for (int i = 0; i < kRequests; ++i) burst += fmt::format("{{\"cmd\":\"status\",\"id\":{}}}\n", i);

  // Written and read at the same time, as a pipelining client does: every line gets its answer.
  {
    const int fd = raw_connect(d.socket());
    ASSERT_GE(fd, 0);
    std::string partial;
    std::vector<std::string> lines;
    std::size_t sent = 0;
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    while (lines.size() < kRequests && std::chrono::steady_clock::now() < deadline) {
      sent = write_some(fd, burst, sent);
      if (!read_lines(fd, partial, lines, 10ms)) break;
    }
    EXPECT_EQ(sent, burst.size());
    expect_status_answers(lines, kRequests);
    ::close(fd);
  }

  // Backpressure: a client that writes everything before reading anything is not read any further once
  // its answers back up (its writes stop being taken), and nothing is lost when it reads at last.
  {
    const int fd = raw_connect(d.socket());
    ASSERT_GE(fd, 0);
    std::string big;
    for (int i = 0; i < 10 * kRequests; ++i) big += fmt::format("{{\"cmd\":\"status\",\"id\":{}}}\n", i);
    std::size_t sent = 0;
    for (int i = 0; i < 100; ++i) {  // 1 s: the daemon takes what it can, then stops reading
      sent = write_some(fd, big, sent);
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_LT(sent, big.size());  // 3 MB of requests without reading: the writer is held back
    const std::size_t complete = big.rfind('\n', sent == 0 ? 0 : sent - 1) + 1;
    const int lines_sent = static_cast<int>(std::count(big.begin(), big.begin() + complete, '\n'));
    ::shutdown(fd, SHUT_WR);  // a partial last line is dropped at end of input
    std::string partial;
    std::vector<std::string> lines;
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    while (std::chrono::steady_clock::now() < deadline && read_lines(fd, partial, lines, 100ms)) {
    }
    expect_status_answers(lines, lines_sent);
    EXPECT_TRUE(partial.empty());
    ::close(fd);
  }
  auto c = d.connect();
  const json st = status(c);
  EXPECT_EQ(st["clients"]["dropped"], 0);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, ClientThatStopsReadingIsDisconnectedAfterTheStallTimeout) {
  DaemonProcess d(modified_config("burst: 200}", "burst: 200, stall_timeout_ms: 500}"));
  const int fd = raw_connect(d.socket());
  ASSERT_GE(fd, 0);
  std::string big;
  for (int i = 0; i < 100000; ++i)
    big += R"({"cmd":"status"})"
           "\n";
  std::size_t sent = 0;
  for (int i = 0; i < 50; ++i) {
    sent = write_some(fd, big, sent);
    std::this_thread::sleep_for(10ms);
  }
  auto c = d.connect();
  const json st = wait_for(
      c, [](const json& s) { return s["clients"]["dropped"] == 1; }, 20s);
  // (the stalled client was the only one dropped, and is gone)
  EXPECT_EQ(st["clients"]["dropped"], 1);
  EXPECT_EQ(st["clients"]["connected"], 1);  // only c
  ::close(fd);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, BurstOfConnectsIsServedOrToldTooManyClients) {
  DaemonProcess d(virtual_config());
  constexpr int kConnects = 50;
  constexpr int kMaxClients = 16;  // clients.max of the virtual config
  auto c = d.connect();
  ASSERT_EQ(wait_for(c, [](const json& s) { return s["clients"]["connected"] == 1; })["clients"]["connected"],
            1);
  // Stopped, the daemon accepts nothing: all 50 connects wait in the listen backlog at once.
  ASSERT_EQ(::kill(d.pid(), SIGSTOP), 0);
  std::vector<int> fds;
  int failed = 0, last_errno = 0;
  for (int i = 0; i < kConnects; ++i) {
    const int fd = raw_connect(d.socket(), &last_errno);
    if (fd < 0) {
      ++failed;
    } else {
      fds.push_back(fd);
    }
  }
  ASSERT_EQ(::kill(d.pid(), SIGCONT), 0);
  EXPECT_EQ(failed, 0) << "connect failed: " << std::strerror(last_errno);
  int served = 0, refused = 0;
  for (const int fd : fds) {
    std::string hello = R"({"cmd":"hello","id":5})"
                        "\n";
    write_some(fd, hello, 0);
    std::string partial;
    std::vector<std::string> lines;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (lines.empty() && std::chrono::steady_clock::now() < deadline &&
           read_lines(fd, partial, lines, 100ms)) {
    }
    ASSERT_FALSE(lines.empty());
    const json a = json::parse(lines.front());
    if (a.value("ok", false)) {
      EXPECT_EQ(a["id"], 5);
      ++served;
    } else {
      EXPECT_NE(a["error"]["message"].get<std::string>().find("too many clients"), std::string::npos)
          << a.dump();
      ++refused;
    }
  }
  EXPECT_EQ(served, kMaxClients - 1);  // c holds one place
  EXPECT_EQ(served + refused, kConnects);
  for (const int fd : fds) ::close(fd);
  EXPECT_EQ(status(c)["clients"]["rejected"], kConnects - (kMaxClients - 1));
  EXPECT_EQ(d.stop(), 0) << d.log();
}

/// Starts a slow move, injects `kind` on `drive` after `delay` and returns the status once the fault
/// has latched (the latch is asserted by the caller through the returned status).
json fault_during_move(daemon::Client& c, const json& target, double duration, std::chrono::milliseconds delay,
                       int drive, const char* kind) {
  const json move = c.request({{"cmd", "move"}, {"pose", target}, {"duration", duration}});
  EXPECT_TRUE(move.value("ok", false)) << move.dump();
  std::this_thread::sleep_for(delay);
  const json inject = c.request({{"cmd", "inject_fault"}, {"drive", drive}, {"kind", kind}});
  EXPECT_TRUE(inject.value("ok", false)) << inject.dump();
  return wait_for(c, [](const json& s) { return s["fault"]["latched"].get<bool>(); }, 5s);
}

TEST(Daemon, InjectedDriveFaultLatchesAndStopsAllLegs) {
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  enable(c);
  json st = fault_during_move(c, pose(0.1, 0.05, 1.65, 0, 0, 0.05), 4.0, 800ms, 2, "fault");
  ASSERT_TRUE(st["fault"]["latched"].get<bool>());
  EXPECT_EQ(st["fault"]["reason"], "drive_fault");
  EXPECT_EQ(st["fault"]["drive"], 2);
  EXPECT_EQ(st["power"], "quick_stop");
  // All six stop together: none stays enabled, and the actual lengths stop changing.
  std::this_thread::sleep_for(500ms);
  st = status(c);
  for (const auto& dr : st["drives"]) EXPECT_NE(dr["state"], "enabled") << st["drives"].dump();
  const json legs_then = st["legs"]["actual"];
  std::this_thread::sleep_for(300ms);
  const json legs_now = status(c)["legs"]["actual"];
  for (std::size_t i = 0; i < kLegs; ++i)
    EXPECT_NEAR(legs_now[i].get<double>(), legs_then[i].get<double>(), 1e-5) << i;

  // Latched until reset: motion commands are refused with the reason.
  const json refused = c.request({{"cmd", "move"}, {"pose", pose(0, 0, 1.58, 0, 0, 0)}});
  EXPECT_EQ(error_code(refused), "fault_latched");
  EXPECT_EQ(error_code(c.request({{"cmd", "enable"}})), "fault_latched");
  EXPECT_TRUE(c.request({{"cmd", "reset"}}).value("ok", false));
  st = status(c);
  EXPECT_FALSE(st["fault"]["latched"].get<bool>());
  EXPECT_EQ(st["fault"]["count"], 1);
  enable(c);  // the platform can be enabled again where it stopped
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, AWarningEmcyStopsOnThePathAndDisables) {
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  enable(c);
  json st = fault_during_move(c, pose(0.1, 0.05, 1.65, 0, 0, 0.05), 4.0, 800ms, 4, "can_warning");
  EXPECT_EQ(st["fault"]["reason"], "emcy_warning");
  EXPECT_EQ(st["fault"]["drive"], 4);
  EXPECT_EQ(st["fault"]["error_code"], 0x8120);
  EXPECT_EQ(st["fault"]["stop"], "path_stop");
  // Braking on the path (the drives keep following), then disabled at rest on the command.
  st = wait_for(
      c,
      [](const json& s) {
        bool all_disabled = s["power"] == "disabled";
        for (const auto& dr : s["drives"]) all_disabled = all_disabled && dr["state"] == "disabled";
        return all_disabled;
      },
      10s);
  EXPECT_EQ(st["power"], "disabled");
  for (const auto& dr : st["drives"]) {
    EXPECT_EQ(dr["state"], "disabled") << st["drives"].dump();
    EXPECT_NEAR(dr["actual"].get<double>(), dr["commanded"].get<double>(), 2e-4) << st["drives"].dump();
  }
  EXPECT_EQ(st["bus"]["emcy_warnings"], 1);
  EXPECT_TRUE(c.request({{"cmd", "reset"}}).value("ok", false));
  enable(c);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, ADriveThatRebootsIsReportedAndResetConfiguresItAgain) {
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  enable(c);
  json st = fault_during_move(c, pose(0, 0.05, 1.62, 0, 0, 0), 3.0, 500ms, 2, "reboot");
  EXPECT_EQ(st["fault"]["reason"], "drive_rebooted");
  EXPECT_EQ(st["fault"]["drive"], 2);
  EXPECT_EQ(st["fault"]["stop"], "quick_stop");
  EXPECT_EQ(st["power"], "quick_stop");
  // `reset` configures the drive again (no daemon restart), then the platform enables and moves.
  const json reset = c.request({{"cmd", "reset"}});
  ASSERT_TRUE(reset.value("ok", false)) << reset.dump() << d.log();
  st = status(c);
  EXPECT_FALSE(st["fault"]["latched"].get<bool>());
  EXPECT_FALSE(st["bus"]["reconfiguring"].get<bool>());
  enable(c);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0, 0, 1.60, 0, 0, 0)}, {"duration", 1.0}}).value("ok", false));
  st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); }, 10s);
  EXPECT_TRUE(st["target"]["reached"].get<bool>());
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st["fault"].dump();
  EXPECT_NE(d.log().find("rebooted drives configured and operational again"), std::string::npos) << d.log();
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(Daemon, SigtermStopsOnThePathDisablesAndExitsZero) {
  DaemonProcess d(virtual_config());
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-sigterm.csv";
  {
    auto c = d.connect();
    enable(c);
    ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));
    ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0, 0.08, 1.64, 0.03, 0, 0)}, {"duration", 3.0}})
                    .value("ok", false));
    std::this_thread::sleep_for(1s);
  }
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  EXPECT_NE(d.log().find("stopped cleanly"), std::string::npos) << d.log();
  struct stat info {};
  EXPECT_NE(::stat(d.socket().c_str(), &info), 0) << "socket file left behind";

  // The recording ends at rest with the drives disabled, and every row kept the leg limits.
  const Recording rec = read_recording(csv);
  ASSERT_GT(rec.rows.size(), 100u);
  const auto ldot = rec.legs("ldot"), lddot = rec.legs("lddot");
  ASSERT_EQ(ldot.size(), rec.rows.size());
  ASSERT_EQ(lddot.size(), rec.rows.size());
  for (std::size_t k = 0; k < rec.rows.size(); ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      ASSERT_LE(std::abs(ldot[k][i]), 0.2 * (1 + 1e-6)) << "row " << k;
      ASSERT_LE(std::abs(lddot[k][i]), 0.6 * (1 + 1e-6)) << "row " << k;
    }
  }
  const std::vector<double>& last = rec.rows.back();
  EXPECT_EQ(last[rec.col("sdot")], 0.0);
  EXPECT_EQ(last[rec.col("power")], 0.0);  // disabled
  EXPECT_LT(last[rec.col("s")], 1.0);      // stopped on the path before the end of the 3 s move
  ::unlink(csv.c_str());
}

// A follow-mode stream over the socket at 200 Hz asking 3x the leg velocity limit, a pause longer than
// the stream time-out, then a second follow stream started while the platform still moves: the
// recorded commanded lengths keep both limits on every cycle, judged by their own finite differences.
TEST(Daemon, FollowStreamsAboveTheLimitsKeepTheCommandedLegsWithinThem) {
  DaemonProcess d(virtual_config());
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-follow.csv";
  auto c = d.connect();
  enable(c);
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));
  // Heave and sway at about 3x the leg velocity limit (a heave moves each leg at ~0.9 of the speed),
  // +-15 cm: follow mode never runs past the newest sample, so the platform needs a span several of its
  // stopping distances (3.3 cm at 0.2 m/s) long to reach the velocity limit between reversals.
  constexpr double kHeave = 0.15;  // [m]
  auto send_stream = [&](double t0, double seconds, double phase, bool* moving_at_start) {
    const double w = 3.0 * 0.2 / (0.9 * kHeave);
    for (int k = 0; k <= static_cast<int>(seconds * 200); ++k) {
      const double t = k / 200.0;
      const json p = pose(0.02 * std::sin(0.5 * w * t + phase), 0.0, 1.58 + kHeave * std::sin(w * t + phase), 0, 0, 0);
      const json s = c.request({{"cmd", "stream"}, {"t", t0 + t}, {"pose", p}, {"mode", "follow"}});
      ASSERT_TRUE(s.value("ok", false)) << s.dump();
      if (k == 0 && moving_at_start != nullptr) *moving_at_start = status(c)["path"]["sdot"].get<double>() > 0;
      std::this_thread::sleep_for(5ms);
    }
  };
  send_stream(0.0, 2.0, 0.0, nullptr);
  json st = status(c);
  EXPECT_EQ(st["stream"]["mode"], "follow");
  EXPECT_GT(st["stream"]["lag_m"].get<double>(), 0.0);
  std::this_thread::sleep_for(150ms);  // longer than the 100 ms stream time-out: heads for the last sample
  bool moving = false;
  send_stream(10.0, 1.0, 1.5, &moving);
  EXPECT_TRUE(moving) << "the second stream should start while the platform still moves";
  st = wait_for(c, [](const json& s) { return s["planner"] == "finished"; });
  ASSERT_EQ(st["planner"], "finished") << st.dump();
  EXPECT_EQ(st["counters"]["infeasible_cycles"], 0);
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
  EXPECT_EQ(st["fault"]["latched"], false);

  const auto legs = read_recording(csv).legs("l");
  ASSERT_GT(legs.size(), 1000u);
  EXPECT_EQ(status(c)["recorder"]["dropped_rows"], 0);
  const double ts = 0.002, length_resolution = 1e-13;  // round-off of a ~2 m length (recorded exactly)
  double worst_v = 0, worst_a = 0;
  int violations = 0;
  for (std::size_t k = 1; k < legs.size(); ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double v = std::abs(legs[k][i] - legs[k - 1][i]) / ts;
      worst_v = std::max(worst_v, v);
      if (v > 0.2 + 2 * length_resolution / ts) ++violations;
      if (k + 1 < legs.size()) {
        const double a = std::abs(legs[k + 1][i] - 2 * legs[k][i] + legs[k - 1][i]) / (ts * ts);
        worst_a = std::max(worst_a, a);
        if (a > 0.6 + 4 * length_resolution / (ts * ts)) ++violations;
      }
    }
  }
  EXPECT_EQ(violations, 0) << "worst |v| " << worst_v << " m/s, worst |a| " << worst_a << " m/s^2";
  EXPECT_GT(worst_v, 0.19) << "the stream asks more than the limit, so the legs should reach it";
  std::printf("follow streams: %zu recorded cycles, worst |v| %.6f m/s, worst |a| %.6f m/s^2\n", legs.size(), worst_v,
              worst_a);
  ::unlink(csv.c_str());
  EXPECT_EQ(d.stop(), 0) << d.log();
}

// sd_notify: READY=1 once the loop runs, then WATCHDOG=1 while it advances, STOPPING=1 on SIGTERM
// (a datagram socket stands in for systemd's NOTIFY_SOCKET).
TEST(Daemon, NotifiesReadyAndWatchdog) {
  const std::string path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-notify.sock";
  ::unlink(path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  const timeval timeout{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  std::string messages;
  {
    DaemonProcess d(virtual_config(), {}, {"NOTIFY_SOCKET=" + path, "WATCHDOG_USEC=400000"});
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (messages.find("WATCHDOG=1") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      char buffer[512];
      const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
      if (n > 0) messages.append(buffer, static_cast<std::size_t>(n)).append("|");
    }
    EXPECT_EQ(d.stop(), 0) << d.log();
  }
  char buffer[512];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) {
    messages.append(buffer, static_cast<std::size_t>(n)).append("|");
  }
  ::close(fd);
  ::unlink(path.c_str());
  const auto ready = messages.find("READY=1");
  ASSERT_NE(ready, std::string::npos) << messages;
  EXPECT_NE(messages.find("WATCHDOG=1", ready), std::string::npos) << messages;
  EXPECT_NE(messages.find("STOPPING=1", ready), std::string::npos) << messages;
}

TEST(Daemon, CheckConfigPrintsFiguresAndBadConfigNamesFileLineKey) {
  std::string out;
  EXPECT_EQ(run_stewartd({"--config", virtual_config(), "--check-config"}, out), 0) << out;
  EXPECT_NE(out.find("bus load"), std::string::npos) << out;
  EXPECT_NE(out.find("total-orientation"), std::string::npos) << out;
  EXPECT_NE(out.find("configuration OK"), std::string::npos) << out;

  const std::string bad = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-bad.yaml";
  {
    std::ifstream in(virtual_config());
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    text.replace(text.find("  stream_timeout_ms:"), 19, "  stream_timeuot_ms:");
    std::ofstream(bad) << "rig: " << DaemonProcess::source_dir() << "/config/rigs/paper-rig.yaml\n"
                       << text.substr(text.find("\nhal:") + 1);
  }
  EXPECT_EQ(run_stewartd({"--config", bad, "--check-config"}, out), 2) << out;
  EXPECT_NE(out.find(bad + ":"), std::string::npos) << out;
  EXPECT_NE(out.find("stream_timeuot_ms"), std::string::npos) << out;

  // A rig path the file system refuses (a name of 400 characters) or that is a directory: the error
  // names the config file, the line and the key, like any other config error.
  for (const std::string& rig : {"/tmp/" + std::string(400, 'r') + ".yaml", std::string("/tmp")}) {
    {
      std::ifstream in(virtual_config());
      std::stringstream s;
      s << in.rdbuf();
      const std::string text = s.str();
      std::ofstream(bad) << "# a comment line\nrig: " << rig << "\n" << text.substr(text.find("\nhal:") + 1);
    }
    EXPECT_EQ(run_stewartd({"--config", bad, "--check-config"}, out), 2) << out;
    EXPECT_NE(out.find(bad + ":2: rig: "), std::string::npos) << out;
  }

  // The simulated drives' settings where they used to be, inside canopen: refused with where they went.
  {
    std::ifstream in(virtual_config());
    std::stringstream s;
    s << in.rdbuf();
    std::string text = "rig: " + DaemonProcess::source_dir() + "/config/rigs/paper-rig.yaml\n" +
                       s.str().substr(s.str().find("\nhal:") + 1);
    const auto drives_end = text.find("\n\nsimulation:");
    ASSERT_NE(drives_end, std::string::npos);
    text.insert(drives_end + 1, "  simulation:\n    max_velocity: 0.3\n");
    // The error names the line of the key's value, the block map below `simulation:`.
    const auto line = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(drives_end) + 1, '\n') + 2;
    std::ofstream(bad) << text;
    EXPECT_EQ(run_stewartd({"--config", bad, "--check-config"}, out), 2) << out;
    EXPECT_NE(out.find(bad + ":" + std::to_string(line) + ": canopen.simulation: the simulated drives have a "
                                                          "top-level `simulation:` section"),
              std::string::npos)
        << out;
  }
  ::unlink(bad.c_str());
}

}  // namespace
}  // namespace stewart::test
