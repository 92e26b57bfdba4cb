// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The real stewartd on the virtual backend with a jerk limit (config/rigs/paper-rig-jerk.yaml,
// limits.jerk 5 m/s^3), through its socket only: moves, a retarget while moving, a stop, home, all
// recorded and judged by finite differences of the recorded commanded leg lengths (velocity,
// acceleration and jerk: velocity and acceleration within their limits on every row, the jerk on every
// row but at most as many as the planner flagged infeasible); a jerk-limited follow stream and a
// jerk-limited path-mode stream judged the same way; with planner.jerk_path_streams: false a path-mode
// stream request answered with the planner's reason and nothing moving; --check-config and bad jerk
// limits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "daemon_test_helpers.hpp"

namespace stewart::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 0.002;  // loop period = planner ts [s]
// config/rigs/paper-rig-jerk.yaml
constexpr double kVelocity = 0.2;      // [m/s]
constexpr double kAcceleration = 0.6;  // [m/s^2]
constexpr double kJerk = 5.0;          // [m/s^3]
// The lengths are recorded exactly (17 digits); the round-off of a difference of ~2 m lengths is
// 8 x 4.4e-16 m / Ts^order. The limits themselves get the planner's violation tolerance (1e-6).
double allowed(double limit, int order) {
  return limit * (1 + 1e-6) + 8 * 4.4e-16 / std::pow(kTs, order);
}

std::string jerk_config() {
  return modified_config("rig: rigs/paper-rig.yaml", "rig: rigs/paper-rig-jerk.yaml");
}

/// stewartd on the jerk-limited virtual rig (its config file removed once it runs).
std::unique_ptr<DaemonProcess> start_jerk_daemon() {
  const std::string config = jerk_config();
  auto d = std::make_unique<DaemonProcess>(config);
  ::unlink(config.c_str());
  return d;
}

/// Starts a recording into /tmp named by `tag`; returns its path.
std::string start_recording(daemon::Client& c, const std::string& tag) {
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" + tag + ".csv";
  EXPECT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));
  return csv;
}

/// Stops the recording and the daemon (SIGTERM, exit 0): no row dropped, no fault, no velocity or
/// acceleration violation. Returns the cycles the planner flagged infeasible (only the jerk may be
/// above its limit on them).
std::uint64_t finish_run(DaemonProcess& d, daemon::Client& c) {
  EXPECT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
  const json st = status(c);
  EXPECT_EQ(st["recorder"]["dropped_rows"], 0);
  EXPECT_FALSE(st["fault"]["latched"].get<bool>()) << st["fault"].dump();
  EXPECT_EQ(st["counters"]["velocity_violation_cycles"], 0) << st["counters"].dump();
  EXPECT_EQ(st["counters"]["acceleration_violation_cycles"], 0) << st["counters"].dump();
  EXPECT_EQ(d.stop(), 0) << d.log();
  return st["counters"]["infeasible_cycles"].get<std::uint64_t>();
}

std::string planner_state(const json& st) {
  return st["planner"].get<std::string>();
}

bool reached(const json& st) {
  return st["target"]["reached"].get<bool>();
}

void expect_pose(const json& st, const json& expected, const char* what) {
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), expected[i].get<double>(), 1e-6) << what << " " << i;
}

/// Rows of the recording on which some leg's jerk (third difference of the commanded lengths) is
/// above the limit.
std::size_t rows_above_the_jerk_limit(const Recording& r) {
  const auto legs = r.legs("l");
  std::size_t rows = 0;
  for (std::size_t k = 3; k < legs.size(); ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double j = (legs[k][i] - 3 * (legs[k - 1][i] - legs[k - 2][i]) - legs[k - 3][i]) / (kTs * kTs * kTs);
      if (std::abs(j) > allowed(kJerk, 3)) {
        ++rows;
        break;
      }
    }
  }
  return rows;
}

/// Judges the recording: zero violations of the velocity and acceleration limits by finite
/// differences, the jerk above its limit on at most `flagged` rows (the cycles the planner flagged
/// infeasible), and the jerk limit is what bounds the motion (the worst jerk is close to it, as it is
/// on the planner's moves: 0.98 J), so a planner that stepped the acceleration would be seen.
void expect_within_the_three_limits(const std::string& csv, const char* what, std::uint64_t flagged) {
  const Recording r = read_recording(csv);
  ASSERT_GT(r.rows.size(), 500u) << what;
  const LegUse use = leg_use_by_finite_differences(r, kTs);
  EXPECT_LE(use.velocity, allowed(kVelocity, 1)) << what << ": row " << use.velocity_row;
  EXPECT_LE(use.acceleration, allowed(kAcceleration, 2)) << what << ": row " << use.acceleration_row;
  const std::size_t above = rows_above_the_jerk_limit(r);
  EXPECT_LE(above, flagged) << what << ": rows with the jerk above its limit, more than the cycles flagged; worst row "
                            << use.jerk_row;
  if (flagged == 0) {
    EXPECT_LE(use.jerk, allowed(kJerk, 3)) << what << ": row " << use.jerk_row;
  }
  EXPECT_GT(use.jerk, 0.9 * kJerk) << what;
  std::printf("[ jerk ] %s: %zu rows, max |ldot| %.4f m/s, |lddot| %.4f m/s^2, |ldddot| %.4f m/s^3, %zu rows above "
              "the jerk limit, %llu cycles flagged\n",
              what, r.rows.size(), use.velocity, use.acceleration, use.jerk, above,
              static_cast<unsigned long long>(flagged));
}

TEST(DaemonJerk, MovesRetargetAndStopStayWithinAllThreeLimits) {
  const auto d = start_jerk_daemon();
  auto c = d->connect();
  enable(c);
  json st = status(c);
  EXPECT_EQ(st["limits"]["jerk"], kJerk) << st["limits"].dump();
  const std::string csv = start_recording(c, "jerk");

  // 1. As fast as allowed.
  const json a = pose(0, -0.06, 1.50, 3 * kPi / 180, 0, 0);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", a}}).value("ok", false));
  std::this_thread::sleep_for(300ms);
  st = status(c);
  EXPECT_EQ(planner_state(st), "moving") << st.dump();
  EXPECT_GT(st["path"]["jerk_ratio"].get<double>(), 0.0) << st["path"].dump();  // reported against the limit
  st = wait_for(c, reached, 20s);
  ASSERT_TRUE(reached(st)) << st.dump();
  expect_pose(st, a, "first move");

  // 2. A move with a duration, retargeted while it moves: the platform ends on the second target.
  const json b = pose(0.05, 0.05, 1.60, 0, -3 * kPi / 180, 0);
  const json b2 = pose(-0.04, 0.02, 1.58, 0, 2 * kPi / 180, -2 * kPi / 180);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", b}, {"duration", 3.0}}).value("ok", false));
  std::this_thread::sleep_for(800ms);
  EXPECT_EQ(planner_state(status(c)), "moving");
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", b2}}).value("ok", false));
  st = wait_for(c, reached, 20s);
  ASSERT_TRUE(reached(st)) << st.dump();
  expect_pose(st, b2, "retarget");

  // 3. A long move stopped while it moves: the platform comes to rest short of the target.
  const json far = pose(0.1, -0.1, 1.66, 0, 0, 4 * kPi / 180);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", far}}).value("ok", false));
  std::this_thread::sleep_for(400ms);
  ASSERT_TRUE(c.request({{"cmd", "stop"}}).value("ok", false));
  st = wait_for(c, [](const json& s) { return planner_state(s) == "idle"; }, 20s);
  ASSERT_EQ(planner_state(st), "idle") << st.dump();
  EXPECT_FALSE(reached(st));
  EXPECT_GT(std::abs(st["pose"][0].get<double>() - 0.1), 0.01) << st["pose"].dump();

  // 4. Home.
  ASSERT_TRUE(c.request({{"cmd", "home"}}).value("ok", false));
  st = wait_for(c, reached, 20s);
  ASSERT_TRUE(reached(st)) << st.dump();

  const std::uint64_t flagged = finish_run(*d, c);
  expect_within_the_three_limits(csv, "moves, retarget, stop, home", flagged);
  ::unlink(csv.c_str());
}

/// Heave and roll, sample k of n, from the neutral pose and back.
json heave_and_roll(int k, int n) {
  const double a = std::sin(kPi * k / n);
  return pose(0, 0, 1.58 + 0.03 * a * a, 3 * kPi / 180 * a, 0, 0);
}

/// Streams heave_and_roll at 100 Hz in `mode` (201 samples, every one taken; the stream time-out ends
/// it), waits until the planner has finished on the last sample, stops the daemon and judges the
/// recording `csv` (then removed).
void stream_and_judge(DaemonProcess& d, daemon::Client& c, const std::string& mode, const std::string& csv) {
  const int n = 200;
  for (int k = 0; k <= n; ++k) {
    if (k > 0) std::this_thread::sleep_for(10ms);
    const json r = c.request({{"cmd", "stream"}, {"t", 0.01 * k}, {"mode", mode}, {"pose", heave_and_roll(k, n)}});
    ASSERT_TRUE(r.value("ok", false)) << "a jerk-limited planner takes " << mode << "-mode sample " << k << ": "
                                      << r.dump();
  }
  json st = wait_for(c, [](const json& s) { return planner_state(s) == "finished" || planner_state(s) == "idle"; }, 20s);
  ASSERT_NE(planner_state(st), "streaming") << st.dump();
  EXPECT_EQ(st["stream"]["samples"], n + 1) << st["stream"].dump();
  EXPECT_EQ(st["stream"]["rejected"], 0) << st["stream"].dump();
  expect_pose(st, heave_and_roll(n, n), ("end of the " + mode + "-mode stream").c_str());
  const std::uint64_t flagged = finish_run(d, c);
  expect_within_the_three_limits(csv, (mode + "-mode stream").c_str(), flagged);
  ::unlink(csv.c_str());
}

/// stream_and_judge in `mode` on a fresh stewartd on the jerk-limited virtual rig.
void stream_on_the_jerk_rig(const std::string& mode) {
  const auto d = start_jerk_daemon();
  auto c = d->connect();
  enable(c);
  const std::string csv = start_recording(c, "jerk-" + mode);
  stream_and_judge(*d, c, mode, csv);
}

// A jerk-limited follow stream (the planner blends every sample from the current state).
TEST(DaemonJerk, FollowStreamStaysWithinAllThreeLimits) { stream_on_the_jerk_rig("follow"); }

/// paper-rig-jerk.yaml with `edit` applied, written to /tmp (`rig_path`, named by `tag`), and a
/// deployment config naming it.
template <class Edit>
std::string config_with_edited_jerk_rig(const std::string& tag, Edit edit, std::string& rig_path) {
  std::ifstream in(DaemonProcess::source_dir() + "/config/rigs/paper-rig-jerk.yaml");
  std::stringstream s;
  s << in.rdbuf();
  std::string rig = s.str();
  edit(rig);
  rig_path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" + tag + ".yaml";
  std::ofstream(rig_path) << rig;
  return modified_config("rig: rigs/paper-rig.yaml", "rig: " + rig_path);
}

// A jerk-limited path-mode stream (planner.jerk_path_streams, the default): heave and roll at 100 Hz
// through the socket, ended by the stream time-out; every sample taken, the platform ends on the last
// one at rest, and the recording is judged as the follow stream's.
TEST(DaemonJerk, PathStreamStaysWithinAllThreeLimits) { stream_on_the_jerk_rig("path"); }

/// paper-rig-jerk.yaml with planner.jerk_path_streams: false (see config_with_edited_jerk_rig).
std::string config_without_jerk_path_streams(std::string& rig_path) {
  const auto edit = [](std::string& rig) {
    const std::string section = "planner:\n";
    const auto at = rig.find(section);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) rig.insert(at + section.size(), "  jerk_path_streams: false\n");
  };
  return config_with_edited_jerk_rig("jerk-no-path-rig", edit, rig_path);
}

// With planner.jerk_path_streams: false in the rig file, --check-config names path mode refused, and a
// path-mode stream request is answered with the planner's reason at once: nothing moves.
TEST(DaemonJerk, PathModeIsRefusedWithThePathStreamOptionOff) {
  std::string rig;
  const std::string config = config_without_jerk_path_streams(rig);
  std::string out;
  ASSERT_EQ(run_stewartd({"--config", config, "--check-config"}, out), 0) << out;
  EXPECT_NE(out.find("streams           accepted: follow; refused: path (jerk_limit_no_streams)\n"), std::string::npos)
      << out;
  auto d = std::make_unique<DaemonProcess>(config);
  ::unlink(config.c_str());
  auto c = d->connect();
  enable(c);
  const json home = status(c)["pose"];
  const json r = c.request({{"cmd", "stream"}, {"t", 0.0}, {"mode", "path"}, {"pose", pose(0, 0, 1.60, 0, 0, 0)}});
  EXPECT_FALSE(r.value("ok", false)) << r.dump();
  EXPECT_EQ(error_code(r), "unsupported") << r.dump();
  const std::string message = r.value("error", json::object()).value("message", std::string());
  EXPECT_NE(message.find("path-mode"), std::string::npos) << message;
  EXPECT_NE(message.find("jerk_limit_no_streams"), std::string::npos) << message;
  EXPECT_NE(message.find("limits.jerk = 5"), std::string::npos) << message;
  EXPECT_NE(message.find("planner.jerk_path_streams: false"), std::string::npos) << message;
  std::this_thread::sleep_for(300ms);
  const json st = status(c);
  EXPECT_EQ(st["stream"]["samples"], 0) << st["stream"].dump();
  EXPECT_EQ(st["stream"]["rejected"], 0) << "refused on the server, not in the loop";
  expect_pose(st, home, "after the refused stream");
  d.reset();
  ::unlink(rig.c_str());
}

/// paper-rig-jerk.yaml with its jerk line replaced (see config_with_edited_jerk_rig).
std::string config_with_jerk_line(const std::string& jerk_line, std::string& rig_path) {
  const auto edit = [&](std::string& rig) {
    const std::string line = "  jerk: 5.0 ";
    const auto at = rig.find(line);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) rig.replace(at, line.size(), "  " + jerk_line + " ");
  };
  return config_with_edited_jerk_rig("jerk-rig", edit, rig_path);
}

TEST(DaemonJerk, CheckConfigNamesTheJerkLimitAndTheStreamModes) {
  std::string out;
  ASSERT_EQ(run_stewartd({"--config", virtual_config(), "--check-config"}, out), 0) << out;
  EXPECT_NE(out.find("no jerk limit"), std::string::npos) << out;
  EXPECT_NE(out.find("streams           accepted: path, follow\n"), std::string::npos) << out;

  const std::string config = jerk_config();
  ASSERT_EQ(run_stewartd({"--config", config, "--check-config"}, out), 0) << out;
  EXPECT_NE(out.find("|j| <= 5 m/s^3 (jerk-limited planner)"), std::string::npos) << out;
  // Both stream modes are jerk-limited.
  EXPECT_NE(out.find("streams           accepted: path, follow\n"), std::string::npos) << out;

  // The UDP input streams in follow mode, which the jerk-limited planner takes: the config is accepted.
  const std::string udp = edited_config(
      [](std::string& text) {
        text.replace(text.find("rig: rigs/paper-rig.yaml"), 24, "rig: rigs/paper-rig-jerk.yaml");
        text.replace(text.find("    enabled: false "), 19, "    enabled: true  ");
      },
      "jerk-udp");
  EXPECT_EQ(run_stewartd({"--config", udp, "--check-config"}, out), 0) << out;
  ::unlink(udp.c_str());
  ::unlink(config.c_str());
}

TEST(DaemonJerk, BadJerkLimitsNameTheRigFileLineAndKey) {
  std::string rig, out;
  for (const char* bad : {"jerk: -2", "jerk: 0", "jerk: fast", "jerk: .nan", "jerk: [5]"}) {
    const std::string config = config_with_jerk_line(bad, rig);
    EXPECT_EQ(run_stewartd({"--config", config, "--check-config"}, out), 2) << bad << "\n" << out;
    EXPECT_NE(out.find(rig + ":19: limits.jerk:"), std::string::npos) << bad << "\n" << out;
    ::unlink(config.c_str());
  }
  // .inf is no jerk limit: the second-order planner, streams accepted.
  const std::string config = config_with_jerk_line("jerk: .inf", rig);
  EXPECT_EQ(run_stewartd({"--config", config, "--check-config"}, out), 0) << out;
  EXPECT_NE(out.find("no jerk limit"), std::string::npos) << out;
  EXPECT_NE(out.find("streams           accepted: path, follow\n"), std::string::npos) << out;
  ::unlink(config.c_str());
  ::unlink(rig.c_str());
}

}  // namespace
}  // namespace stewart::test
