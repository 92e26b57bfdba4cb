// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-udp-send: a telemetry sender for tests and demos. Reads the inputs.udp section of a stewartd
// deployment config (format, address, port), then replays a CSV of poses or of axis values over UDP
// at a given rate, as motion software would, optionally with jitter, loss and reordering.
//
//   stewart-udp-send -c stewartd.yaml --csv run.csv --poses --deg --rate 200 --jitter-ms 2
//                    --loss 0.01 --reorder 0.01 [--to 127.0.0.1:4123] [--bind 127.0.0.2]
//
// CSV: one sample per line, fields separated by commas or blanks, '#' starts a comment. Six numbers
// per line (sent one line per period), or seven with the time [s] first (resampled at the rate by
// linear interpolation). --poses: x y z roll pitch yaw in the base frame (sent relative to the rig's
// neutral pose); --axes: surge sway heave roll pitch yaw relative to neutral. Lengths in m, angles in
// rad (--deg: degrees). Exit status: 0 sent, 1 socket error, 2 bad arguments / config / CSV.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "daemon/daemon_config.hpp"
#include "stewart/inputs/axis_format.hpp"
#include "stewart/inputs/dof_packet.hpp"

namespace {

using namespace stewart;
constexpr double kPi = 3.14159265358979323846;

struct Row {
  double t = 0;
  std::array<double, 6> v{};
};

std::vector<Row> read_csv(const std::string& path, bool deg) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::vector<Row> rows;
  std::string line;
  bool timed = false;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    for (char& c : line) {
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    }
    std::istringstream fields(line);
    std::vector<double> values;
    std::string field;
    while (fields >> field) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(field, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != field.size() || !std::isfinite(v)) {
        throw std::runtime_error(fmt::format("{}:{}: '{}' is not a finite number", path, number, field));
      }
      values.push_back(v);
    }
    if (values.empty()) continue;
    if (values.size() != 6 && values.size() != 7) {
      throw std::runtime_error(
          fmt::format("{}:{}: expected 6 values (or t and 6 values), got {}", path, number, values.size()));
    }
    const bool has_t = values.size() == 7;
    if (!rows.empty() && has_t != timed) {
      throw std::runtime_error(
          fmt::format("{}:{}: every line needs the same number of values", path, number));
    }
    timed = has_t;
    Row r;
    const std::size_t first = has_t ? 1 : 0;
    r.t = has_t ? values[0] : static_cast<double>(rows.size());
    if (has_t && !rows.empty() && r.t <= rows.back().t) {
      throw std::runtime_error(
          fmt::format("{}:{}: t = {} is not after the previous line's", path, number, r.t));
    }
    for (std::size_t i = 0; i < 6; ++i) r.v[i] = values[first + i] * (deg && i >= 3 ? kPi / 180.0 : 1.0);
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error(fmt::format("{}: no samples", path));
  if (!timed) {
    for (auto& r : rows) r.t = -1;  // one line per period
  }
  return rows;
}

/// The value vector at time `t` (linear interpolation between timed rows); nullopt after the end.
std::optional<std::array<double, 6>> sample_at(const std::vector<Row>& rows, double t, std::size_t k) {
  if (rows.front().t < 0) {
    if (k >= rows.size()) return std::nullopt;
    return rows[k].v;
  }
  t += rows.front().t;
  if (t > rows.back().t) return std::nullopt;
  const auto next =
      std::upper_bound(rows.begin(), rows.end(), t, [](double x, const Row& r) { return x < r.t; });
  if (next == rows.begin()) return rows.front().v;
  if (next == rows.end()) return rows.back().v;
  const Row& a = *(next - 1);
  const Row& b = *next;
  const double w = (t - a.t) / (b.t - a.t);
  std::array<double, 6> v{};
  for (std::size_t i = 0; i < 6; ++i) v[i] = a.v[i] + w * (b.v[i] - a.v[i]);
  return v;
}

sockaddr_storage parse_endpoint(const std::string& host, int port, socklen_t& length) {
  sockaddr_storage a{};
  auto* v4 = reinterpret_cast<sockaddr_in*>(&a);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&a);
  if (inet_pton(AF_INET, host.c_str(), &v4->sin_addr) == 1) {
    v4->sin_family = AF_INET;
    v4->sin_port = htons(static_cast<std::uint16_t>(port));
    length = sizeof(sockaddr_in);
  } else if (inet_pton(AF_INET6, host.c_str(), &v6->sin6_addr) == 1) {
    v6->sin6_family = AF_INET6;
    v6->sin6_port = htons(static_cast<std::uint16_t>(port));
    length = sizeof(sockaddr_in6);
  } else {
    throw std::runtime_error(fmt::format("'{}' is not an IP address", host));
  }
  return a;
}

void sleep_until(std::int64_t ns) {
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-udp-send: replay a CSV of poses or axis values to stewartd's UDP input"};
  std::string config_path, csv, to, bind_address;
  bool poses = false, axes = false, deg = false, start = false, stop = false;
  double rate = 100, jitter_ms = 0, loss = 0, reorder = 0;
  std::uint64_t seed = 1;
  app.add_option("-c,--config", config_path, "stewartd deployment config (its inputs.udp section)")
      ->required();
  app.add_option("--csv", csv, "samples to send")->required();
  app.add_flag("--poses", poses, "CSV rows are poses x y z roll pitch yaw in the base frame");
  app.add_flag("--axes", axes, "CSV rows are surge sway heave roll pitch yaw relative to neutral");
  app.add_flag("--deg", deg, "angles in the CSV are in degrees");
  app.add_option("--rate", rate, "packets per second")->check(CLI::Range(0.1, 100000.0));
  app.add_option("--jitter-ms", jitter_ms, "each packet leaves up to this much later than its slot [ms]")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--loss", loss, "probability of dropping a packet")->check(CLI::Range(0.0, 1.0));
  app.add_option("--reorder", reorder, "probability of swapping a packet with the next one")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "seed of the jitter, loss and reordering");
  app.add_option("--to", to, "destination ADDRESS:PORT (default: inputs.udp bind and port)");
  app.add_option("--bind", bind_address, "source address to send from (e.g. 127.0.0.2)");
  app.add_flag("--start", start, "send the configured start string first (axis format)");
  app.add_flag("--stop", stop, "send the configured stop string last (axis format)");
  CLI11_PARSE(app, argc, argv);
  if (poses == axes) {
    std::fprintf(stderr, "stewart-udp-send: give exactly one of --poses and --axes\n");
    return 2;
  }

  daemon::DeploymentConfig config;
  std::vector<Row> rows;
  sockaddr_storage destination{};
  socklen_t destination_length = 0;
  try {
    config = daemon::load_deployment_config(config_path);
    if (config.udp.port == 0 && to.empty())
      throw std::runtime_error(config_path + ": inputs.udp.port is not set");
    if ((start && config.udp.axis.start.empty()) || (stop && config.udp.axis.stop.empty())) {
      throw std::runtime_error(config_path + ": --start / --stop need inputs.udp.axis.start / stop");
    }
    rows = read_csv(csv, deg);
    std::string host = config.udp.bind;
    int port = config.udp.port;
    if (!to.empty()) {
      const auto colon = to.rfind(':');
      if (colon == std::string::npos)
        throw std::runtime_error(fmt::format("--to '{}': expected ADDRESS:PORT", to));
      host = to.substr(0, colon);
      if (host.size() > 2 && host.front() == '[' && host.back() == ']')
        host = host.substr(1, host.size() - 2);
      port = std::stoi(to.substr(colon + 1));
    } else if (host == "0.0.0.0") {
      host = "127.0.0.1";
    } else if (host == "::") {
      host = "::1";
    }
    destination = parse_endpoint(host, port, destination_length);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stewart-udp-send: %s\n", e.what());
    return 2;
  }

  const int fd = ::socket(destination.ss_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::fprintf(stderr, "stewart-udp-send: socket: %s\n", std::strerror(errno));
    return 1;
  }
  if (!bind_address.empty()) {
    socklen_t length = 0;
    try {
      const sockaddr_storage source = parse_endpoint(bind_address, 0, length);
      if (::bind(fd, reinterpret_cast<const sockaddr*>(&source), length) != 0) {
        std::fprintf(stderr, "stewart-udp-send: bind %s: %s\n", bind_address.c_str(), std::strerror(errno));
        return 1;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "stewart-udp-send: --bind: %s\n", e.what());
      return 2;
    }
  }
  std::uint64_t sent = 0, failed = 0;
  auto send_bytes = [&](const std::uint8_t* data, std::size_t size) {
    if (::sendto(fd, data, size, 0, reinterpret_cast<const sockaddr*>(&destination), destination_length) <
        0) {
      ++failed;  // e.g. ECONNREFUSED from an earlier packet while nobody listens: keep the pace
    } else {
      ++sent;
    }
  };
  const auto send_literal = [&](const std::string& s) {
    send_bytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };

  const Pose neutral = config.rig.geometry.neutral_pose;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate));
  std::vector<std::uint8_t> packet(4096), held;
  std::uint64_t lost = 0, swapped = 0;
  std::uint32_t sequence = 0;
  if (start) send_literal(config.udp.axis.start);
  const std::int64_t t0 = now_ns() + period_ns;
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) / rate;
    const auto values = sample_at(rows, t, k);
    if (!values) break;
    // Absolute pose and neutral-relative axis values of this sample.
    std::array<double, 6> pose = *values, relative = *values;
    for (std::size_t i = 0; i < 6; ++i) {
      if (poses)
        relative[i] -= neutral[static_cast<int>(i)];
      else
        pose[i] += neutral[static_cast<int>(i)];
    }
    std::size_t size = 0;
    switch (config.udp.format) {
      case inputs::PacketFormat::kAxis:
        size = inputs::encode_axis_packet(relative, config.udp.axis, packet);
        break;
      case inputs::PacketFormat::kDof:
        size = inputs::encode_dof_packet(sequence++, relative, packet);
        break;
      case inputs::PacketFormat::kJson: {
        const std::string text =
            fmt::format(R"({{"t":{:.6f},"pose":[{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}]}})", t, pose[0],
                        pose[1], pose[2], pose[3], pose[4], pose[5]);
        size = text.size();
        std::memcpy(packet.data(), text.data(), size);
        break;
      }
    }
    const double jitter = jitter_ms * 1e6 * uniform(rng);
    sleep_until(t0 + static_cast<std::int64_t>(k) * period_ns + static_cast<std::int64_t>(jitter));
    if (uniform(rng) < loss) {
      ++lost;
      continue;
    }
    if (held.empty() && uniform(rng) < reorder) {  // send it after the next packet
      held.assign(packet.begin(), packet.begin() + static_cast<std::ptrdiff_t>(size));
      ++swapped;
      continue;
    }
    send_bytes(packet.data(), size);
    if (!held.empty()) {
      send_bytes(held.data(), held.size());
      held.clear();
    }
  }
  if (!held.empty()) send_bytes(held.data(), held.size());
  if (stop) send_literal(config.udp.axis.stop);
  ::close(fd);
  // The first slot's CLOCK_MONOTONIC time lets a test align the sent samples with a recording.
  std::printf("stewart-udp-send: first slot at %.6f s CLOCK_MONOTONIC\n", static_cast<double>(t0) * 1e-9);
  std::printf(
      "stewart-udp-send: %llu packets sent (%s), %llu dropped on purpose, %llu reordered, %llu send errors\n",
      static_cast<unsigned long long>(sent), inputs::to_string(config.udp.format),
      static_cast<unsigned long long>(lost), static_cast<unsigned long long>(swapped),
      static_cast<unsigned long long>(failed));
  return 0;
}
