// End-to-end tests of stewartd: the real binary on the virtual backend (six simulated CiA 402 drives
// behind the CANopen master, in-process bus), driven only through its command socket.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <fstream>
#include <sstream>
#include <thread>

#include "daemon_process.hpp"
#include "daemon_status.hpp"

namespace stewart::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::string virtual_config() { return DaemonProcess::source_dir() + "/config/stewartd-virtual.yaml"; }

/// The virtual config with `from` replaced by `to` (and the rig path made absolute), in /tmp.
std::string modified_config(const std::string& from, const std::string& to) {
  std::ifstream in(virtual_config());
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  text.replace(text.find("rig: rigs/"), 10, "rig: " + DaemonProcess::source_dir() + "/config/rigs/");
  const std::string path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" + std::to_string(std::hash<std::string>{}(to)) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

json pose(double x, double y, double z, double roll, double pitch, double yaw) {
  return json::array({x, y, z, roll, pitch, yaw});
}

std::string error_code(const json& response) {
  return response.value("ok", false) ? "ok" : response["error"]["code"].get<std::string>();
}

void enable(daemon::Client& c) {
  const json r = c.request({{"cmd", "enable"}, {"id", 1}});
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  ASSERT_EQ(status(c)["power"], "enabled");
}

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

TEST(Daemon, InjectedDriveFaultLatchesAndStopsAllLegs) {
  DaemonProcess d(virtual_config());
  auto c = d.connect();
  enable(c);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0.1, 0.05, 1.65, 0, 0, 0.05)}, {"duration", 4.0}})
                  .value("ok", false));
  std::this_thread::sleep_for(800ms);
  const json inject = c.request({{"cmd", "inject_fault"}, {"drive", 2}, {"kind", "fault"}});
  ASSERT_TRUE(inject.value("ok", false)) << inject.dump();
  json st = wait_for(c, [](const json& s) { return s["fault"]["latched"].get<bool>(); }, 5s);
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
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(legs_now[i].get<double>(), legs_then[i].get<double>(), 1e-5) << i;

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
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) header.push_back(f);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::vector<double> row, last;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    row.clear();
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) row.push_back(std::stod(f));
    ASSERT_EQ(row.size(), header.size());
    for (int i = 0; i < 6; ++i) {
      ASSERT_LE(std::abs(row[col("ldot" + std::to_string(i))]), 0.2 * (1 + 1e-6)) << "row " << rows;
      ASSERT_LE(std::abs(row[col("lddot" + std::to_string(i))]), 0.6 * (1 + 1e-6)) << "row " << rows;
    }
    last = row;
    ++rows;
  }
  ASSERT_GT(rows, 100u);
  EXPECT_EQ(last[col("sdot")], 0.0);
  EXPECT_EQ(last[col("power")], 0.0);  // disabled
  EXPECT_LT(last[col("s")], 1.0);      // stopped on the path before the end of the 3 s move
  ::unlink(csv.c_str());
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
  ::unlink(bad.c_str());
}

}  // namespace
}  // namespace stewart::test
