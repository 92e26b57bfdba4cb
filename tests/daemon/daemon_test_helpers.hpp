// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Helpers of the end-to-end daemon tests: configs derived from the virtual one, status polling, and the
// recorder's CSV with the limit check on the commanded leg lengths (finite differences).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.hpp"
#include "daemon_status.hpp"

namespace stewart::test {

using nlohmann::json;
using namespace std::chrono_literals;

inline std::string virtual_config() {
  return DaemonProcess::source_dir() + "/config/stewartd-virtual.yaml";
}

/// The virtual config after `edit` (with the rig path made absolute), written to /tmp; `tag` makes the
/// file name unique.
inline std::string edited_config(const std::function<void(std::string&)>& edit, const std::string& tag) {
  std::ifstream in(virtual_config());
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  edit(text);
  text.replace(text.find("rig: rigs/"), 10, "rig: " + DaemonProcess::source_dir() + "/config/rigs/");
  const std::string path = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" +
                           std::to_string(std::hash<std::string>{}(tag)) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

/// The virtual config with `from` replaced by `to`, in /tmp.
inline std::string modified_config(const std::string& from, const std::string& to) {
  return edited_config(
      [&](std::string& text) {
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
      },
      to);
}

inline json pose(double x, double y, double z, double roll, double pitch, double yaw) {
  return json::array({x, y, z, roll, pitch, yaw});
}

inline std::string error_code(const json& response) {
  return response.value("ok", false) ? "ok" : response["error"]["code"].get<std::string>();
}

inline void enable(daemon::Client& c) {
  const json r = c.request({{"cmd", "enable"}, {"id", 1}});
  ASSERT_TRUE(r.value("ok", false)) << r.dump();
  ASSERT_EQ(status(c)["power"], "enabled");
}

/// A recorder CSV: the header's column names and the rows as numbers.
struct Recording {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  }
};

inline Recording read_recording(const std::string& path) {
  Recording r;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) r.header.push_back(f);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) row.push_back(std::stod(f));
    EXPECT_EQ(row.size(), r.header.size());
    r.rows.push_back(std::move(row));
  }
  return r;
}

/// Largest |velocity| and |acceleration| of the commanded leg lengths l0..l5 by finite differences
/// over consecutive rows (one row per loop period `ts`; the recording must have dropped none).
struct LegUse {
  double velocity = 0, acceleration = 0;
};
inline LegUse leg_use_by_finite_differences(const Recording& r, double ts) {
  LegUse use;
  for (int i = 0; i < 6; ++i) {
    const std::size_t c = r.col("l" + std::to_string(i));
    for (std::size_t k = 2; k < r.rows.size(); ++k) {
      const double v = (r.rows[k][c] - r.rows[k - 1][c]) / ts;
      const double a = (r.rows[k][c] - 2 * r.rows[k - 1][c] + r.rows[k - 2][c]) / (ts * ts);
      use.velocity = std::max(use.velocity, std::abs(v));
      use.acceleration = std::max(use.acceleration, std::abs(a));
    }
  }
  return use;
}

}  // namespace stewart::test
