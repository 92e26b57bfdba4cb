// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Helpers of the end-to-end daemon tests: configs derived from the virtual one, status polling
// (daemon_status.hpp) and the recorder's CSV (recording.hpp).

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
#include "recording.hpp"

namespace stewart::test {

using nlohmann::json;
using namespace std::chrono_literals;

inline std::string virtual_config() {
  return DaemonProcess::source_dir() + "/config/stewartd-virtual.yaml";
}

/// The virtual config after `edit` (with a rig path under rigs/ made absolute), written to /tmp; `tag`
/// makes the file name unique.
inline std::string edited_config(const std::function<void(std::string&)>& edit, const std::string& tag) {
  std::ifstream in(virtual_config());
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  edit(text);
  if (const auto rig = text.find("rig: rigs/"); rig != std::string::npos)
    text.replace(rig, 10, "rig: " + DaemonProcess::source_dir() + "/config/rigs/");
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

}  // namespace stewart::test
