// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// `status` through a daemon's socket for the end-to-end tests, and polling it until a condition holds.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "daemon/client.hpp"

namespace stewart::test {

/// The `status` object; a failed request is a test failure.
inline nlohmann::json status(daemon::Client& c) {
  const nlohmann::json r = c.request({{"cmd", "status"}});
  EXPECT_TRUE(r.value("ok", false)) << r.dump();
  return r["status"];
}

/// Polls status until pred(status) or the time-out; returns the last status.
template <typename Pred>
nlohmann::json wait_for(daemon::Client& c, Pred pred,
                        std::chrono::seconds timeout = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json st = status(c);
  while (!pred(st) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    st = status(c);
  }
  return st;
}

}  // namespace stewart::test
