// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The recorder's derivative columns on the real stewartd (virtual backend): ldot, lddot and ldddot of
// every row are the first, second and third differences of the recorded commanded lengths l0..l5, and
// `status` reports the commanded jerk next to velocity and acceleration. The sent0..sent5 columns are
// the targets the RPDOs carried: the commanded lengths rounded to counts while the drives follow, the
// held last target or the actual position through a quick stop and a disable.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "daemon_test_helpers.hpp"
#include "hal/cia402/drive_units.hpp"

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

// The virtual config's drive units (config/stewartd-virtual.yaml canopen: counts_per_revolution, lead,
// offset).
constexpr cia402::DriveUnits kUnits{131072.0, 0.01, 1.425};

/// `length` [m] on the count grid of the drive: what an RPDO can carry.
double on_count_grid(double length) {
  std::int32_t counts = 0;
  EXPECT_TRUE(kUnits.to_counts(length, counts)) << length;
  return kUnits.to_metres(counts);
}

// Disabled, enabling, moving, a drive fault mid-move (quick stop of all six), reset, enable, disable at
// rest: in every row each sent target lies on the count grid; while the drives follow it is the
// commanded length rounded to counts; from the last following row on each drive's target either stays
// at the last one it was sent (powered: the stop never steps it) or is its actual position (power stage
// off), and nothing else.
TEST(Recorder, SentColumnsAreTheTargetsTheRpdosCarried) {
  DaemonProcess d(virtual_config());
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-recorder-sent.csv";
  auto c = d.connect();
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));
  std::this_thread::sleep_for(100ms);
  enable(c);
  ASSERT_TRUE(c.request({{"cmd", "move"}, {"pose", pose(0.1, 0.05, 1.65, 0, 0, 0.05)}, {"duration", 2.0}})
                  .value("ok", false));
  std::this_thread::sleep_for(700ms);
  ASSERT_TRUE(c.request({{"cmd", "inject_fault"}, {"drive", 2}, {"kind", "fault"}}).value("ok", false));
  json st = wait_for(c, [](const json& s) { return s["fault"]["latched"].get<bool>(); }, 5s);
  ASSERT_EQ(st["power"], "quick_stop") << st.dump();
  std::this_thread::sleep_for(400ms);
  ASSERT_TRUE(c.request({{"cmd", "reset"}}).value("ok", false));
  enable(c);
  std::this_thread::sleep_for(200ms);
  const json disable = c.request({{"cmd", "disable"}});
  ASSERT_TRUE(disable.value("ok", false)) << disable.dump();
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
  EXPECT_EQ(status(c)["recorder"]["dropped_rows"], 0);
  EXPECT_EQ(d.stop(), 0) << d.log();

  const Recording rec = read_recording(csv);
  const auto l = rec.legs("l"), sent = rec.legs("sent"), actual = rec.legs("actual");
  const auto power = rec.column("power");
  ASSERT_GT(l.size(), 600u);
  ASSERT_EQ(sent.size(), l.size());
  std::size_t following = 0, held = 0, tracking_actual = 0, held_off_actual = 0;
  std::array<double, kLegs> last{};  // each drive's target in the last following row
  bool seen_following = false;
  for (std::size_t k = 0; k < l.size(); ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      ASSERT_TRUE(std::isfinite(sent[k][i])) << "row " << k << " leg " << i << ": nothing sent";
      ASSERT_EQ(sent[k][i], on_count_grid(sent[k][i])) << "row " << k << " leg " << i << ": not a whole count";
    }
    if (power[k] == kEnabled) {
      for (std::size_t i = 0; i < kLegs; ++i) {
        ASSERT_EQ(sent[k][i], on_count_grid(l[k][i])) << "row " << k << " leg " << i << ": following";
        last[i] = sent[k][i];
      }
      seen_following = true;
      ++following;
      continue;
    }
    if (!seen_following) {  // before the first enable every drive gets its actual position
      for (std::size_t i = 0; i < kLegs; ++i) {
        ASSERT_EQ(sent[k][i], on_count_grid(actual[k][i])) << "row " << k << " leg " << i << ": before enable";
      }
      continue;
    }
    for (std::size_t i = 0; i < kLegs; ++i) {
      const bool at_last = sent[k][i] == last[i];
      const bool at_actual = sent[k][i] == on_count_grid(actual[k][i]);
      ASSERT_TRUE(at_last || at_actual) << "row " << k << " leg " << i << " (power " << power[k]
                                        << "): sent " << sent[k][i] << ", last target " << last[i] << ", actual "
                                        << actual[k][i];
      if (at_last && !at_actual) {
        ++held;
        // Held while the recorded command (the actual position) differs by more than a count: the rows
        // the sent column exists for.
        if (std::abs(sent[k][i] - l[k][i]) > 1.5 / kUnits.counts_per_metre()) ++held_off_actual;
      } else if (at_actual) {
        ++tracking_actual;
      }
    }
  }
  EXPECT_GT(following, 300u);
  EXPECT_GT(held, 0u) << "no drive held its last target through the stops";
  EXPECT_GT(held_off_actual, 0u) << "no held target differed from the recorded command";
  EXPECT_GT(tracking_actual, 0u);
  std::printf("rows %zu: %zu following, %zu leg-rows held at the last target (%zu more than a count from the "
              "recorded command), %zu at the actual position\n",
              l.size(), following, held, held_off_actual, tracking_actual);
  ::unlink(csv.c_str());
}

}  // namespace
}  // namespace stewart::test
