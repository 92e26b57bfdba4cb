// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Engage / park and neutral-relative targets on the real stewartd (virtual backend), through its socket
// only: parked at start, engage (enable + neutral), a neutral-frame stream about a pivot 1 m above the
// centre that goes silent (the platform holds the last sample, then parks by itself at the reduced
// limits), engage again, park on request (moves refused meanwhile). The recording of the whole run is
// judged by finite differences of the commanded leg lengths: zero violations of the leg limits, and the
// park segments within the configured fraction of them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "daemon_process.hpp"
#include "daemon_status.hpp"
#include "recording.hpp"
#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/pivot_frame.hpp"

namespace stewart::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 0.002;      // loop period = planner ts [s]
constexpr double kVelocity = 0.2;  // rig leg limits (config/rigs/paper-rig.yaml)
constexpr double kAcceleration = 0.6;
constexpr double kParkFraction = 0.3;
constexpr double kHold = 1.0;  // input_lost.hold_s
constexpr double kParkZ = 1.45;
// The recorder prints lengths with 9 significant digits: 1e-8 m for legs of 1..10 m, so each value is
// off by up to 5e-9 m. Finite differences inherit that: first differences by up to 1e-8 m / kTs, second
// differences by up to 4 x 5e-9 m / kTs^2 (0.005 m/s^2). Those are the only tolerances below.
constexpr double kRounding = 5e-9;
constexpr double kVelocityTolerance = 2 * kRounding / kTs;
constexpr double kAccelerationTolerance = 4 * kRounding / (kTs * kTs);

/// The virtual config with a 400 ms stream time-out (this shared machine stalls processes for 100+ ms
/// now and then) and a motion section.
std::string motion_config() {
  const std::string source = DaemonProcess::source_dir();
  std::ifstream in(source + "/config/stewartd-virtual.yaml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  text.replace(text.find("stream_timeout_ms: 100"), 22, "stream_timeout_ms: 400");
  text.replace(text.find("rig: rigs/"), 10, "rig: " + source + "/config/rigs/");
  text +=
      "motion:\n"
      "  frame:\n"
      "    pivot: [0, 0, 1.0]\n"
      "    axes:\n"
      "      heave: {limits: [-0.05, 0.05]}\n"
      "      roll: {limits_deg: [-5, 5]}\n"
      "  park: {z: 1.45}\n"
      "  park_limit_fraction: 0.3\n"
      "  input_lost: {hold_s: 1.0, then: park}\n";
  const std::string path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-motion.yaml";
  std::ofstream(path) << text;
  return path;
}

std::string state(const json& st) {
  return st["motion"]["state"].get<std::string>();
}

TEST(EngagePark, SequenceWithALostInputInTheMiddle) {
  const std::string config = motion_config();
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  const std::string csv = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-engage-park.csv";
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", csv}}).value("ok", false));

  // The frame the daemon uses (same rig, same motion section), to know where the samples should land.
  PivotFrameConfig frame_config;
  frame_config.neutral =
      load_rig_config_file(DaemonProcess::source_dir() + "/config/rigs/paper-rig.yaml").geometry.neutral_pose;
  frame_config.pivot = Vec3(0, 0, 1.0);
  frame_config.min[axis_index(Axis::kHeave)] = -0.05;
  frame_config.max[axis_index(Axis::kHeave)] = 0.05;
  frame_config.min[axis_index(Axis::kRoll)] = -5 * kPi / 180;
  frame_config.max[axis_index(Axis::kRoll)] = 5 * kPi / 180;
  const PivotFrame frame(frame_config);

  // 1. Parked at start; moves refused; engage = enable + neutral.
  json st = status(c);
  EXPECT_EQ(state(st), "parked") << st.dump();
  EXPECT_EQ(c.request({{"cmd", "move"}, {"pose", {0, 0, 1.6, 0, 0, 0}}})["error"]["code"], "not_enabled");
  json r = c.request({{"cmd", "engage"}, {"id", 1}}, 120s);
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  st = status(c);
  EXPECT_EQ(state(st), "engaged");
  EXPECT_EQ(st["power"], "enabled");
  EXPECT_NEAR(st["pose"][2].get<double>(), 1.58, 1e-6);

  // 2. A neutral-frame stream at 100 Hz: heave and roll about the pivot (inside the axis limits: a
  //    clipped stream has kinks, which is the planner's business, not this test's), then silence.
  const int n = 150;
  AxisVector last = AxisVector::Zero();
  for (int k = 0; k <= n; ++k) {
    const double a = std::sin(kPi * k / n);  // 0 -> 1 -> 0
    AxisVector v = AxisVector::Zero();
    v[axis_index(Axis::kHeave)] = 0.03 * a;
    v[axis_index(Axis::kRoll)] = 4 * kPi / 180 * a;
    last = v;
    const json s = c.request({{"cmd", "stream"},
                              {"t", 0.01 * k},
                              {"frame", "neutral"},
                              {"pose", std::vector<double>(v.data(), v.data() + 6)}});
    ASSERT_TRUE(s.value("ok", false)) << s.dump();
    EXPECT_FALSE(s.contains("clipped")) << s.dump();
    std::this_thread::sleep_for(10ms);
  }

  // 3. Input lost: the platform holds the last sample (converted about the pivot), still engaged.
  st = wait_for(
      c, [](const json& s) { return s["motion"]["input_lost"].get<bool>() && s["planner"] == "finished"; });
  ASSERT_TRUE(st["motion"]["input_lost"].get<bool>()) << st.dump();
  EXPECT_EQ(state(st), "engaged");
  FrameTarget expected;
  ASSERT_TRUE(frame.to_absolute(last, expected));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), expected.pose[i], 1e-6) << i;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["frame"]["pose_neutral"][i].get<double>(), last[i], 1e-6) << i;
  EXPECT_EQ(st["frame"]["neutral_targets"], n + 1);
  EXPECT_EQ(st["frame"]["clipped_targets"], 0);
  EXPECT_EQ(st["motion"]["input_lost_actions"], 0);

  // 4. After hold_s it parks by itself: parking at the reduced limits, then parked (disabled).
  st = wait_for(c, [](const json& s) { return state(s) != "engaged"; });
  EXPECT_EQ(state(st), "parking") << st.dump();
  const double auto_park_from = st["loop"]["uptime_s"].get<double>();
  st = wait_for(c, [](const json& s) { return state(s) == "parked"; });
  ASSERT_EQ(state(st), "parked") << st.dump();
  const double auto_park_to = st["loop"]["uptime_s"].get<double>();
  EXPECT_EQ(st["power"], "disabled");
  EXPECT_EQ(st["motion"]["input_lost_actions"], 1);
  EXPECT_NEAR(st["pose"][2].get<double>(), kParkZ, 1e-6);
  for (const auto& drive : st["drives"]) EXPECT_NE(drive["state"], "enabled");

  // 5. Engage again, then park on request; a move meanwhile is refused.
  r = c.request({{"cmd", "engage"}, {"id", 2}}, 120s);
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  EXPECT_NEAR(status(c)["pose"][2].get<double>(), 1.58, 1e-6);
  // A neutral-frame move beyond the roll limit: clipped to 5 deg about the pivot, and said so.
  AxisVector beyond = AxisVector::Zero();
  beyond[axis_index(Axis::kRoll)] = 8 * kPi / 180;
  beyond[axis_index(Axis::kHeave)] = 0.02;
  r = c.request({{"cmd", "move"},
                 {"frame", "neutral"},
                 {"pose", std::vector<double>(beyond.data(), beyond.data() + 6)}});
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  EXPECT_EQ(r["clipped"], json::array({"roll"})) << r.dump();
  st = wait_for(c, [](const json& s) { return s["target"]["reached"].get<bool>(); });
  ASSERT_TRUE(frame.to_absolute(beyond, expected));
  EXPECT_EQ(expected.clipped, 1u << axis_index(Axis::kRoll));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st["pose"][i].get<double>(), expected.pose[i], 1e-6) << i;
  EXPECT_NEAR(st["frame"]["pose_neutral"][3].get<double>(), 5 * kPi / 180, 1e-6);
  EXPECT_EQ(st["frame"]["clipped_targets"], 1);
  EXPECT_EQ(st["frame"]["clipped_axes"][3], 1);
  auto watcher = d.connect();
  c.send_line(json{{"cmd", "park"}, {"id", 3}}.dump());
  st = wait_for(watcher, [](const json& s) { return state(s) == "parking"; });
  ASSERT_EQ(state(st), "parking");
  const double park_from = st["loop"]["uptime_s"].get<double>();
  const json refused = watcher.request({{"cmd", "move"}, {"pose", {0, 0, 1.6, 0, 0, 0}}});
  EXPECT_EQ(refused["error"]["code"], "bad_state") << refused.dump();
  const auto answer = c.receive(120s);
  ASSERT_TRUE(answer && answer->value("ok", false)) << (answer ? answer->dump() : "no answer");
  st = status(c);
  EXPECT_EQ(state(st), "parked");
  const double park_to = st["loop"]["uptime_s"].get<double>();
  EXPECT_NEAR(st["pose"][2].get<double>(), kParkZ, 1e-6);
  EXPECT_EQ(st["fault"]["latched"], false);
  ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
  EXPECT_EQ(d.stop(), 0) << d.log();

  // 6. The recording, by finite differences of the commanded leg lengths (one row per cycle, the
  //    planner advancing kTs per row).
  const Recording rec = read_recording(csv);
  if (std::getenv("STEWART_KEEP_RECORDING") == nullptr) ::unlink(csv.c_str());
  const std::vector<double> times = rec.column("t"), power = rec.column("power"),
                            planner_status = rec.column("planner_status");
  const auto legs = rec.legs("l");
  const auto lddot = rec.legs("lddot");  // the planner's own leg accelerations
  ASSERT_EQ(legs.size(), times.size());
  ASSERT_EQ(lddot.size(), times.size());
  ASSERT_GT(times.size(), 2000u);
  auto in_window = [](double t, double from, double to) { return t >= from && t <= to; };
  double worst_v = 0, worst_a = 0, worst_park_v = 0, worst_park_a = 0;
  std::size_t park_rows = 0;
  // Only while the drives follow the command (enabled, or braking to disable): while disabled the
  // "command" is the drives' actual position, not a command. Every segment (engage, the stream, the
  // parks, the move) is judged by finite differences of the commanded lengths; the stream segment's
  // worst second difference is also printed on its own.
  auto following = [&](std::size_t k) { return power[k] == 2 || power[k] == 3; };
  auto streaming = [&](std::size_t k) { return planner_status[k] == 4 || planner_status[k] == 5; };
  std::size_t judged = 0, worst_a_row = 0;
  double worst_stream_fd_a = 0, worst_stream_a = 0;
  for (std::size_t k = 1; k + 1 < times.size(); ++k) {
    if (!following(k - 1) || !following(k) || !following(k + 1)) continue;
    ++judged;
    const bool stream_rows = streaming(k - 1) || streaming(k) || streaming(k + 1);
    for (std::size_t i = 0; i < kLegs; ++i) {
      const double v = std::abs(legs[k + 1][i] - legs[k][i]) / kTs;
      const double a = std::abs(legs[k + 1][i] - 2 * legs[k][i] + legs[k - 1][i]) / (kTs * kTs);
      worst_v = std::max(worst_v, v);
      if (stream_rows) {
        worst_stream_fd_a = std::max(worst_stream_fd_a, a);
        worst_stream_a = std::max(worst_stream_a, std::abs(lddot[k][i]));
      }
      if (a > worst_a) {
        worst_a = a;
        worst_a_row = k;
      }
      const bool parking = in_window(times[k - 1], auto_park_from, auto_park_to) &&
                           in_window(times[k + 1], auto_park_from, auto_park_to);
      const bool parking2 =
          in_window(times[k - 1], park_from, park_to) && in_window(times[k + 1], park_from, park_to);
      if (parking || parking2) {
        worst_park_v = std::max(worst_park_v, v);
        worst_park_a = std::max(worst_park_a, a);
        if (i == 0) ++park_rows;
      }
    }
  }
  std::printf(
      "recording: %zu rows; worst |dl/dt| %.4f m/s (limit %.1f), |d2l/dt2| %.4f m/s^2 (limit %.1f); "
      "parking (%zu rows): %.4f m/s, %.4f m/s^2 (limits %.3f, %.3f)\n",
      times.size(), worst_v, kVelocity, worst_a, kAcceleration, park_rows, worst_park_v, worst_park_a,
      kParkFraction * kVelocity, kParkFraction * kAcceleration);
  std::printf("stream rows: planner's |lddot| %.4f m/s^2, second difference %.4f m/s^2\n", worst_stream_a,
              worst_stream_fd_a);
  EXPECT_LE(worst_stream_fd_a, kAcceleration + kAccelerationTolerance);
  EXPECT_GT(judged, 2000u);
  EXPECT_GT(park_rows, 200u);
  EXPECT_LE(worst_v, kVelocity + kVelocityTolerance);
  EXPECT_LE(worst_a, kAcceleration + kAccelerationTolerance)
      << "at row " << worst_a_row << ", t = " << times[worst_a_row] << " s, power " << power[worst_a_row];
  EXPECT_LE(worst_park_v, kParkFraction * kVelocity + kVelocityTolerance);
  EXPECT_LE(worst_park_a, kParkFraction * kAcceleration + kAccelerationTolerance);
  // The parks really used most of the reduced limits (the fraction is not just a much slower move).
  EXPECT_GT(worst_park_v, 0.9 * kParkFraction * kVelocity);

  // The platform held the last sample, at rest, for hold_s of loop cycles before parking by itself.
  std::size_t held = 0, longest = 0;
  for (std::size_t k = 1; k < times.size(); ++k) {
    bool same = power[k] == 2;  // enabled
    for (std::size_t i = 0; i < kLegs && same; ++i) same = legs[k][i] == legs[k - 1][i];
    held = same ? held + 1 : 0;
    if (times[k] < auto_park_from) longest = std::max(longest, held);
  }
  EXPECT_GE(static_cast<double>(longest), kHold / kTs * 0.99)
      << "rows at rest at the last sample before parking";
}

}  // namespace
}  // namespace stewart::test
