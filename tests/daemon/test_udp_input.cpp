// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// End-to-end tests of the UDP input: the real stewartd on the virtual backend with inputs.udp on,
// driven by the real stewart-udp-send (60, 200 and 1000 Hz with jitter, 1 % loss and 1 % reordering,
// motion within and above the leg limits) and by hand-made datagrams (a source outside the allow-list,
// malformed packets, a flood of 1e5 packets/s). Limits are judged on the recorded commanded leg lengths
// by finite differences; the lag figures (and the RMS heave error at that lag) are printed, never
// asserted (the machine is shared).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "daemon_process.hpp"
#include "daemon_test_helpers.hpp"
#include "stewart/inputs/dof_packet.hpp"

namespace stewart::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 0.002;               // loop period of the virtual config [s]
constexpr double kVelocityLimit = 0.2;      // paper rig [m/s]
constexpr double kAccelerationLimit = 0.6;  // [m/s^2]
// The recorder writes lengths with 9 significant digits (1e-8 m): a second difference over 2 ms then
// carries up to 2 * 1e-8 / 4e-6 = 0.005 m/s^2 of rounding.
constexpr double kAccelerationRounding = 0.005;
constexpr double kVelocityRounding = 5e-6;  // 1e-8 m / 2 ms

/// A UDP port that is free right now on 127.0.0.1.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t length = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// The virtual config with `inputs` replaced by `udp` (the body of inputs.udp, indented by 4) and a
/// 400 ms stream time-out (this shared machine stalls processes for 100+ ms now and then).
std::string udp_config(const std::string& udp) {
  return edited_config(
      [&](std::string& text) {
        text.replace(text.find("stream_timeout_ms: 100"), 22, "stream_timeout_ms: 400");
        const auto inputs = text.find("\ninputs:");
        if (inputs != std::string::npos) text.erase(inputs);
        text += "\ninputs:\n  udp:\n" + udp;
      },
      udp);
}

std::string dof_udp(int port, const std::string& extra = "") {
  return "    enabled: true\n    port: " + std::to_string(port) +
         "\n    format: dof\n    max_rate_hz: 1500\n" + extra;
}

/// Runs a command line, returns its exit status and its stdout.
int run(const std::string& command, std::string& output) {
  output.clear();
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// "N <word>" in the sender's summary line.
std::uint64_t summary_count(const std::string& summary, const std::string& word) {
  const auto at = summary.find(" " + word);
  if (at == std::string::npos) return 0;
  const auto start = summary.rfind(' ', at - 1);
  return std::stoull(summary.substr(start + 1, at - start - 1));
}

/// Heave and roll, smooth start and end at neutral: `amplitude` scales both (1 = 3 cm and 3 deg at
/// 0.5 Hz / 0.4 Hz, inside the limits; 4 = 12 cm, 12 deg at twice the frequencies, far above them).
std::string write_motion_csv(double amplitude, double frequency_scale, double seconds) {
  const std::string path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-motion.csv";
  std::ofstream f(path);
  f << "# t surge sway heave roll pitch yaw (m, deg)\n";
  for (int k = 0; k * 0.005 <= seconds; ++k) {
    const double t = k * 0.005;
    double ramp = std::min(1.0, t / 1.0) * std::min(1.0, (seconds - t) / 1.0);
    ramp = ramp * ramp * (3 - 2 * ramp);
    const double heave = 0.03 * amplitude * ramp * std::sin(2 * kPi * 0.5 * frequency_scale * t);
    const double roll = 3.0 * amplitude * ramp * std::sin(2 * kPi * 0.4 * frequency_scale * t);
    f << t << " 0 0 " << heave << " " << roll << " 0 0\n";
  }
  return path;
}

std::string sender() {
  return STEWART_UDP_SEND;
}

/// The lag [s] that best aligns the recorded heave (z - 1.58) with the sent one: the shift d that
/// minimises the squared error between z(t) and heave(t - d) over the recording, and the RMS error
/// at that shift [m].
struct Lag {
  double seconds = 0, rms = 0;
};
Lag fit_lag(const Recording& r, const std::vector<double>& sent_t, const std::vector<double>& sent_heave,
            double t_offset) {
  Lag best{0, 1e9};
  const std::size_t tc = r.col("t"), zc = r.col("z"), pc = r.col("power");
  for (double d = 0; d <= 0.4; d += 0.001) {
    double sum = 0;
    std::size_t n = 0;
    for (const auto& row : r.rows) {
      if (row[pc] != 2) continue;                // enabled rows only
      const double ts = row[tc] - t_offset - d;  // the sender's time this row should show
      if (ts < sent_t.front() || ts > sent_t.back()) continue;
      const auto k = static_cast<std::size_t>((ts - sent_t.front()) / (sent_t[1] - sent_t[0]));
      if (k + 1 >= sent_t.size()) continue;
      const double w = (ts - sent_t[k]) / (sent_t[k + 1] - sent_t[k]);
      const double expected = sent_heave[k] + w * (sent_heave[k + 1] - sent_heave[k]);
      sum += std::pow(row[zc] - 1.58 - expected, 2);
      ++n;
    }
    if (n > 100 && std::sqrt(sum / static_cast<double>(n)) < best.rms)
      best = {d, std::sqrt(sum / static_cast<double>(n))};
  }
  return best;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST(UdpInput, FollowsAt60_200And1000HzWithJitterLossAndReorderingWithinTheLimits) {
  const int port = free_port();
  const std::string config = udp_config(dof_udp(port));
  DaemonProcess d(config);
  auto c = d.connect();
  enable(c);
  struct Case {
    double rate, jitter_ms, amplitude, frequency_scale;
    const char* what;
  };
  const Case cases[] = {
      {60, 4, 1, 1, "60 Hz, within the limits"},     {200, 2, 1, 1, "200 Hz, within the limits"},
      {1000, 1, 1, 1, "1000 Hz, within the limits"}, {60, 4, 4, 2, "60 Hz, above the limits"},
      {200, 2, 4, 2, "200 Hz, above the limits"},    {1000, 1, 4, 2, "1000 Hz, above the limits"},
  };
  std::uint64_t seed = 7;
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    const double seconds = 5.0;
    const std::string csv = write_motion_csv(k.amplitude, k.frequency_scale, seconds);
    const std::string recording =
        fmt::format("/tmp/stewartd-test-{}-udp-{}hz-x{}.csv", getpid(), k.rate, k.amplitude);
    ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "start"}, {"path", recording}}).value("ok", false));
    const json before = status(c)["inputs"]["udp"];
    // The recorder's t is CLOCK_MONOTONIC minus the loop's start: uptime_s tells the offset.
    const json st0 = status(c);
    const double loop_start =
        static_cast<double>(monotonic_ns()) * 1e-9 - st0["loop"]["uptime_s"].get<double>();
    std::string summary;
    const std::string command = fmt::format(
        "{} -c {} --csv {} --axes --deg --rate {} --jitter-ms {} --loss 0.01 "
        "--reorder 0.01 --seed {}",
        sender(), config, csv, k.rate, k.jitter_ms, seed++);
    ASSERT_EQ(run(command, summary), 0) << summary;
    // Silence ends the stream: the platform comes to rest at the last target.
    json st = wait_for(c, [&](const json& s) {
      return s["stream"]["timeouts"].get<int>() > st0["stream"]["timeouts"].get<int>() &&
             s["planner"] == "finished";
    });
    ASSERT_TRUE(c.request({{"cmd", "record"}, {"action", "stop"}}).value("ok", false));
    const json udp = st["inputs"]["udp"];
    EXPECT_EQ(st["fault"]["latched"], false) << st.dump();

    // Every packet sent arrived and went into exactly one counter.
    const std::uint64_t sent = summary_count(summary, "packets sent");
    const std::uint64_t reordered = summary_count(summary, "reordered");
    const auto delta = [&](const char* key) {
      return udp[key].get<std::uint64_t>() - before[key].get<std::uint64_t>();
    };
    const auto refused = [&](const char* key) {
      return udp["refused"][key].get<std::uint64_t>() - before["refused"][key].get<std::uint64_t>();
    };
    EXPECT_GT(sent, static_cast<std::uint64_t>(k.rate * seconds * 0.97)) << summary;
    EXPECT_GT(reordered, 0u) << summary;
    EXPECT_EQ(delta("received"), sent);
    EXPECT_EQ(delta("out_of_order"), reordered) << udp.dump();  // each swapped packet arrives late once
    EXPECT_EQ(delta("rate_limited"), 0u) << udp.dump();
    EXPECT_EQ(udp["malformed"]["total"], 0);
    EXPECT_EQ(delta("accepted") + delta("superseded") + delta("out_of_order") + refused("not_enabled") +
                  refused("not_at_rest") + refused("outside_workspace") + refused("queue_full"),
              sent)
        << udp.dump();
    EXPECT_EQ(refused("outside_workspace"), 0u);
    EXPECT_GT(delta("accepted"), 0u) << udp.dump();  // how many are superseded depends on the scheduler

    // Zero limit violations in the recording.
    ASSERT_EQ(st["recorder"]["dropped_rows"], 0);
    const Recording r = read_recording(recording);
    ASSERT_GT(r.rows.size(), 1000u);
    const LegUse use = leg_use_by_finite_differences(r, kTs);
    EXPECT_LE(use.velocity, kVelocityLimit * (1 + 1e-6) + kVelocityRounding) << k.what;
    EXPECT_LE(use.acceleration, kAccelerationLimit * (1 + 1e-6) + kAccelerationRounding) << k.what;
    EXPECT_EQ(st["counters"]["velocity_violation_cycles"], 0);

    // Lag figure: the shift that best aligns the recorded heave with the sent one.
    std::vector<double> sent_t, sent_heave;
    for (int i = 0; i * 0.005 <= seconds; ++i) {
      const double t = i * 0.005;
      double ramp = std::min(1.0, t / 1.0) * std::min(1.0, (seconds - t) / 1.0);
      ramp = ramp * ramp * (3 - 2 * ramp);
      sent_t.push_back(t);
      sent_heave.push_back(0.03 * k.amplitude * ramp * std::sin(2 * kPi * 0.5 * k.frequency_scale * t));
    }
    const auto slot = summary.find("first slot at ");
    ASSERT_NE(slot, std::string::npos) << summary;
    const double first_slot = std::stod(summary.substr(slot + 14));
    const Lag lag = fit_lag(r, sent_t, sent_heave, first_slot - loop_start);
    std::printf(
        "[ udp ] %-28s sent %5llu accepted %5llu superseded %4llu out_of_order %3llu | max |ldot| %.4f m/s "
        "max |lddot| %.4f m/s^2 | lag %.0f ms (rms %.2f mm)\n",
        k.what, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(delta("accepted")),
        static_cast<unsigned long long>(delta("superseded")),
        static_cast<unsigned long long>(delta("out_of_order")), use.velocity, use.acceleration,
        lag.seconds * 1e3, lag.rms * 1e3);
    if (!::testing::Test::HasFailure()) {
      ::unlink(recording.c_str());
      ::unlink(csv.c_str());
    } else {
      std::printf("[ udp ] kept %s and %s\n", recording.c_str(), csv.c_str());
    }
  }
  EXPECT_EQ(d.stop(), 0) << d.log();
  ::unlink(config.c_str());
}

int udp_socket(const char* source) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, source, &a.sin_addr);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0)
      << source << ": " << std::strerror(errno);
  return fd;
}

void send_to(int fd, int port, const std::vector<std::uint8_t>& bytes) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_GE(::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)), 0);
}

std::vector<std::uint8_t> dof(std::uint32_t sequence, double heave) {
  inputs::AxisValues v{};
  v[static_cast<std::size_t>(axis_index(Axis::kHeave))] = heave;
  std::vector<std::uint8_t> bytes(inputs::kDofPacketBytes);
  inputs::encode_dof_packet(sequence, v, bytes);
  return bytes;
}

TEST(UdpInput, ForeignSourcesAndMalformedPacketsAreCountedAndIgnored) {
  const int port = free_port();
  const std::string config = udp_config(dof_udp(port, "    allow: [127.0.0.1]\n"));
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  enable(c);
  const json start = status(c);

  // Valid targets 3 cm above neutral from 127.0.0.2, which the allow-list does not name.
  const int foreign = udp_socket("127.0.0.2");
  for (std::uint32_t k = 0; k < 50; ++k) {
    send_to(foreign, port, dof(k, 0.03));
    std::this_thread::sleep_for(2ms);
  }
  // Malformed packets from the allowed source, one group per reason.
  const int local = udp_socket("127.0.0.1");
  std::vector<std::uint8_t> p = dof(1, 0.03);
  const auto with = [&](std::size_t at, std::uint8_t value) {
    auto q = p;
    q[at] = value;
    return q;
  };
  auto longer = p;
  longer.push_back(0);
  auto infinite = p;
  infinite[32] = 0x7F;  // heave = +inf
  infinite[33] = 0x80;
  infinite[34] = infinite[35] = 0;
  const std::vector<std::pair<std::vector<std::uint8_t>, const char*>> bad = {
      {std::vector<std::uint8_t>(p.begin(), p.begin() + 20), "too_short"},
      {longer, "too_long"},
      {with(0, 'X'), "bad_magic"},
      {with(4, 9), "bad_version"},
      {with(5, 1), "bad_reserved"},
      {infinite, "not_finite"},
      {std::vector<std::uint8_t>(3000, 'S'), "too_long"},  // longer than the receive buffer
  };
  for (int round = 0; round < 10; ++round) {
    for (const auto& [bytes, reason] : bad) send_to(local, port, bytes);
    std::this_thread::sleep_for(5ms);
  }
  const json st = wait_for(
      c, [](const json& s) { return s["inputs"]["udp"]["received"].get<int>() >= 50 + 70; }, 10s);
  const json udp = st["inputs"]["udp"];
  EXPECT_EQ(udp["received"], 50 + 70) << udp.dump();
  EXPECT_EQ(udp["dropped_source"], 50);
  EXPECT_EQ(udp["malformed"]["too_short"], 10);
  EXPECT_EQ(udp["malformed"]["too_long"], 20);
  EXPECT_EQ(udp["malformed"]["bad_magic"], 10);
  EXPECT_EQ(udp["malformed"]["bad_version"], 10);
  EXPECT_EQ(udp["malformed"]["bad_reserved"], 10);
  EXPECT_EQ(udp["malformed"]["not_finite"], 10);
  EXPECT_EQ(udp["malformed"]["total"], 70);
  EXPECT_EQ(udp["accepted"], 0);
  // Nothing moved: no stream sample reached the loop, the platform holds its pose, the loop runs on.
  EXPECT_EQ(st["stream"]["samples"], start["stream"]["samples"]);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(st["pose"][i], start["pose"][i]) << i;
  EXPECT_GT(st["loop"]["cycles"].get<std::uint64_t>(), start["loop"]["cycles"].get<std::uint64_t>());
  EXPECT_EQ(st["fault"]["latched"], false);
  EXPECT_NE(d.log().find("UDP input: packet from 127.0.0.1"), std::string::npos) << d.log();

  // The same valid packets from the allowed source do move it (the test above could not pass by accident).
  for (std::uint32_t k = 100; k < 150; ++k) {
    send_to(local, port, dof(k, 0.03));
    std::this_thread::sleep_for(4ms);
  }
  const json moved =
      wait_for(c, [](const json& s) { return std::abs(s["pose"][2].get<double>() - 1.61) < 1e-4; });
  EXPECT_NEAR(moved["pose"][2].get<double>(), 1.61, 1e-4) << moved["inputs"].dump();
  EXPECT_EQ(moved["inputs"]["udp"]["last_source"], "127.0.0.1");
  ::close(foreign);
  ::close(local);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(UdpInput, PacketsWhileDisabledAndAboveTheRateAreDroppedAndCounted) {
  const int port = free_port();
  const std::string config = udp_config(dof_udp(port, "    burst: 5\n"));
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  const int local = udp_socket("127.0.0.1");
  for (std::uint32_t k = 0; k < 20; ++k) {
    send_to(local, port, dof(k, 0.01));
    std::this_thread::sleep_for(5ms);
  }
  json st = wait_for(
      c, [](const json& s) { return s["inputs"]["udp"]["received"].get<int>() >= 20; }, 10s);
  EXPECT_EQ(
      st["inputs"]["udp"]["refused"]["not_enabled"].get<int>() + st["inputs"]["udp"]["superseded"].get<int>(),
      20);
  EXPECT_EQ(st["power"], "disabled");
  // 200 packets back to back against a budget of 1500/s with a burst of 5: most are over the rate.
  for (std::uint32_t k = 100; k < 300; ++k) send_to(local, port, dof(k, 0.01));
  st = wait_for(
      c, [](const json& s) { return s["inputs"]["udp"]["received"].get<int>() >= 220; }, 10s);
  EXPECT_GT(st["inputs"]["udp"]["rate_limited"].get<int>(), 100) << st["inputs"].dump();
  ::close(local);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(UdpInput, TheLoopKeepsCyclingUnderAFloodOf1e5PacketsPerSecond) {
  const int port = free_port();
  const std::string config = udp_config(dof_udp(port));
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  enable(c);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> flooded{0};
  const double seconds = 3.0;
  // Valid targets (small heave) and garbage alternately, paced at 1e5/s in batches of 100 per ms.
  std::thread flood([&] {
    const int fd = udp_socket("127.0.0.1");
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::vector<std::vector<std::uint8_t>> packets(100);
    std::vector<mmsghdr> headers(100);
    std::vector<iovec> vectors(100);
    std::uint32_t sequence = 0;
    auto next = std::chrono::steady_clock::now();
    while (!stop.load()) {
      for (std::size_t i = 0; i < packets.size(); ++i) {
        packets[i] =
            i % 2 == 0 ? dof(sequence, 0.005 * std::sin(sequence * 1e-4)) : std::vector<std::uint8_t>(20, 7);
        if (i % 2 == 0) ++sequence;
        vectors[i] = {packets[i].data(), packets[i].size()};
        headers[i] = {};
        headers[i].msg_hdr.msg_name = &to;
        headers[i].msg_hdr.msg_namelen = sizeof(to);
        headers[i].msg_hdr.msg_iov = &vectors[i];
        headers[i].msg_hdr.msg_iovlen = 1;
      }
      const int n = ::sendmmsg(fd, headers.data(), static_cast<unsigned>(headers.size()), 0);
      if (n > 0) flooded += static_cast<std::uint64_t>(n);
      next += 1ms;
      std::this_thread::sleep_until(next);
    }
    ::close(fd);
  });
  const auto begin = std::chrono::steady_clock::now();
  std::uint64_t last_cycles = status(c)["loop"]["cycles"].get<std::uint64_t>();
  int samples = 0;
  while (std::chrono::steady_clock::now() - begin < std::chrono::duration<double>(seconds)) {
    std::this_thread::sleep_for(250ms);
    const std::uint64_t cycles = status(c)["loop"]["cycles"].get<std::uint64_t>();
    EXPECT_GT(cycles, last_cycles) << "the loop stood still during the flood";
    last_cycles = cycles;
    ++samples;
  }
  stop = true;
  flood.join();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const json st = status(c);
  const json udp = st["inputs"]["udp"];
  std::printf(
      "[ udp ] flood: %llu packets in %.2f s (%.0f/s); received %llu, rate_limited %llu, malformed %llu, "
      "accepted %llu; loop overruns %llu, lateness p99 %.3f ms max %.3f ms\n",
      static_cast<unsigned long long>(flooded.load()), elapsed, static_cast<double>(flooded.load()) / elapsed,
      static_cast<unsigned long long>(udp["received"].get<std::uint64_t>()),
      static_cast<unsigned long long>(udp["rate_limited"].get<std::uint64_t>()),
      static_cast<unsigned long long>(udp["malformed"]["total"].get<std::uint64_t>()),
      static_cast<unsigned long long>(udp["accepted"].get<std::uint64_t>()),
      static_cast<unsigned long long>(st["loop"]["overruns"].get<std::uint64_t>()),
      st["loop"]["lateness_ms"]["p99"].get<double>(), st["loop"]["lateness_ms"]["max"].get<double>());
  EXPECT_GE(samples, 8);
  EXPECT_GT(udp["received"].get<std::uint64_t>(), 100000u);
  EXPECT_GT(udp["rate_limited"].get<std::uint64_t>(), 50000u);
  EXPECT_EQ(st["fault"]["latched"], false);
  EXPECT_EQ(st["power"], "enabled");
  EXPECT_EQ(st["counters"]["velocity_violation_cycles"], 0);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

// A burst far larger than a deliberately small kernel receive buffer: the kernel drops datagrams, and
// every one of them is accounted for (received + kernel_dropped = sent: localhost UDP loses nothing else).
TEST(UdpInput, DatagramsTheKernelDropsAreCounted) {
  const int port = free_port();
  const std::string config = udp_config(dof_udp(port, "    receive_buffer_kib: 4\n"));
  DaemonProcess d(config);
  auto c = d.connect();
  const int fd = udp_socket("127.0.0.1");
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const std::vector<std::uint8_t> garbage(20, 7);  // malformed: no state changes, only counters
  constexpr int kBurst = 100, kBursts = 200;
  std::vector<mmsghdr> headers(kBurst);
  std::vector<iovec> vectors(kBurst);
  std::uint64_t sent = 0;
  for (int b = 0; b < kBursts; ++b) {
    for (int i = 0; i < kBurst; ++i) {
      const auto k = static_cast<std::size_t>(i);
      vectors[k] = {const_cast<std::uint8_t*>(garbage.data()), garbage.size()};
      headers[k] = {};
      headers[k].msg_hdr.msg_name = &to;
      headers[k].msg_hdr.msg_namelen = sizeof(to);
      headers[k].msg_hdr.msg_iov = &vectors[k];
      headers[k].msg_hdr.msg_iovlen = 1;
    }
    const int n = ::sendmmsg(fd, headers.data(), kBurst, 0);
    ASSERT_GT(n, 0) << std::strerror(errno);
    sent += static_cast<std::uint64_t>(n);
  }
  // The drop count rides on the next datagram queued: after the buffer has drained, send one more.
  std::this_thread::sleep_for(300ms);
  send_to(fd, port, garbage);
  ++sent;
  const json st = wait_for(c, [&](const json& s) {
    const json& u = s["inputs"]["udp"];
    return u["received"].get<std::uint64_t>() + u["kernel_dropped"].get<std::uint64_t>() >= sent;
  });
  const json& udp = st["inputs"]["udp"];
  const auto received = udp["received"].get<std::uint64_t>();
  const auto dropped = udp["kernel_dropped"].get<std::uint64_t>();
  std::printf("[ udp ] 4 KiB buffer: sent %llu, received %llu, kernel_dropped %llu\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(dropped));
  EXPECT_GT(dropped, 0u) << "a 4 KiB buffer took a burst of " << sent << " datagrams without a drop";
  EXPECT_EQ(received + dropped, sent) << udp.dump();
  EXPECT_EQ(udp["malformed"]["total"].get<std::uint64_t>() + udp["rate_limited"].get<std::uint64_t>(),
            received)
      << "every datagram read lands in exactly one counter";
  EXPECT_EQ(st["fault"]["latched"], false);
  ::close(fd);
  EXPECT_EQ(d.stop(), 0) << d.log();
  ::unlink(config.c_str());
}

TEST(UdpInput, AxisStringWithStartAndStopEngagesFollowsAndParks) {
  const int port = free_port();
  const std::string axis = "    enabled: true\n    port: " + std::to_string(port) +
                           "\n    engage_park: true\n    format: axis\n    axis:\n      encoding: u16\n"
                           "      byte_order: little\n      header: [0xAA, 0x55]\n      trailer: \"\\n\"\n"
                           "      start: START\n      stop: STOP\n      axes:\n"
                           "        - {axis: heave, min: -0.05, max: 0.05}\n"
                           "        - {axis: roll, min: -5, max: 5}\n";
  const std::string config = udp_config(axis);
  DaemonProcess d(config);
  auto c = d.connect();
  EXPECT_EQ(status(c)["power"], "disabled");
  const std::string csv = write_motion_csv(1, 1, 3.0);
  std::string summary;
  ASSERT_EQ(
      run(fmt::format("{} -c {} --csv {} --axes --deg --rate 200 --start", sender(), config, csv), summary),
      0)
      << summary;
  // START is the controller's engage: enable, then the move to the neutral pose.
  json st = wait_for(c, [](const json& s) { return s["motion"]["state"] == "engaged"; });
  EXPECT_EQ(st["power"], "enabled");
  EXPECT_EQ(st["inputs"]["udp"]["engage"], 1);
  // The packets sent while the platform was still engaging are refused; send the motion again.
  ASSERT_EQ(run(fmt::format("{} -c {} --csv {} --axes --deg --rate 200", sender(), config, csv), summary), 0)
      << summary;
  st = status(c);
  EXPECT_GT(st["inputs"]["udp"]["accepted"].get<int>(), 400) << st["inputs"].dump();
  EXPECT_EQ(st["inputs"]["udp"]["malformed"]["total"], 0);
  // The last sample is neutral: the platform comes to rest there, then STOP parks it (the park pose at
  // the reduced limits, then disabled).
  st = wait_for(c, [](const json& s) { return s["planner"] == "finished"; });
  EXPECT_NEAR(st["pose"][2].get<double>(), 1.58, 1e-3);
  const int fd = udp_socket("127.0.0.1");
  send_to(fd, port, std::vector<std::uint8_t>{'S', 'T', 'O', 'P'});
  // "parked" is reported once the drives confirm they are disabled, a cycle or more after the
  // controller's own power state reads "disabled": wait for the state, then check the power.
  st = wait_for(c, [](const json& s) { return s["motion"]["state"] == "parked"; });
  EXPECT_EQ(st["motion"]["state"], "parked");
  EXPECT_EQ(st["power"], "disabled");
  EXPECT_EQ(st["inputs"]["udp"]["park"], 1);
  EXPECT_LT(st["pose"][2].get<double>(), 1.58 - 1e-3);  // lowered to the park pose
  EXPECT_EQ(st["fault"]["latched"], false);
  ::close(fd);
  EXPECT_EQ(d.stop(), 0) << d.log();
  ::unlink(config.c_str());
  ::unlink(csv.c_str());
}

TEST(UdpInput, StartAndStopAreRefusedUnlessTheConfigAllowsThem) {
  const int port = free_port();
  const std::string config = udp_config("    enabled: true\n    port: " + std::to_string(port) +
                                        "\n    format: axis\n    axis:\n      encoding: u8\n      start: GO\n"
                                        "      axes: [{axis: heave, min: -0.05, max: 0.05}]\n");
  DaemonProcess d(config);
  ::unlink(config.c_str());
  auto c = d.connect();
  const int fd = udp_socket("127.0.0.1");
  send_to(fd, port, std::vector<std::uint8_t>{'G', 'O'});
  const json st = wait_for(
      c, [](const json& s) { return s["inputs"]["udp"]["actions_refused"] == 1; }, 10s);
  EXPECT_EQ(st["inputs"]["udp"]["actions_refused"], 1);
  EXPECT_EQ(st["inputs"]["udp"]["engage"], 0);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(status(c)["power"], "disabled");
  ::close(fd);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace stewart::test
