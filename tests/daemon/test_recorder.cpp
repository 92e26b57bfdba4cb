// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The recorder's derivative columns on the real stewartd (virtual backend): ldot, lddot and ldddot of
// every row are the first, second and third differences of the recorded commanded lengths l0..l5, and
// `status` reports the commanded jerk next to velocity and acceleration.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "daemon_test_helpers.hpp"

namespace stewart::test {
namespace {

constexpr double kTs = 0.002;     // loop period of the virtual config [s]
constexpr double kEnabled = 2.0;  // PowerState::kEnabled in the power column

// |recorded - reference| allowed: the recorded figure has 9 significant digits (5e-9 relative); the
// reference is the same difference taken from the lengths (recorded exactly, 17 digits), whose
// round-off on a ~2 m length is 4.4e-16 m per length.
double tolerance(double reference, int order) {
  const double length_round_off = 8 * 4.4e-16 / std::pow(kTs, order);
  return 1e-8 * std::abs(reference) + length_round_off;
}

// A fast move retargeted while it moves (the second-order planner's blend: its jerk spikes are what
// the jerk column shows), then a move of the same length as fast as allowed.
TEST(Recorder, DerivativeColumnsAreTheFiniteDifferencesOfTheRecordedLengths) {
  DaemonProcess d(virtual_config());
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-recorder.csv";
  auto c = d.connect();
  enable(c);
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0.04, 0.03, 1.63, 0.02, 0, 0)}}).value("ok", false));
  std::this_thread::sleep_for(150ms);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(-0.03, 0.0, 1.58, 0, 0.02, 0)}}).value("ok", false));
  json st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); }, 10s);
  ASSERT_TRUE(st["target"]["reached"].get<bool>()) << st.dump();
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0, 0, 1.60, 0, 0, 0)}}).value("ok", false));
  std::this_thread::sleep_for(100ms);
  st = status(c);
  // Mid-move: the commanded jerk is reported per leg next to velocity and acceleration; the daemon
  // runs without a jerk limit (limits.jerk null, jerk_ratio 0).
  ASSERT_TRUE(st["legs"].contains("jerk")) << st["legs"].dump();
  EXPECT_EQ(st["legs"]["jerk"].size(), kLegs);
  EXPECT_TRUE(st["limits"]["jerk"].is_null()) << st["limits"].dump();
  EXPECT_EQ(st["path"]["jerk_ratio"], 0.0);
  st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); }, 10s);
  ASSERT_TRUE(st["target"]["reached"].get<bool>()) << st.dump();
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
  EXPECT_EQ(status(c)["recorder"]["dropped_rows"], 0);
  EXPECT_FALSE(status(c)["fault"]["latched"].get<bool>());
  EXPECT_EQ(d.stop(), 0) << d.log();

  const Recording rec = read_recording(csv);
  const auto l = rec.legs("l"), ldot = rec.legs("ldot"), lddot = rec.legs("lddot"), ldddot = rec.legs("ldddot");
  ASSERT_GT(l.size(), 500u);
  ASSERT_EQ(ldddot.size(), l.size());
  const auto power = rec.column("power");
  // Row k holds l_k, (l_k - l_k-1) / Ts, and the second and third differences that end on l_k+1 (the
  // length decided in cycle k), so rows k-2 .. k+1 must all be of the enabled drives.
  std::size_t checked = 0;
  double worst_jerk = 0;
  for (std::size_t k = 2; k + 1 < l.size(); ++k) {
    if (!std::all_of(power.begin() + static_cast<long>(k - 2), power.begin() + static_cast<long>(k + 2),
                     [](double p) { return p == kEnabled; })) {
      continue;
    }
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double v = (l[k][i] - l[k - 1][i]) / kTs;
      const double a = (l[k + 1][i] - 2.0 * l[k][i] + l[k - 1][i]) / (kTs * kTs);
      const double j = (l[k + 1][i] - 3.0 * (l[k][i] - l[k - 1][i]) - l[k - 2][i]) / (kTs * kTs * kTs);
      ASSERT_NEAR(ldot[k][i], v, tolerance(v, 1)) << "row " << k << " leg " << i;
      ASSERT_NEAR(lddot[k][i], a, tolerance(a, 2)) << "row " << k << " leg " << i;
      ASSERT_NEAR(ldddot[k][i], j, tolerance(j, 3)) << "row " << k << " leg " << i;
      worst_jerk = std::max(worst_jerk, std::abs(j));
    }
    ++checked;
  }
  EXPECT_GT(checked, 500u);
  // Without a jerk limit the acceleration steps within a cycle: the column is not all zero.
  EXPECT_GT(worst_jerk, 1.0);
  std::printf("rows %zu, checked %zu, worst commanded |jerk| %.1f m/s^3\n", l.size(), checked, worst_jerk);
  ::unlink(csv.c_str());
}

}  // namespace
}  // namespace stewart::test
