// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Starts the real stewartd binary for a test (virtual backend, in-process bus) on a private socket and
// stops it again. The tests then talk to it only through its socket, as a user would.

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "daemon/client.hpp"

namespace stewart::test {

class DaemonProcess {
 public:
  /// Starts `stewartd --config <config> --socket <private path> <extra...>` with stderr to a log file,
  /// and waits until the socket answers `hello` (throws with the log's tail when it does not).
  /// `env` entries ("NAME=value") are added to the daemon's environment.
  explicit DaemonProcess(const std::string& config, std::vector<std::string> extra = {},
                         std::vector<std::string> env = {});
  ~DaemonProcess();  ///< SIGKILL if still running
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  const std::string& socket() const noexcept { return socket_; }
  pid_t pid() const noexcept { return pid_; }
  /// A new connection.
  daemon::Client connect() const { return daemon::Client(socket_); }
  /// Sends `signal` and waits for the exit; returns the exit status (128 + n when killed by signal n),
  /// or nullopt when it did not exit within `timeout`.
  std::optional<int> stop(int signal = SIGTERM, std::chrono::seconds timeout = std::chrono::seconds(30));
  /// True while the process runs.
  bool running();
  /// The daemon's stderr so far.
  std::string log() const;

  /// Paths of the built binary and the source tree (compile definitions of the test).
  static std::string binary();
  static std::string source_dir();

 private:
  pid_t pid_ = -1;
  std::string socket_, log_path_;
  std::optional<int> status_;
};

/// Runs stewartd with `args` to completion; returns the exit status and fills `output` (stdout+stderr).
int run_stewartd(const std::vector<std::string>& args, std::string& output);

}  // namespace stewart::test
