// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The daemon on a real kernel CAN bus, exactly as on a rig: `stewart-drivesim` (six simulated
// CiA 402 drives) and `stewartd` with the canopen backend run as separate processes on vcan0, while
// `candump -l` captures the bus. Through the command socket only (and stewartctl --json): boot,
// configure, enable, move, stream, stop, then a fault injected in one drive (drivesim's stdin) ->
// coordinated stop (latched fault, all six legs stopped), reset, a disable mid-move (path stop), SIGTERM.
// Afterwards the capture is checked against the daemon's own recording (`record start/stop`: the RPDO
// target positions per node as sent, every cycle, in order), and replayed with `canplayer` into a second candump, read back with the
// project's reader, which must yield the same frames and the same leg-command sequence.
// A second session on a fresh drivesim: `stewartd --check-config --probe-bus` (identity, and a mismatch),
// one drive power-cycled while enabled (reported as a reboot, `reset` configures it again), `kill -9` of
// the daemon mid-move judged from the drive side (drivesim's `stops`: detection, stop, state per leg),
// and homing with incremental encoders through the socket.
//
// Label "vcan": run by tools/vcan-vm/run-vcan-tests.sh (in the CAN VM here). Without vcan0 it skips with
// the reason, or fails when STEWART_REQUIRE_VCAN=1. Functional assertions only: the VM's timing is not
// faithful, so every wait is a generous time-out.
#include <fcntl.h>
#include <glob.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>
#include <tuple>

#include "daemon_process.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/can/socketcan_bus.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/canopen/cob_id.hpp"
#include "drivesim_commands.hpp"
#include "hal/canopen/pdo.hpp"
#include "recording.hpp"
#include "stewart/config/config_node.hpp"

using namespace stewart;
using nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;
using test::read_recording;
using test::Recording;

namespace {

const std::string kConfig = STEWART_VCAN_CONFIG;
const std::string kDrivesim = STEWART_DRIVESIM_BINARY;
const std::string kStewartctl = STEWARTCTL_BINARY;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A helper process (drive simulator, candump, canplayer, stewartctl): stdout+stderr to a file, stdin
/// from a pipe when asked.
class Child {
 public:
  Child(std::vector<std::string> args, const std::string& output, bool with_stdin = false,
        const std::string& cwd = {})
      : output_(output) {
    int fds[2] = {-1, -1};
    if (with_stdin && ::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      if (with_stdin) {
        ::dup2(fds[0], STDIN_FILENO);
        ::close(fds[1]);
      }
      const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) _exit(126);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execvp(argv[0], argv.data());
      _exit(127);
    }
    if (with_stdin) {
      ::close(fds[0]);
      stdin_ = fds[1];
    }
  }
  ~Child() {
    if (stdin_ >= 0) ::close(stdin_);
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait_exit(seconds(5));
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void write_line(const std::string& line) {
    const std::string l = line + "\n";
    if (::write(stdin_, l.data(), l.size()) != static_cast<ssize_t>(l.size())) throw std::runtime_error("write failed");
  }
  bool running() {
    if (status_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return false;
    }
    return true;
  }
  /// Exit status, or nullopt when still running after `timeout`.
  std::optional<int> wait_exit(Clock::duration timeout) {
    const auto deadline = Clock::now() + timeout;
    while (running() && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(10));
    return status_;
  }
  std::optional<int> stop(int signal, Clock::duration timeout) {
    if (running()) ::kill(pid_, signal);
    return wait_exit(timeout);
  }
  std::string output() const { return read_file(output_); }

 private:
  pid_t pid_ = -1;
  int stdin_ = -1;
  std::string output_;
  std::optional<int> status_;
};

/// RPDO target positions [counts] of the six drives, one entry per SYNC.
using CycleTargets = std::array<std::int32_t, kLegs>;

struct DecodedCapture {
  std::vector<CycleTargets> cycles;
  std::size_t incomplete = 0;  ///< SYNCs not preceded by exactly the six RPDOs (a lost frame)
};

DecodedCapture decode_cycles(const std::vector<can::CandumpRecord>& log) {
  DecodedCapture d;
  CycleTargets current{};
  unsigned seen = 0, count = 0;
  for (const auto& r : log) {
    const auto cob = canopen::classify_cob_id(r.frame.id);
    if (cob.kind == canopen::CobKind::kRpdo1 && cob.node >= 1 && cob.node <= 6) {
      if (const auto pdo = canopen::decode_rpdo(r.frame)) {
        current[cob.node - 1u] = pdo->target_position;
        seen |= 1u << (cob.node - 1u);
        ++count;
      }
    } else if (cob.kind == canopen::CobKind::kSync && r.frame.dlc == 0) {
      if (seen == 0x3F && count == kLegs) {
        d.cycles.push_back(current);
      } else if (count != 0) {
        ++d.incomplete;
      }
      seen = count = 0;
    }
  }
  return d;
}

/// The targets the daemon recorded as sent (`sent0..5`: each RPDO's target, exact), converted to counts,
/// every row: disabled, enabling, enabled, disabling on the path and quick stop alike (while not
/// following, the master sends each powered drive's held last target and the others their actual
/// positions; the commanded columns `l0..5` show the actual positions then, a few counts off).
struct RecordedCounts {
  std::vector<CycleTargets> rows;
  std::size_t enabled = 0;     ///< rows recorded with power "enabled"
  std::size_t disabling = 0;   ///< rows recorded with power "disabling" (braking on the path)
  std::size_t quick_stop = 0;  ///< rows recorded with power "quick_stop"
  std::size_t off_command = 0;  ///< rows where some sent target is more than a count from the commanded `l`
  bool moved = false;          ///< some rows differ from the first one (the session did move)
};

RecordedCounts recorded_counts(const std::string& path, const canopen::CanopenConfig& config) {
  const Recording recording = read_recording(path);
  const std::vector<double> power = recording.column("power");
  const auto sent = recording.legs("sent");
  const auto commanded = recording.legs("l");
  if (power.size() != recording.rows.size() || sent.size() != recording.rows.size() ||
      commanded.size() != recording.rows.size()) {
    throw std::runtime_error(path + ": no power, sent or commanded leg columns");
  }
  RecordedCounts rec;
  for (std::size_t k = 0; k < sent.size(); ++k) {
    if (power[k] == 2) ++rec.enabled;     // PowerState::kEnabled
    if (power[k] == 3) ++rec.disabling;   // PowerState::kDisabling
    if (power[k] == 4) ++rec.quick_stop;  // PowerState::kQuickStop
    CycleTargets t{};
    bool off = false;
    for (std::size_t i = 0; i < kLegs; ++i) {
      // NaN (nothing sent in that cycle) fails here too: the recording covers no homing or reconfiguration.
      if (!config.drives[i].units.to_counts(sent[k][i], t[i])) {
        throw std::runtime_error(path + ": sent target not a count in row " + std::to_string(k + 1) + " leg " +
                                 std::to_string(i) + ": " + std::to_string(sent[k][i]));
      }
      std::int32_t c = 0;
      off = off || !config.drives[i].units.to_counts(commanded[k][i], c) || std::abs(c - t[i]) > 1;
    }
    if (off) ++rec.off_command;
    if (!rec.rows.empty() && t != rec.rows.front()) rec.moved = true;
    rec.rows.push_back(t);
  }
  return rec;
}

/// Index of the capture cycle where the recorded sequence starts (every row equal to its cycle, count for
/// count: the sent columns are written exactly), or a message saying why there is none. Up to `unsent`
/// rows may be missing from the capture: cycles whose frames the daemon counted as refused by the bus
/// (a refused RPDO or SYNC leaves no complete cycle on the bus for that row).
std::string align(const std::vector<CycleTargets>& capture, const std::vector<CycleTargets>& rows,
                  std::size_t& offset, std::size_t unsent = 0) {
  if (rows.empty()) return "the recording has no rows";
  const auto same = [](const CycleTargets& a, const CycleTargets& b) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      if (a[i] != b[i]) return false;
    }
    return true;
  };
  std::size_t best = 0, best_at = 0, best_j = 0;
  for (std::size_t o = 0; o < capture.size(); ++o) {
    std::size_t k = 0, j = 0, skipped = 0;
    for (; k < rows.size(); ++k) {
      if (o + j < capture.size() && same(capture[o + j], rows[k])) {
        ++j;
      } else if (skipped < unsent) {
        ++skipped;  // this row never went out
      } else {
        break;
      }
    }
    if (k == rows.size()) {
      offset = o;
      return {};
    }
    if (k > best) {
      best = k;
      best_at = o;
      best_j = j;
    }
  }
  std::string why = "no run of " + std::to_string(capture.size()) + " captured cycles matches the " +
                    std::to_string(rows.size()) + " recorded rows" +
                    (unsent ? " (" + std::to_string(unsent) + " of them may be missing: refused sends)" : "") +
                    "; the longest match is " + std::to_string(best) + " rows from cycle " + std::to_string(best_at);
  // Where it breaks, and whether one cycle is missing on either side (a row that never went out, or a
  // cycle on the bus the recording lacks).
  const auto counts = [](const CycleTargets& t) {
    std::string text;
    for (const auto c : t) text += " " + std::to_string(c);
    return text;
  };
  const std::size_t at = best_at + best_j;
  if (best < rows.size() && at < capture.size()) {
    why += "; row " + std::to_string(best) + " recorded" + counts(rows[best]) + ", captured" + counts(capture[at]);
    if (at + 1 < capture.size() && same(rows[best], capture[at + 1])) why += " (the bus has one cycle more here)";
    if (best + 1 < rows.size() && same(rows[best + 1], capture[at])) why += " (the recording has one row more here)";
  }
  return why;
}

/// What the kernel dropped on its way to the sockets, summed over the CPUs: /proc/net/softnet_stat
/// (hexadecimal; column 2 frames dropped because the input backlog was full, column 3 softirq runs cut
/// short) and vcan0's own drop counters.
struct KernelDrops {
  std::uint64_t backlog_dropped = 0, squeezed = 0, vcan_rx_dropped = 0, vcan_tx_dropped = 0;
  std::string text() const {
    return "backlog_dropped=" + std::to_string(backlog_dropped) + " time_squeeze=" + std::to_string(squeezed) +
           " vcan0 rx_dropped=" + std::to_string(vcan_rx_dropped) + " tx_dropped=" + std::to_string(vcan_tx_dropped);
  }
};

KernelDrops kernel_drops() {
  KernelDrops k;
  std::ifstream softnet("/proc/net/softnet_stat");
  for (std::string line; std::getline(softnet, line);) {
    std::istringstream in(line);
    std::string processed, dropped, squeezed;
    in >> processed >> dropped >> squeezed;
    if (!squeezed.empty()) {
      k.backlog_dropped += std::stoull(dropped, nullptr, 16);
      k.squeezed += std::stoull(squeezed, nullptr, 16);
    }
  }
  const auto stat = [](const char* name) {
    std::ifstream in(std::string("/sys/class/net/vcan0/statistics/") + name);
    std::uint64_t v = 0;
    in >> v;
    return v;
  };
  k.vcan_rx_dropped = stat("rx_dropped");
  k.vcan_tx_dropped = stat("tx_dropped");
  return k;
}

/// The daemon's TX counters from `status`: RPDOs each drive's sends were refused, and refused SYNCs.
struct TxCounters {
  std::array<std::uint64_t, kLegs> rpdo{};
  std::uint64_t sync = 0;
  std::string text() const {
    std::string t = "rpdo tx_errors";
    for (const auto e : rpdo) t += " " + std::to_string(e);
    return t + ", sync_errors " + std::to_string(sync);
  }
};

TxCounters tx_counters(const json& status) {
  TxCounters c;
  for (std::size_t i = 0; i < kLegs; ++i) c.rpdo[i] = status["drives"][i]["tx_errors"].get<std::uint64_t>();
  c.sync = status["bus"]["sync_errors"].get<std::uint64_t>();
  return c;
}

canopen::CanopenConfig load_canopen() {
  return canopen::parse_canopen_config(ConfigNode::load_file(kConfig).at("canopen"));
}

/// Shared by the ordered tests of the suite: one rig session.
struct Session {
  std::string dir;
  std::unique_ptr<Child> drives, capture;
  std::unique_ptr<test::DaemonProcess> daemon;
  std::unique_ptr<daemon::Client> client;
  std::string recording;
  TxCounters tx_at_record_start, tx_at_record_stop;
  KernelDrops drops_at_start;
  std::int64_t next_id = 1;

  json request(json r, milliseconds timeout = milliseconds(30000)) {
    r["id"] = next_id++;
    return client->request(r, timeout);
  }
  json status() { return request({{"cmd", "status"}})["status"]; }
  /// Polls status until pred(status) or the time-out; returns the last status.
  template <typename Pred>
  json wait_status(Pred pred, Clock::duration timeout) {
    const auto deadline = Clock::now() + timeout;
    json st = status();
    while (!pred(st) && Clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(50));
      st = status();
    }
    return st;
  }
  /// stewartctl --json CMD...: its parsed output and exit status.
  json ctl(std::vector<std::string> args, int& exit_status) {
    std::vector<std::string> argv{kStewartctl, "--json", "--timeout", "60", "-s", daemon->socket()};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv, dir + "/stewartctl.out");
    exit_status = c.wait_exit(seconds(90)).value_or(-1);
    const std::string out = c.output();
    const auto first = out.find('{');
    return first == std::string::npos ? json{{"raw", out}} : json::parse(out.substr(first, out.find('\n', first) - first));
  }
};

Session* g_session = nullptr;

std::string require_vcan0() {
  const std::string why = can::SocketCanBus::probe("vcan0");
  if (!why.empty() && std::getenv("STEWART_REQUIRE_VCAN") != nullptr &&
      std::string(std::getenv("STEWART_REQUIRE_VCAN")) == "1") {
    ADD_FAILURE() << "STEWART_REQUIRE_VCAN=1 but vcan0 cannot be used: " << why;
  }
  return why;
}

class DaemonOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = require_vcan0();
    if (!why.empty()) GTEST_SKIP() << why;
    if (g_session == nullptr) GTEST_SKIP() << "no rig session (an earlier step failed)";
  }
  Session& s() { return *g_session; }
};

bool all_drives(const json& st, const std::string& state) {
  for (const auto& d : st["drives"]) {
    if (d["state"] != state) return false;
  }
  return st["drives"].size() == kLegs;
}

bool none_enabled(const json& st) {
  for (const auto& d : st["drives"]) {
    if (d["state"] == "enabled") return false;
  }
  return true;
}

/// A session directory /tmp/<prefix>.XXXXXX and stewart-drivesim on vcan0 reading `config` (stdin a pipe).
std::unique_ptr<Session> start_session(const char* prefix, const std::string& config = kConfig) {
  auto session = std::make_unique<Session>();
  std::string dir_template = std::string("/tmp/") + prefix + ".XXXXXX";
  if (::mkdtemp(dir_template.data()) == nullptr) throw std::runtime_error("mkdtemp " + dir_template + " failed");
  session->dir = dir_template;
  session->drives = std::make_unique<Child>(std::vector<std::string>{kDrivesim, "-c", config, "-i", "vcan0", "-q"},
                                            session->dir + "/drivesim.out", true);
  return session;
}

}  // namespace

TEST(DaemonOnVcanBoot, DrivesimAndStewartdBootOnVcan0) {
  const std::string why = require_vcan0();
  if (!why.empty()) GTEST_SKIP() << why;
  auto session = start_session("stewart-vcan-session");
  session->recording = session->dir + "/record.csv";
  session->drops_at_start = kernel_drops();
  // candump -l names its file candump-<date>.log in its working directory; a large socket buffer
  // keeps up with 7,000 frames/s under emulation, and -d writes a DROPCOUNT line into the log whenever
  // its socket lost frames all the same.
  session->capture = std::make_unique<Child>(std::vector<std::string>{"candump", "-l", "-d", "-r", "8388608", "vcan0"},
                                             session->dir + "/candump.out", false, session->dir);
  std::this_thread::sleep_for(milliseconds(300));
  ASSERT_TRUE(session->drives->running()) << session->drives->output();
  ASSERT_TRUE(session->capture->running()) << "candump: " << session->capture->output();
  // DaemonProcess waits until the socket answers hello: map build + CANopen boot and configuration.
  session->daemon = std::make_unique<test::DaemonProcess>(kConfig);
  session->client = std::make_unique<daemon::Client>(session->daemon->socket());
  g_session = session.release();

  auto& s = *g_session;
  const json hello = s.request({{"cmd", "hello"}});
  EXPECT_EQ(hello["backend"], "canopen:vcan0");
  const json st = s.wait_status([](const json& t) { return all_drives(t, "disabled"); }, seconds(20));
  EXPECT_EQ(st["power"], "disabled");
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st.dump();
  EXPECT_TRUE(all_drives(st, "disabled")) << st["drives"].dump();
  const std::string log = s.daemon->log();
  EXPECT_NE(log.find("drives operational (disabled)"), std::string::npos) << log;
  EXPECT_NE(log.find("canopen: vcan0"), std::string::npos) << log;
}

TEST_F(DaemonOnVcan, EnableThroughStewartctl) {
  s().tx_at_record_start = tx_counters(s().status());
  ASSERT_EQ(s().request({{"cmd", "record"}, {"action", "start"}, {"path", s().recording}})["ok"], true);
  int rc = -1;
  const json r = s().ctl({"enable"}, rc);
  ASSERT_EQ(rc, 0) << r.dump() << "\n" << s().daemon->log();
  EXPECT_EQ(r["ok"], true);
  const json st = s().status();
  EXPECT_EQ(st["power"], "enabled") << st.dump();
  EXPECT_TRUE(all_drives(st, "enabled")) << st["drives"].dump();
}

TEST_F(DaemonOnVcan, MoveReachesTheTargetAndTheDrivesFollow) {
  const json before = s().status();
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[0] += 0.03;   // x + 3 cm
  target[2] += 0.02;   // z + 2 cm
  target[3] += 0.02;   // roll + 0.02 rad
  const json r = s().request({{"cmd", "move"}, {"pose", target}, {"duration", 1.0}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  const auto id = r["target_id"].get<std::uint64_t>();
  const json st = s().wait_status(
      [&](const json& t) { return t["target"]["reached"].get<bool>() || t["fault"]["latched"].get<bool>(); },
      seconds(60));
  ASSERT_TRUE(st["target"]["reached"].get<bool>()) << st.dump() << "\n" << s().daemon->log();
  EXPECT_EQ(st["target"]["id"].get<std::uint64_t>(), id);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), target[i], 1e-4) << "axis " << i;
  // The drives (in the other process, over vcan0) followed: actual within 1 mm of the command at rest.
  const json settled = s().wait_status(
      [](const json& t) {
        for (std::size_t i = 0; i < kLegs; ++i) {
          if (std::abs(t["legs"]["commanded"][i].get<double>() - t["legs"]["actual"][i].get<double>()) > 1e-3)
            return false;
        }
        return true;
      },
      seconds(10));
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_NEAR(settled["legs"]["actual"][i].get<double>(), settled["legs"]["commanded"][i].get<double>(), 1e-3)
        << "leg " << i;
    EXPECT_GT(std::abs(settled["legs"]["actual"][i].get<double>() - before["legs"]["actual"][i].get<double>()), 1e-3)
        << "leg " << i << " did not move";
  }
  EXPECT_FALSE(settled["fault"]["latched"].get<bool>()) << settled.dump();
}

TEST_F(DaemonOnVcan, StreamIsFollowedThenStopBringsThePlatformToRest) {
  const json before = s().status();
  const std::vector<double> start = before["pose"].get<std::vector<double>>();
  // 1.2 s of samples at 50 Hz: a 1 cm circle in y-z, starting at the current pose.
  constexpr int kSamples = 60;
  std::size_t answered_ok = 0;
  const auto t0 = Clock::now();
  for (int k = 0; k < kSamples; ++k) {
    std::this_thread::sleep_until(t0 + milliseconds(20 * k));
    const double t = 0.02 * k, phase = 2 * M_PI * t / 1.2;
    std::vector<double> pose = start;
    pose[1] += 0.01 * std::sin(phase);
    pose[2] += 0.01 * (1 - std::cos(phase));
    const json r = s().request({{"cmd", "stream"}, {"t", t}, {"pose", pose}}, milliseconds(10000));
    if (r["ok"] == true) ++answered_ok;
  }
  EXPECT_EQ(answered_ok, static_cast<std::size_t>(kSamples));
  // The loop takes the queued samples at its own pace (slower than real time under emulation).
  const json during = s().wait_status(
      [&](const json& t) { return t["stream"]["samples"].get<int>() >= kSamples * 9 / 10; }, seconds(10));
  EXPECT_GE(during["stream"]["samples"].get<int>(), kSamples * 9 / 10) << during["stream"].dump();
  EXPECT_EQ(s().request({{"cmd", "stop"}})["ok"], true);
  // At rest: the commanded legs stop changing.
  const json rest = s().wait_status(
      [](const json& t) {
        for (const auto& v : t["legs"]["velocity"]) {
          if (std::abs(v.get<double>()) > 1e-6) return false;
        }
        return true;
      },
      seconds(30));
  for (const auto& v : rest["legs"]["velocity"]) EXPECT_NEAR(v.get<double>(), 0.0, 1e-6) << rest.dump();
  EXPECT_EQ(rest["power"], "enabled");
  EXPECT_FALSE(rest["fault"]["latched"].get<bool>()) << rest.dump();
}

TEST_F(DaemonOnVcan, FaultInOneDriveStopsAllLegsAndLatches) {
  const json before = s().status();
  ASSERT_EQ(before["power"], "enabled");
  s().drives->write_line("fault 2 2310");  // drive of leg 2 (node 3): overcurrent, EMCY 0x2310
  const json st = s().wait_status([](const json& t) { return t["fault"]["latched"].get<bool>(); }, seconds(20));
  ASSERT_TRUE(st["fault"]["latched"].get<bool>()) << st.dump();
  EXPECT_EQ(st["fault"]["reason"], "drive_fault");
  EXPECT_EQ(st["fault"]["drive"], 2);
  EXPECT_EQ(st["fault"]["error_code"], 0x2310);
  // Coordinated stop: no drive stays enabled, and the legs stand still.
  const json stopped = s().wait_status(none_enabled, seconds(20));
  for (const auto& d : stopped["drives"]) EXPECT_NE(d["state"], "enabled") << stopped["drives"].dump();
  EXPECT_EQ(stopped["power"], "quick_stop");
  std::this_thread::sleep_for(milliseconds(500));
  const json later = s().status();
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_NEAR(later["legs"]["actual"][i].get<double>(), stopped["legs"]["actual"][i].get<double>(), 1e-4)
        << "leg " << i << " still moves";
  }
  EXPECT_TRUE(later["fault"]["latched"].get<bool>());
  // Motion is refused while latched.
  const json refused = s().request({{"cmd", "move"}, {"pose", later["pose"]}});
  EXPECT_EQ(refused["ok"], false);
  EXPECT_EQ(refused["error"]["code"], "fault_latched") << refused.dump();
  // The drive side agrees: drivesim's own status shows no drive in "operation enabled".
  s().drives->write_line("status");
  std::this_thread::sleep_for(milliseconds(500));
  const std::string drive_status = s().drives->output();
  EXPECT_EQ(drive_status.find("operation enabled"), std::string::npos) << drive_status;
}

TEST_F(DaemonOnVcan, ResetClearsTheFaultAndTheDrivesEnableAgain) {
  const json reset = s().request({{"cmd", "reset"}});
  EXPECT_EQ(reset["ok"], true) << reset.dump() << "\n" << s().daemon->log();
  const json st = s().status();
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st.dump();
  const json enable = s().request({{"cmd", "enable"}});
  EXPECT_EQ(enable["ok"], true) << enable.dump();
  EXPECT_TRUE(all_drives(s().status(), "enabled"));
}

TEST_F(DaemonOnVcan, DisableMidMoveBrakesOnThePathThenEnableAgain) {
  const json before = s().status();
  ASSERT_EQ(before["power"], "enabled");
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[0] -= 0.03;  // back by 3 cm in x, down 2 cm
  target[2] -= 0.02;
  const json move = s().request({{"cmd", "move"}, {"pose", target}, {"duration", 1.5}});
  ASSERT_EQ(move["ok"], true) << move.dump();
  s().wait_status(
      [](const json& t) {
        for (const auto& v : t["legs"]["velocity"]) {
          if (std::abs(v.get<double>()) > 0.005) return true;
        }
        return false;
      },
      seconds(10));
  // The disable answers once the platform braked to rest on its path and the drives are off.
  const json disable = s().request({{"cmd", "disable"}});
  EXPECT_EQ(disable["ok"], true) << disable.dump() << "\n" << s().daemon->log();
  const json off = s().wait_status(none_enabled, seconds(20));
  EXPECT_EQ(off["power"], "disabled") << off.dump();
  EXPECT_FALSE(off["fault"]["latched"].get<bool>()) << off.dump();
  std::this_thread::sleep_for(milliseconds(200));
  const json enable = s().request({{"cmd", "enable"}});
  EXPECT_EQ(enable["ok"], true) << enable.dump();
  const json rest = s().status();
  EXPECT_TRUE(all_drives(rest, "enabled")) << rest["drives"].dump();
  // The recording (from before the first enable) ends here: enabled, quick stop, disabled, enabling,
  // disabling on the path, enabled again.
  const json stopped = s().request({{"cmd", "record"}, {"action", "stop"}});
  EXPECT_EQ(stopped["ok"], true);
  s().tx_at_record_stop = tx_counters(s().status());
  EXPECT_GT(stopped["rows"].get<std::uint64_t>(), 500u) << stopped.dump();
  EXPECT_EQ(rest["recorder"]["dropped_rows"].get<std::uint64_t>(), 0u);
}

TEST_F(DaemonOnVcan, SigtermStopsTheDaemonCleanly) {
  const auto status = s().daemon->stop(SIGTERM, seconds(60));
  ASSERT_TRUE(status.has_value()) << "stewartd did not exit\n" << s().daemon->log();
  EXPECT_EQ(*status, 0) << s().daemon->log();
  EXPECT_NE(s().daemon->log().find("stopped cleanly"), std::string::npos) << s().daemon->log();
  EXPECT_TRUE(s().capture->stop(SIGINT, seconds(10)).has_value()) << s().capture->output();
  EXPECT_TRUE(s().drives->stop(SIGTERM, seconds(10)).has_value());
}

TEST_F(DaemonOnVcan, CaptureYieldsTheRecordedLegCommandSequence) {
  glob_t g{};
  ASSERT_EQ(::glob((s().dir + "/candump-*.log").c_str(), 0, nullptr, &g), 0) << "no candump -l file in " << s().dir;
  const std::string candump_path = g.gl_pathv[0];
  ::globfree(&g);
  // The frames without candump's DROPCOUNT lines (what canplayer and the reader take): a capture that
  // lost frames in its own socket says so here, not as a mismatch with the recording further down.
  const std::string capture_path = s().dir + "/capture.log";
  std::size_t dropcount_lines = 0;
  {
    std::ifstream in(candump_path);
    std::ofstream out(capture_path);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("DROPCOUNT", 0) == 0) {
        if (dropcount_lines++ == 0) std::cout << candump_path << ": " << line << "\n";
      } else {
        out << line << "\n";
      }
    }
  }
  EXPECT_EQ(dropcount_lines, 0u) << "candump lost frames in its socket (" << candump_path << ")";
  const auto capture = can::read_candump_log(capture_path);
  const auto decoded = decode_cycles(capture);
  // What the daemon counted as refused by the bus while it recorded (status before the record start and
  // after its stop): every refused RPDO may cost the capture one complete cycle, a refused SYNC two (the
  // RPDOs of two cycles before one SYNC).
  std::size_t refused = 2 * (s().tx_at_record_stop.sync - s().tx_at_record_start.sync);
  for (std::size_t i = 0; i < kLegs; ++i) refused += s().tx_at_record_stop.rpdo[i] - s().tx_at_record_start.rpdo[i];
  EXPECT_LE(decoded.incomplete, refused) << "cycles with a lost RPDO in " << capture_path
                                         << " (the daemon counted " << refused << " refused sends)";
  const RecordedCounts rec = recorded_counts(s().recording, load_canopen());
  EXPECT_GT(rec.enabled, 500u) << "rows recorded while enabled";
  EXPECT_GT(rec.quick_stop, 0u) << "rows recorded in the quick stop";
  EXPECT_GT(rec.disabling, 0u) << "rows recorded while braking on the path to disable";
  EXPECT_TRUE(rec.moved) << "the recording never moved";
  std::cout << rec.rows.size() << " recorded rows: " << rec.enabled << " enabled, " << rec.disabling
            << " disabling, " << rec.quick_stop << " quick stop; in " << rec.off_command
            << " a sent target is more than a count from the commanded length\n";
  std::size_t offset = 0;
  const std::string why = align(decoded.cycles, rec.rows, offset, refused);
  // Frames delivered out of the order they were sent in. candump's timestamps are the kernel's, taken
  // when each frame was queued for delivery, so in each sender's send order; a frame with a timestamp
  // below an earlier one's overtook it. Between two processes that is harmless (they run on two CPUs);
  // among the daemon's own cycle frames (SYNC, RPDOs, its heartbeat: all sent by the loop thread) it
  // would hand the drives a SYNC before the RPDOs it should apply, which no CAN bus does.
  const auto us = [](const can::CandumpRecord& r) { return r.seconds * 1000000 + r.microseconds; };
  const std::uint32_t master_heartbeat = 0x700u + load_canopen().master_node_id;
  const auto from_loop = [&](const can::CanFrame& f) {
    const auto cob = canopen::classify_cob_id(f.id);
    return cob.kind == canopen::CobKind::kSync || cob.kind == canopen::CobKind::kRpdo1 || f.id == master_heartbeat;
  };
  std::size_t backwards = 0, loop_backwards = 0;
  std::string first_loop_backwards;
  std::int64_t loop_last = 0;
  std::size_t loop_last_index = 0;
  for (std::size_t i = 0; i < capture.size(); ++i) {
    if (i > 0 && us(capture[i]) < us(capture[i - 1])) ++backwards;
    if (!from_loop(capture[i].frame)) continue;
    if (us(capture[i]) < loop_last && loop_backwards++ == 0) {
      first_loop_backwards = "frame " + std::to_string(i) + " " + can::format_candump_line(capture[i]) +
                             " after frame " + std::to_string(loop_last_index) + " " +
                             can::format_candump_line(capture[loop_last_index]);
    }
    if (us(capture[i]) >= loop_last) {
      loop_last = us(capture[i]);
      loop_last_index = i;
    }
  }
  std::cout << backwards << " captured frames with a timestamp below the one before; " << loop_backwards
            << " of the daemon's cycle frames delivered after a later one\n";
  EXPECT_EQ(loop_backwards, 0u) << "the daemon's cycle frames reached the bus out of their send order; first: "
                                << first_loop_backwards;
  const KernelDrops drops = kernel_drops();
  std::cout << "daemon TX while recording: before " << s().tx_at_record_start.text() << "; after "
            << s().tx_at_record_stop.text() << "\nkernel: at the session start " << s().drops_at_start.text()
            << "; now " << drops.text() << "\n";
  // Frames the kernel dropped before any socket saw them (input backlog full) are lost to the drives and
  // the capture alike: the session did not run on a lossless bus.
  EXPECT_EQ(drops.backlog_dropped, s().drops_at_start.backlog_dropped) << "the kernel's input backlog overflowed";
  EXPECT_EQ(drops.vcan_rx_dropped + drops.vcan_tx_dropped,
            s().drops_at_start.vcan_rx_dropped + s().drops_at_start.vcan_tx_dropped);
  EXPECT_EQ(why, "") << capture_path << " vs " << s().recording;
  // The comparison can fail: one leg target off by one count in the middle of the recording.
  auto altered = rec.rows;
  altered[altered.size() / 2][3] += 1;
  std::size_t unused = 0;
  EXPECT_NE(align(decoded.cycles, altered, unused, refused), "") << "an altered recording still matched the capture";
  // A moving cycle missing from the capture fails, unless the daemon counted a refused send for it.
  if (!why.empty()) return;
  std::size_t moving_row = rec.rows.size() / 2;
  const auto steps = [&](std::size_t k) {  // some leg moves by more than the one-count tolerance
    for (std::size_t i = 0; i < kLegs; ++i) {
      if (std::abs(rec.rows[k][i] - rec.rows[k + 1][i]) > 2) return true;
    }
    return false;
  };
  while (moving_row + 1 < rec.rows.size() && !steps(moving_row)) ++moving_row;
  ASSERT_LT(moving_row + 1, rec.rows.size()) << "no moving row in the second half of the recording";
  auto lost = decoded.cycles;
  lost.erase(lost.begin() + static_cast<std::ptrdiff_t>(offset + moving_row));
  EXPECT_NE(align(lost, rec.rows, unused, refused), "") << "a lost cycle still matched the capture";
  EXPECT_EQ(align(lost, rec.rows, unused, refused + 1), "") << "a counted refused cycle did not match";
  std::cout << capture.size() << " frames captured, " << decoded.cycles.size() << " cycles; the " << rec.rows.size()
            << " recorded rows match cycles " << offset << ".." << offset + rec.rows.size() - 1 << "\n";

  // Replay the capture with canplayer (gaps over 1 s skipped) into a second candump; read it back.
  const std::string replay_dir = s().dir + "/replay";
  ASSERT_EQ(::mkdir(replay_dir.c_str(), 0755), 0);
  Child listener({"candump", "-l", "-r", "8388608", "vcan0"}, replay_dir + "/candump.out", false, replay_dir);
  std::this_thread::sleep_for(milliseconds(300));
  Child player({"canplayer", "-s", "1", "-I", capture_path}, s().dir + "/canplayer.out");
  const auto played = player.wait_exit(seconds(120));
  ASSERT_TRUE(played.has_value()) << "canplayer did not finish";
  EXPECT_EQ(*played, 0) << player.output();
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_TRUE(listener.stop(SIGINT, seconds(10)).has_value()) << listener.output();
  ASSERT_EQ(::glob((replay_dir + "/candump-*.log").c_str(), 0, nullptr, &g), 0) << "no replay capture";
  const auto replayed = can::read_candump_log(g.gl_pathv[0]);
  ::globfree(&g);
  ASSERT_EQ(replayed.size(), capture.size()) << "frames lost in the replay";
  for (std::size_t i = 0; i < capture.size(); ++i) {
    ASSERT_EQ(replayed[i].frame, capture[i].frame) << "frame " << i << ": " << can::format_candump_line(replayed[i])
                                                   << " vs " << can::format_candump_line(capture[i]);
  }
  const auto decoded_replay = decode_cycles(replayed);
  std::size_t replay_offset = 0;
  EXPECT_EQ(align(decoded_replay.cycles, rec.rows, replay_offset, refused), "");
  EXPECT_EQ(replay_offset, offset);
}

// ---------------------------------------------------------------- second session: probe, power loss, kill -9
// A fresh drivesim: `--check-config --probe-bus` against it, then a daemon that sees one drive lose its
// power and come back (reported as a reboot; `reset` configures it again), and finally a `kill -9` of the
// daemon in the middle of a move, judged from the drive side (drivesim's `stops`).

namespace {

Session* g_recovery = nullptr;

/// Sends a drivesim command and returns the `expected` "leg=" lines of its answer (six, or one for a
/// drivesim serving one leg).
std::vector<std::string> drivesim_lines(Child& drives, const std::string& command, std::size_t expected = kLegs) {
  const std::size_t before = drives.output().size();
  drives.write_line(command);
  std::vector<std::string> lines;
  const auto deadline = Clock::now() + seconds(10);
  while (Clock::now() < deadline) {
    lines.clear();
    std::istringstream in(drives.output().substr(before));
    for (std::string l; std::getline(in, l);) {
      if (l.rfind("leg=", 0) == 0) lines.push_back(l);
    }
    if (lines.size() >= expected) break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  if (lines.size() != expected) {
    throw std::runtime_error("drivesim '" + command + "': " + std::to_string(lines.size()) + " leg lines, expected " +
                             std::to_string(expected) + ":\n" + drives.output().substr(before));
  }
  return lines;
}

/// drivesim's `stops`, polled until every drive rests after the loss (or the consumer time-out plus 30 s).
std::vector<std::string> stops_at_rest(Child& drives, milliseconds consumer_timeout) {
  const auto deadline = Clock::now() + consumer_timeout + seconds(30);
  for (;;) {
    std::vector<std::string> stops = drivesim_lines(drives, "stops");
    bool all = true;
    for (const auto& l : stops) all = all && sim::drivesim_field(l, "rest") == "1";
    if (all || Clock::now() > deadline) return stops;
    std::this_thread::sleep_for(milliseconds(200));
  }
}

double number(const std::string& line, const std::string& key) {
  const std::string v = sim::drivesim_field(line, key);
  if (v.empty()) throw std::runtime_error("no " + key + "= in: " + line);
  return std::stod(v);
}

/// Everything after node=: the configured values, identical on every leg of this rig.
std::string objects_of(const std::string& objects_line) { return objects_line.substr(objects_line.find(" 0x1017")); }

/// A copy of the vcan config, `dir`/`name`, with each `from` replaced by its `to` (the rig path made
/// absolute).
std::string config_variant(const std::string& dir, const std::string& name,
                           const std::vector<std::pair<std::string, std::string>>& replacements) {
  const std::string relative_rig = "rig: paper-rig.yaml";
  std::string text = read_file(kConfig);
  const auto rig = text.find(relative_rig);
  if (rig == std::string::npos) throw std::runtime_error(kConfig + ": no '" + relative_rig + "'");
  text.replace(rig, relative_rig.size(),
               "rig: " + std::filesystem::path(kConfig).parent_path().string() + "/paper-rig.yaml");
  for (const auto& [from, to] : replacements) {
    const auto at = text.find(from);
    if (at == std::string::npos) throw std::runtime_error(kConfig + ": no '" + from + "'");
    text.replace(at, from.size(), to);
  }
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string config_variant(const std::string& dir, const std::string& name, const std::string& from,
                           const std::string& to) {
  return config_variant(dir, name, {{from, to}});
}

class DaemonOnVcanRecovery : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = require_vcan0();
    if (!why.empty()) GTEST_SKIP() << why;
    if (g_recovery == nullptr || !g_recovery->daemon) GTEST_SKIP() << "no second rig session (an earlier step failed)";
  }
  Session& s() { return *g_recovery; }
};

}  // namespace

TEST(DaemonOnVcanProbe, ProbeBusListsTheSixDrivesWithTheirIdentity) {
  const std::string why = require_vcan0();
  if (!why.empty()) GTEST_SKIP() << why;
  g_recovery = start_session("stewart-vcan-recovery").release();
  auto& s = *g_recovery;
  std::this_thread::sleep_for(milliseconds(300));
  ASSERT_TRUE(s.drives->running()) << s.drives->output();

  std::string out;
  int rc = test::run_stewartd({"--config", kConfig, "--check-config", "--probe-bus"}, out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("bus probe of vcan0 (canopen backend)"), std::string::npos) << out;
  EXPECT_NE(out.find("bus probe OK: every configured drive answered and matches the config"), std::string::npos) << out;
  for (int leg = 0; leg < 6; ++leg) {
    // "<leg> <node> 0x00020192   0x00535457 0x00000402 ...": device type and identity of each node.
    const std::string row = std::to_string(leg) + std::string(3, ' ') + std::to_string(leg + 1) + std::string(5, ' ') +
                            "0x00020192   0x00535457 0x00000402";
    EXPECT_NE(out.find(row), std::string::npos) << "no row '" << row << "' in\n" << out;
  }
  std::cout << out;

  // A config that expects another product: every node is named with both values, exit 3.
  const std::string variant = config_variant(s.dir, "other-product.yaml", "product_code: 0x00000402", "product_code: 0x00000403");
  rc = test::run_stewartd({"--config", variant, "--check-config", "--probe-bus"}, out);
  EXPECT_EQ(rc, 3) << out;
  EXPECT_NE(out.find("bus probe FAILED"), std::string::npos) << out;
  for (int leg = 0; leg < 6; ++leg) {
    const std::string problem = "leg " + std::to_string(leg) + " (node " + std::to_string(leg + 1) +
                                "): 0x1018:02 (product code) is 0x00000402, the config expects 0x00000403";
    EXPECT_NE(out.find(problem), std::string::npos) << "no '" << problem << "' in\n" << out;
  }

  // Another vendor, and the serial numbers of legs 0 and 1 swapped (their drives' node ids exchanged on
  // the rig): the vendor named on every leg, both serials on legs 0 and 1, exit 3.
  const std::string swapped = config_variant(
      s.dir, "other-vendor-swapped-serials.yaml",
      {{"vendor_id: 0x00535457", "vendor_id: 0x00535458"},
       {"- {node_id: 1}", "- {node_id: 1, serial: 0x00001001}"},
       {"- {node_id: 2}", "- {node_id: 2, serial: 0x00001000}"}});
  rc = test::run_stewartd({"--config", swapped, "--check-config", "--probe-bus"}, out);
  EXPECT_EQ(rc, 3) << out;
  for (int leg = 0; leg < 6; ++leg) {
    const std::string problem = "leg " + std::to_string(leg) + " (node " + std::to_string(leg + 1) +
                                "): 0x1018:01 (vendor id) is 0x00535457, the config expects 0x00535458";
    EXPECT_NE(out.find(problem), std::string::npos) << "no '" << problem << "' in\n" << out;
  }
  for (const auto& [leg, seen, expected] : {std::tuple{0, "0x00001000", "0x00001001"}, std::tuple{1, "0x00001001", "0x00001000"}}) {
    const std::string problem = "leg " + std::to_string(leg) + " (node " + std::to_string(leg + 1) +
                                "): 0x1018:04 (serial number) is " + seen + ", the config expects " + expected;
    EXPECT_NE(out.find(problem), std::string::npos) << "no '" << problem << "' in\n" << out;
  }
  EXPECT_EQ(out.find("0x1018:04 (serial number) is 0x00001002"), std::string::npos) << "leg 2 has no serial set\n" << out;

  s.daemon = std::make_unique<test::DaemonProcess>(kConfig);
  s.client = std::make_unique<daemon::Client>(s.daemon->socket());
  const json st = s.wait_status([](const json& t) { return all_drives(t, "disabled"); }, seconds(20));
  EXPECT_TRUE(all_drives(st, "disabled")) << st.dump();
}

TEST_F(DaemonOnVcanRecovery, APowerCycledDriveIsReportedAsRebootedAndResetConfiguresItAgain) {
  ASSERT_EQ(s().request({{"cmd", "enable"}})["ok"], true) << s().daemon->log();
  ASSERT_TRUE(all_drives(s().status(), "enabled"));
  const auto configured = drivesim_lines(*s().drives, "objects");
  for (const auto& l : configured) EXPECT_EQ(objects_of(l), objects_of(configured[0])) << l;

  // Leg 3's drive loses its power (an E-stop contactor) for 0.1 s, well inside the TPDO and heartbeat
  // time-outs (500 cycles, 2 s), so the boot-up message is the first the daemon hears of it.
  s().drives->write_line("power 3 off");
  std::this_thread::sleep_for(milliseconds(100));
  s().drives->write_line("power 3 on");
  json st = s().wait_status([](const json& t) { return t["fault"]["latched"].get<bool>(); }, seconds(20));
  ASSERT_TRUE(st["fault"]["latched"].get<bool>()) << st.dump();
  EXPECT_EQ(st["fault"]["reason"], "drive_rebooted") << st["fault"].dump();
  EXPECT_EQ(st["fault"]["drive"], 3) << st["fault"].dump();
  EXPECT_EQ(st["fault"]["stop"], "quick_stop");
  st = s().wait_status(none_enabled, seconds(20));
  for (const auto& d : st["drives"]) EXPECT_NE(d["state"], "enabled") << st["drives"].dump();
  // The rebooted drive has its factory values (nothing the master wrote); the others keep theirs.
  auto objects = drivesim_lines(*s().drives, "objects");
  EXPECT_NE(objects_of(objects[3]), objects_of(configured[3])) << objects[3];
  EXPECT_EQ(sim::drivesim_field(objects[3], "0x1016:1"), "0x00000000") << objects[3];
  EXPECT_EQ(objects_of(objects[0]), objects_of(configured[0]));

  // `reset` configures it again with the whole verified list, without a daemon restart.
  const json reset = s().request({{"cmd", "reset"}}, milliseconds(60000));
  ASSERT_EQ(reset["ok"], true) << reset.dump() << "\n" << s().daemon->log();
  st = s().status();
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st.dump();
  EXPECT_FALSE(st["bus"]["reconfiguring"].get<bool>());
  const std::string log = s().daemon->log();
  EXPECT_NE(log.find("node 4 rebooted: configuring it again"), std::string::npos) << log;
  EXPECT_NE(log.find("rebooted drives configured and operational again"), std::string::npos) << log;
  objects = drivesim_lines(*s().drives, "objects");
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_EQ(objects_of(objects[i]), objects_of(configured[i])) << objects[i];

  // enable and a move work again, leg 3 included.
  ASSERT_EQ(s().request({{"cmd", "enable"}})["ok"], true) << s().daemon->log();
  EXPECT_TRUE(all_drives(s().status(), "enabled"));
  const json before = s().status();
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[2] += 0.02;
  ASSERT_EQ(s().request({{"cmd", "move"}, {"pose", target}, {"duration", 1.0}})["ok"], true);
  st = s().wait_status(
      [](const json& t) { return t["target"]["reached"].get<bool>() || t["fault"]["latched"].get<bool>(); },
      seconds(60));
  EXPECT_TRUE(st["target"]["reached"].get<bool>()) << st.dump();
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st["fault"].dump();
  EXPECT_GT(std::abs(st["legs"]["actual"][3].get<double>() - before["legs"]["actual"][3].get<double>()), 1e-3);
}

TEST_F(DaemonOnVcanRecovery, KillDashNineMidMoveEveryDriveDetectsTheLossAndStops) {
  const canopen::CanopenConfig config = load_canopen();
  const double consumer_ms = config.drive_consumer_timeout_ms;
  const auto configured = drivesim_lines(*s().drives, "objects");
  // 0x6085 [counts/s^2] as the master wrote it, in m/s^2 (the same on every leg).
  const double ramp = number(configured[0], "0x6085") / config.drives[0].units.counts_per_metre();
  ASSERT_GT(ramp, 0.0);

  // Enabled (a no-op after the case before; this case can also run alone), then a 2 s move; the daemon
  // dies once a leg is commanded faster than 4 cm/s.
  ASSERT_EQ(s().request({{"cmd", "enable"}})["ok"], true) << s().daemon->log();
  const json before = s().status();
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[0] -= 0.08;
  target[2] -= 0.05;
  target[5] += 0.08;
  const json move = s().request({{"cmd", "move"}, {"pose", target}, {"duration", 2.0}});
  ASSERT_EQ(move["ok"], true) << move.dump();
  const json moving = s().wait_status(
      [](const json& t) {
        double fastest = 0;
        for (const auto& v : t["legs"]["velocity"]) fastest = std::max(fastest, std::abs(v.get<double>()));
        return fastest > 0.04;
      },
      seconds(30));
  const auto killed = s().daemon->stop(SIGKILL, seconds(10));
  ASSERT_TRUE(killed.has_value());
  EXPECT_EQ(*killed, 128 + SIGKILL);

  // Drive side: wait until every drive has detected the loss and come to rest.
  const std::vector<std::string> stops = stops_at_rest(*s().drives, milliseconds(static_cast<int>(consumer_ms)));
  // Tolerance on the detection: drivesim's loop wakes at least every 0.5 ms; under emulation its thread
  // can stall for tens of milliseconds.
  constexpr double kDetectionTolerance = 250.0;  // [ms]
  double det_lo = 1e9, det_hi = 0, stop_lo = 1e9, stop_hi = 0, dist_lo = 1e9, dist_hi = 0;
  double ramp_lo = 1e9, ramp_hi = 0, v_lo = 1e9, v_hi = 0, fastest_at_heartbeat = 0;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const std::string& l = stops[i];
    std::cout << l << "\n";
    ASSERT_EQ(sim::drivesim_field(l, "lost"), "1") << "leg " << i << " never detected the loss: " << l;
    EXPECT_EQ(sim::drivesim_field(l, "abort_connection"), "1") << l;  // the config's `fault`, as written
    EXPECT_EQ(number(l, "consumer_ms"), consumer_ms) << l;
    const double detection = number(l, "detection_ms");
    EXPECT_GE(detection, consumer_ms) << l;  // printed to 0.1 ms: 2000.04 reads 2000.0
    EXPECT_LE(detection, consumer_ms + kDetectionTolerance) << l;
    ASSERT_EQ(sim::drivesim_field(l, "rest"), "1") << "leg " << i << " never came to rest: " << l;
    EXPECT_EQ(sim::drivesim_field(l, "state"), "fault") << l;  // 0x6007 fault -> 0x605E reaction -> fault
    // On the quick-stop ramp from the velocity at detection: v / a after it, v^2 / 2a far (the drive
    // steps in 2 ms periods: one period of slack, and 0.1 mm).
    const double v = std::abs(number(l, "v_detection"));
    const double stop_after = number(l, "stop_after_detection_ms");
    EXPECT_LE(stop_after, 1e3 * v / ramp + 4.0) << l;
    EXPECT_LE(number(l, "distance_after_detection_mm"), 1e3 * v * v / (2 * ramp) + 0.1) << l;
    det_lo = std::min(det_lo, detection);
    det_hi = std::max(det_hi, detection);
    stop_lo = std::min(stop_lo, number(l, "stop_ms"));
    stop_hi = std::max(stop_hi, number(l, "stop_ms"));
    dist_lo = std::min(dist_lo, number(l, "distance_mm"));
    dist_hi = std::max(dist_hi, number(l, "distance_mm"));
    ramp_lo = std::min(ramp_lo, stop_after);
    ramp_hi = std::max(ramp_hi, stop_after);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
    fastest_at_heartbeat = std::max(fastest_at_heartbeat, std::abs(number(l, "v_heartbeat")));
  }
  // Mid-move, seen from the drives: some leg was moving when the master's last heartbeat arrived.
  EXPECT_GT(fastest_at_heartbeat, 0.005) << "the daemon was not killed mid-move (status then: "
                                         << moving["legs"]["velocity"].dump() << ")";
  // The six drives run in one drivesim process and hear the same heartbeat frame: their detections are
  // simultaneous to a drivesim loop step. The same ramp: stop times after detection differ only by the
  // velocities at detection, (v_max - v_min) / a, plus one drive period each.
  EXPECT_LE(det_hi - det_lo, 1.0);
  EXPECT_LE(ramp_hi - ramp_lo, 1e3 * (v_hi - v_lo) / ramp + 4.0);
  std::printf("kill -9 mid-move (consumer time-out %.0f ms, 0x6085 %.2f m/s^2): detection %.1f-%.1f ms after the last "
              "heartbeat (spread %.1f ms); at rest %.1f-%.1f ms after the last heartbeat (spread %.1f ms), "
              "%.3f-%.3f mm (spread %.3f mm); after the detection %.1f-%.1f ms from %.5f-%.5f m/s\n",
              consumer_ms, ramp, det_lo, det_hi, det_hi - det_lo, stop_lo, stop_hi, stop_hi - stop_lo, dist_lo, dist_hi,
              dist_hi - dist_lo, ramp_lo, ramp_hi, v_lo, v_hi);
  // No drive left in operation enabled, by drivesim's own account.
  s().drives->write_line("status");
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(s().drives->output().find("operation enabled"), std::string::npos) << s().drives->output();
  EXPECT_TRUE(s().drives->stop(SIGTERM, seconds(10)).has_value());
}

namespace {
constexpr int kExtrapolatingConsumerMs = 500;  ///< 0x1016 time-out of the extrapolating variant [ms]
constexpr int kExtrapolatingMs = 2000;         ///< its 0x2003 set-point extrapolation [ms]

/// The vcan config with a 500 ms consumer time-out and drives that extrapolate missing set-points for 2 s.
std::string extrapolating_variant(const std::string& dir) {
  return config_variant(
      dir, "extrapolating.yaml",
      {{"drive_consumer_timeout_ms: 2000", "drive_consumer_timeout_ms: " + std::to_string(kExtrapolatingConsumerMs)},
       {"  identity: {", "  sdo:\n    - {index: 0x2003, sub: 0, type: u16, value: " + std::to_string(kExtrapolatingMs) +
                             "}   # simulated drive: set-point extrapolation [ms]\n  identity: {"}});
}

/// A fresh drivesim and daemon reading `variant` (one drivesim on the bus at a time; a daemon still running
/// is killed). The daemon is up (its socket answers) on return.
void restart_with(Session& s, const std::string& variant, const std::string& drivesim_output) {
  s.client.reset();
  s.daemon.reset();
  s.drives.reset();
  s.drives = std::make_unique<Child>(std::vector<std::string>{kDrivesim, "-c", variant, "-i", "vcan0", "-q"},
                                     s.dir + "/" + drivesim_output, true);
  std::this_thread::sleep_for(milliseconds(300));
  if (!s.drives->running()) throw std::runtime_error("drivesim did not start: " + s.drives->output());
  s.daemon = std::make_unique<test::DaemonProcess>(variant);
  s.client = std::make_unique<daemon::Client>(s.daemon->socket());
}
}  // namespace

// Drives that extrapolate missing set-points (the simulated drive's vendor object 0x2003, written through
// the config's `sdo:` list; see docs/canopen.md) and a 500 ms consumer time-out: after `kill -9` they go on
// at the last set-point speed, so each is still moving when it detects the loss and stops on the written
// 0x6085 ramp: v / a after the detection, v^2 / 2a far. (With the factory behaviour, holding the last
// target, the case above finds them at rest long before the 2 s time-out.)
TEST_F(DaemonOnVcanRecovery, KillDashNineWithExtrapolatingDrivesStopsOnTheQuickStopRamp) {
  constexpr int kConsumerMs = kExtrapolatingConsumerMs, kExtrapolationMs = kExtrapolatingMs;
  restart_with(s(), extrapolating_variant(s().dir), "drivesim-extrapolating.out");
  const json ready = s().wait_status([](const json& t) { return all_drives(t, "disabled"); }, seconds(20));
  ASSERT_TRUE(all_drives(ready, "disabled")) << ready.dump() << "\n" << s().daemon->log();
  ASSERT_EQ(s().request({{"cmd", "enable"}})["ok"], true) << s().daemon->log();
  const auto configured = drivesim_lines(*s().drives, "objects");
  for (const auto& l : configured) {
    EXPECT_EQ(sim::drivesim_field(l, "0x2003"), std::to_string(kExtrapolationMs)) << l;
    // 0x1016:1 = master node 127 << 16 | the time-out in ms
    EXPECT_EQ(sim::drivesim_field(l, "0x1016:1"), fmt::format("0x{:08X}", (127u << 16) | kConsumerMs)) << l;
  }
  const canopen::CanopenConfig config = load_canopen();
  const double ramp = number(configured[0], "0x6085") / config.drives[0].units.counts_per_metre();  // [m/s^2]

  const json before = s().status();
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[0] -= 0.10;
  target[2] -= 0.06;
  target[5] += 0.10;
  ASSERT_EQ(s().request({{"cmd", "move"}, {"pose", target}, {"duration", 1.5}})["ok"], true);
  constexpr double kKillSpeed = 0.08;  // [m/s] the daemon dies once a leg is commanded this fast
  const json moving = s().wait_status(
      [](const json& t) {
        double fastest = 0;
        for (const auto& v : t["legs"]["velocity"]) fastest = std::max(fastest, std::abs(v.get<double>()));
        return fastest > kKillSpeed || t["fault"]["latched"].get<bool>();
      },
      seconds(30));
  ASSERT_FALSE(moving["fault"]["latched"].get<bool>()) << moving["fault"].dump();
  const auto killed = s().daemon->stop(SIGKILL, seconds(10));
  ASSERT_TRUE(killed.has_value());

  const std::vector<std::string> stops = stops_at_rest(*s().drives, milliseconds(kConsumerMs));
  // Drivesim's clock: the ramp runs in 2 ms periods, caught up in steps of up to three periods after a
  // stall of its thread; the detection fires within a loop step (tolerance as in the case above).
  constexpr double kPeriods = 8.0;               // [ms] on the stop time
  constexpr double kDetectionTolerance = 250.0;  // [ms]
  std::printf("kill -9 mid-move, drives extrapolating (0x2003 %d ms), consumer time-out %d ms, 0x6085 %.2f m/s^2\n"
              "leg | detection [ms after last heartbeat] | v at heartbeat | v at detection | stop after detection "
              "(v/a) [ms] | distance after detection (v^2/2a) [mm]\n",
              kExtrapolationMs, kConsumerMs, ramp);
  double det_lo = 1e9, det_hi = 0, stop_lo = 1e9, stop_hi = 0, dist_lo = 1e9, dist_hi = 0, fastest = 0;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const std::string& l = stops[i];
    ASSERT_EQ(sim::drivesim_field(l, "lost"), "1") << "leg " << i << ": " << l;
    ASSERT_EQ(sim::drivesim_field(l, "rest"), "1") << "leg " << i << ": " << l;
    EXPECT_EQ(number(l, "consumer_ms"), static_cast<double>(kConsumerMs)) << l;
    EXPECT_EQ(sim::drivesim_field(l, "state"), "fault") << l;
    const double detection = number(l, "detection_ms");
    EXPECT_GE(detection, kConsumerMs) << l;
    EXPECT_LE(detection, kConsumerMs + kDetectionTolerance) << l;
    // At the detection the leg moves at the speed of its last set-points (the servo, which lagged behind
    // them while the move accelerated, has caught up with the extrapolation).
    const double v = std::abs(number(l, "v_detection"));
    const double stop = number(l, "stop_after_detection_ms"), distance = number(l, "distance_after_detection_mm");
    EXPECT_NEAR(stop, 1e3 * v / ramp, kPeriods) << l;
    EXPECT_NEAR(distance, 1e3 * v * v / (2 * ramp), 1e3 * v * kPeriods * 1e-3 + 0.05) << l;
    std::printf("%zu | %.1f | %+.4f | %+.4f | %.1f (%.1f) | %.3f (%.3f)\n", i, detection, number(l, "v_heartbeat"),
                number(l, "v_detection"), stop, 1e3 * v / ramp, distance, 1e3 * v * v / (2 * ramp));
    det_lo = std::min(det_lo, detection);
    det_hi = std::max(det_hi, detection);
    stop_lo = std::min(stop_lo, stop);
    stop_hi = std::max(stop_hi, stop);
    dist_lo = std::min(dist_lo, distance);
    dist_hi = std::max(dist_hi, distance);
    fastest = std::max(fastest, v);
  }
  // Mid-move and still moving at the detection: the ramp had something to stop (the fastest leg at its
  // commanded speed of about the moment of the kill).
  EXPECT_GT(fastest, 0.5 * kKillSpeed) << "no leg was moving at the detection (commanded at the kill: "
                                       << moving["legs"]["velocity"].dump() << ")";
  std::printf("commanded leg velocities at the kill [m/s]: %s\n", moving["legs"]["velocity"].dump().c_str());
  std::printf("spread over the legs: detection %.1f ms, stop after detection %.1f ms, distance %.3f mm\n",
              det_hi - det_lo, stop_hi - stop_lo, dist_hi - dist_lo);
  EXPECT_LE(det_hi - det_lo, 1.0);  // one drivesim process: the six hear the same heartbeat frame
  s().drives->write_line("status");
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(s().drives->output().find("operation enabled"), std::string::npos) << s().drives->output();
}

namespace {
/// Six stewart-drivesim processes on vcan0 reading `config`, process i running leg i's drive only
/// (`--legs i`): every drive on its own thread, woken by its own socket and timers (the machine's one
/// monotonic clock). The daemon in `s` and its drivesim are stopped first; the daemon is started on
/// the six and up on return.
std::vector<std::unique_ptr<Child>> restart_with_one_drivesim_per_drive(Session& s, const std::string& config,
                                                                        const std::string& tag) {
  s.client.reset();
  s.daemon.reset();
  s.drives.reset();
  std::vector<std::unique_ptr<Child>> sims;
  for (std::size_t i = 0; i < kLegs; ++i) {
    sims.push_back(std::make_unique<Child>(
        std::vector<std::string>{kDrivesim, "-c", config, "-i", "vcan0", "-q", "--legs", std::to_string(i)},
        s.dir + "/drivesim-" + tag + "-leg" + std::to_string(i) + ".out", true));
  }
  std::this_thread::sleep_for(milliseconds(300));
  for (auto& sim : sims) {
    if (!sim->running()) throw std::runtime_error("drivesim did not start: " + sim->output());
  }
  s.daemon = std::make_unique<test::DaemonProcess>(config);
  s.client = std::make_unique<daemon::Client>(s.daemon->socket());
  return sims;
}

/// `command` to each of the six one-leg drivesims: their lines in leg order.
std::vector<std::string> lines_of_each(std::vector<std::unique_ptr<Child>>& sims, const std::string& command) {
  std::vector<std::string> lines;
  for (auto& sim : sims) lines.push_back(drivesim_lines(*sim, command, 1).front());
  return lines;
}

/// Smallest and largest of some figures.
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double spread() const { return hi - lo; }
};

/// A `kill -9` mid-move with six drivesim processes, one drive each.
struct PerDriveKill {
  std::string config;  ///< the config of daemon and drives
  std::string tag;     ///< output file names
  double dx, dz, dyaw;  ///< the move [m, m, rad]
  double duration;      ///< [s]
  double kill_speed;    ///< [m/s] the daemon dies once a commanded leg passes it
};

/// Enables, moves, kills the daemon mid-move and reads every drive's `stops` once all rest. Per leg and
/// over the six: the detection after the master's last heartbeat (each drive's own reception of it), the
/// detection instant on the machine's steady clock (which the six processes share), the stop and the
/// distance; each drive detects the loss inside its time-out plus the stall tolerance, ends in fault at
/// rest, and stops after the detection within the 0x6085 ramp.
void kill_mid_move_on_six_drivesims(Session& s, const PerDriveKill& k) {
  auto sims = restart_with_one_drivesim_per_drive(s, k.config, k.tag);
  const json ready = s.wait_status([](const json& t) { return all_drives(t, "disabled"); }, seconds(20));
  ASSERT_TRUE(all_drives(ready, "disabled")) << ready.dump() << "\n" << s.daemon->log();
  ASSERT_EQ(s.request({{"cmd", "enable"}})["ok"], true) << s.daemon->log();
  const canopen::CanopenConfig config =
      canopen::parse_canopen_config(ConfigNode::load_file(k.config).at("canopen"));
  const double consumer_ms = config.drive_consumer_timeout_ms;
  const auto configured = lines_of_each(sims, "objects");
  const double ramp = number(configured[0], "0x6085") / config.drives[0].units.counts_per_metre();  // [m/s^2]
  for (const auto& l : configured) EXPECT_EQ(objects_of(l), objects_of(configured[0])) << l;

  const json before = s.status();
  std::vector<double> target = before["pose"].get<std::vector<double>>();
  target[0] += k.dx;
  target[2] += k.dz;
  target[5] += k.dyaw;
  ASSERT_EQ(s.request({{"cmd", "move"}, {"pose", target}, {"duration", k.duration}})["ok"], true);
  const json moving = s.wait_status(
      [&](const json& t) {
        double fastest = 0;
        for (const auto& v : t["legs"]["velocity"]) fastest = std::max(fastest, std::abs(v.get<double>()));
        return fastest > k.kill_speed || t["fault"]["latched"].get<bool>();
      },
      seconds(30));
  ASSERT_FALSE(moving["fault"]["latched"].get<bool>()) << moving["fault"].dump();
  const auto killed = s.daemon->stop(SIGKILL, seconds(10));
  ASSERT_TRUE(killed.has_value());

  std::vector<std::string> stops;
  const auto deadline = Clock::now() + milliseconds(static_cast<int>(consumer_ms)) + seconds(30);
  for (;;) {
    stops = lines_of_each(sims, "stops");
    bool all = true;
    for (const auto& l : stops) all = all && sim::drivesim_field(l, "rest") == "1";
    if (all || Clock::now() > deadline) break;
    std::this_thread::sleep_for(milliseconds(200));
  }
  constexpr double kDetectionTolerance = 250.0;  // [ms] a drivesim thread stalls for tens of ms under emulation
  constexpr double kPeriods = 8.0;               // [ms] the ramp's 2 ms periods, caught up after a stall
  Range heard, detected;  // steady clock [s]
  for (const auto& l : stops) {
    ASSERT_EQ(sim::drivesim_field(l, "lost"), "1") << l;
    heard.add(number(l, "t_heartbeat_s"));
    detected.add(number(l, "t_detection_s"));
  }
  std::printf("kill -9 mid-move, one drivesim process per drive (%s): consumer time-out %.0f ms, 0x6085 %.2f m/s^2\n"
              "leg | last heartbeat heard [ms after the first drive heard it] | detection [ms after the first "
              "detection] | detection [ms after its last heartbeat] | v at heartbeat | v at detection | stop [ms] | "
              "distance [mm] | stop after detection [ms] (v/a) | distance after detection [mm] (v^2/2a) | state\n",
              k.tag.c_str(), consumer_ms, ramp);
  Range detections, stop_times, distances, after_detection, velocities;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const std::string& l = stops[i];
    std::cout << l << "\n";
    EXPECT_EQ(sim::drivesim_field(l, "leg"), std::to_string(i)) << l;
    EXPECT_EQ(sim::drivesim_field(l, "abort_connection"), "1") << l;
    const double detection = number(l, "detection_ms");
    EXPECT_GE(detection, consumer_ms) << l;  // printed to 0.1 ms
    EXPECT_LE(detection, consumer_ms + kDetectionTolerance) << l;
    ASSERT_EQ(sim::drivesim_field(l, "rest"), "1") << "leg " << i << " never came to rest: " << l;
    EXPECT_EQ(sim::drivesim_field(l, "state"), "fault") << l;
    const double v = std::abs(number(l, "v_detection"));
    const double after = number(l, "stop_after_detection_ms");
    EXPECT_LE(after, 1e3 * v / ramp + kPeriods) << l;
    EXPECT_LE(number(l, "distance_after_detection_mm"), 1e3 * v * v / (2 * ramp) + 1e3 * v * kPeriods * 1e-3 + 0.1)
        << l;
    std::printf("%zu | %.2f | %.2f | %.1f | %+.4f | %+.4f | %.1f | %.3f | %.1f (%.1f) | %.3f (%.3f) | %s\n", i,
                1e3 * (number(l, "t_heartbeat_s") - heard.lo), 1e3 * (number(l, "t_detection_s") - detected.lo),
                detection, number(l, "v_heartbeat"), number(l, "v_detection"), number(l, "stop_ms"),
                number(l, "distance_mm"), after, 1e3 * v / ramp, number(l, "distance_after_detection_mm"),
                1e3 * v * v / (2 * ramp), sim::drivesim_field(l, "state").c_str());
    detections.add(detection);
    stop_times.add(number(l, "stop_ms"));
    distances.add(number(l, "distance_mm"));
    after_detection.add(after);
    velocities.add(v);
  }
  std::printf("spread over the six: last heartbeat heard %.2f ms, detection instant %.2f ms, detection after the "
              "last heartbeat %.1f ms, stop %.1f ms, distance %.3f mm, stop after detection %.1f ms (velocities at "
              "detection %.4f-%.4f m/s)\n",
              1e3 * heard.spread(), 1e3 * detected.spread(), detections.spread(), stop_times.spread(),
              distances.spread(), after_detection.spread(), velocities.lo, velocities.hi);
  // Each drive on its own thread detects within its time-out plus the stall tolerance, so the six
  // detection instants lie within that tolerance plus the spread of their last heartbeats.
  EXPECT_LE(1e3 * detected.spread(), kDetectionTolerance + 1e3 * heard.spread());
  // The same ramp: stop times after the detection differ by the velocities, plus the periods.
  EXPECT_LE(after_detection.spread(), 1e3 * velocities.spread() / ramp + kPeriods);
  for (auto& sim : sims) {
    sim->write_line("status");
    std::this_thread::sleep_for(milliseconds(200));
    EXPECT_EQ(sim->output().find("operation enabled"), std::string::npos) << sim->output();
    EXPECT_TRUE(sim->stop(SIGTERM, seconds(10)).has_value());
  }
}
}  // namespace

// The case of KillDashNineMidMoveEveryDriveDetectsTheLossAndStops (2 s time-out, drives holding their last
// target) on six drivesim processes, one drive each.
TEST_F(DaemonOnVcanRecovery, KillDashNineOnSixDrivesimProcessesHoldingTheLastTarget) {
  kill_mid_move_on_six_drivesims(s(), {kConfig, "six-processes-hold", -0.08, -0.05, 0.08, 2.0, 0.04});
}

// The extrapolating case (500 ms time-out, 0x2003 = 2 s) on six drivesim processes, one drive each.
TEST_F(DaemonOnVcanRecovery, KillDashNineOnSixDrivesimProcessesExtrapolating) {
  kill_mid_move_on_six_drivesims(s(), {extrapolating_variant(s().dir), "six-processes-extrapolating", -0.10, -0.06, 0.10,
                                    1.5, 0.08});
}

namespace {
/// One homing run over vcan0 with incremental encoders: drivesim and the daemon read the same variant
/// (the legs standing at 1.7625 m, the count at power-on 1000), `home_drives` through the socket. The
/// reference states are polled while it runs: how many drives home at once, and in which order they end.
struct HomingCase {
  int method;
  const char* sequence;    ///< together | one_at_a_time
  const char* simulation;  ///< the switch, in the simulation section
  double home_position;    ///< [m] the switch edge: the legs end just past it
};

void home_over_vcan(Session& s, const HomingCase& c) {
  const std::string variant = config_variant(
      s.dir, "incremental-" + std::to_string(c.method) + ".yaml",
      "\nsimulation:                       # read by stewart-drivesim only",
      fmt::format("  position_reference:\n"
                  "    encoder: incremental\n"
                  "    homing: {{method: {}, switch_speed: 0.05, zero_speed: 0.01, acceleration: 0.2,\n"
                  "             home_position: {:.2f}, timeout_s: 40, sequence: {}}}\n"
                  "\nsimulation:\n"
                  "  {}\n"
                  "  power_on_counts: 1000",
                  c.method, c.home_position, c.sequence, c.simulation));
  restart_with(s, variant, "drivesim-incremental-" + std::to_string(c.method) + ".out");
  json st = s.wait_status([](const json& t) { return all_drives(t, "disabled"); }, seconds(20));
  EXPECT_FALSE(st["position_reference"]["referenced"].get<bool>()) << st.dump();
  for (const auto& d : st["drives"]) EXPECT_EQ(d["reference"], "not_homed");
  const json refused = s.request({{"cmd", "enable"}});
  EXPECT_EQ(refused["error"]["code"], "not_homed") << refused.dump();

  ASSERT_EQ(s.request({{"cmd", "home_drives"}})["ok"], true) << s.daemon->log();
  std::size_t most_homing = 0;
  std::vector<int> homed_order;
  const auto deadline = Clock::now() + seconds(90);
  bool started = false;
  for (; Clock::now() < deadline; std::this_thread::sleep_for(milliseconds(50))) {
    st = s.status();
    std::size_t homing = 0;
    for (int i = 0; i < static_cast<int>(kLegs); ++i) {
      const auto state = st["drives"][static_cast<std::size_t>(i)]["reference"];
      if (state == "homing") ++homing;
      if (state == "homed" && std::find(homed_order.begin(), homed_order.end(), i) == homed_order.end()) {
        homed_order.push_back(i);
      }
    }
    most_homing = std::max(most_homing, homing);
    started = started || st["position_reference"]["homing"].get<bool>();
    if (started && !st["position_reference"]["homing"].get<bool>()) break;
  }
  ASSERT_TRUE(st["position_reference"]["referenced"].get<bool>()) << st["drives"].dump() << "\n" << s.daemon->log();
  std::string order;
  for (const int i : homed_order) order += " " + std::to_string(i);
  std::printf("homing method %d %s: at most %zu drive(s) homing at once, homed in the order%s\n", c.method, c.sequence,
              most_homing, order.c_str());
  if (std::string(c.sequence) == "one_at_a_time") {
    EXPECT_EQ(most_homing, 1u);
    EXPECT_EQ(homed_order, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(st["drives"][i]["reference"], "homed");
    // Just past the switch edge (found at 0.01 m/s, stopped at 0.2 m/s^2): the true length, over the bus.
    EXPECT_NEAR(st["legs"]["actual"][i].get<double>(), c.home_position, 0.003) << "leg " << i;
  }
  ASSERT_EQ(s.request({{"cmd", "enable"}})["ok"], true) << s.daemon->log();
  EXPECT_TRUE(all_drives(s.status(), "enabled"));
  const auto status = s.daemon->stop(SIGTERM, seconds(60));
  ASSERT_TRUE(status.has_value()) << s.daemon->log();
  EXPECT_EQ(*status, 0) << s.daemon->log();
  EXPECT_TRUE(s.drives->stop(SIGTERM, seconds(10)).has_value());
}
}  // namespace

// Method 19 (the positive home switch's edge), all six together: the switch at 1.80 m, above the legs.
TEST_F(DaemonOnVcanRecovery, HomeDrivesWithIncrementalEncoders) {
  home_over_vcan(s(), {19, "together", "home_switch: 1.80", 1.80});
}

// Method 17 (the negative limit switch's edge), one leg at a time: the switch at 1.72 m, below the legs.
TEST_F(DaemonOnVcanRecovery, HomeDrivesOneAtATimeOnTheNegativeLimitSwitch) {
  home_over_vcan(s(), {17, "one_at_a_time", "negative_limit_switch: 1.72", 1.72});
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::GTEST_FLAG(shuffle) = false;  // the steps of the session run in order
  const int rc = RUN_ALL_TESTS();
  for (Session* session : {g_session, g_recovery}) {
    if (session == nullptr) continue;
    const std::string dir = session->dir;
    delete session;
    if (rc == 0) {
      std::filesystem::remove_all(dir);
    } else {
      std::cout << "session files (capture, recording, logs) kept in " << dir << "\n";
    }
  }
  return rc;
}
