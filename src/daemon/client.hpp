// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Client side of the command socket (stewartctl, the daemon tests, the demo): connect, send request
// lines, read response lines with a time-out. Non-RT; throws std::runtime_error with the reason.

#include <chrono>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace stewart::daemon {

class Client {
 public:
  /// Connects to the daemon's socket. Throws when nobody listens there (the message says so).
  explicit Client(const std::string& socket_path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Sends one line (a newline is appended). Throws when the connection is broken.
  void send_line(const std::string& line);
  /// Next response line parsed as JSON, or nullopt when none arrived within `timeout`. Throws when the
  /// daemon closed the connection.
  std::optional<nlohmann::json> receive(std::chrono::milliseconds timeout);
  /// send_line(request.dump()) + receive(); throws on time-out.
  nlohmann::json request(const nlohmann::json& request, std::chrono::milliseconds timeout = std::chrono::seconds(15));

 private:
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace stewart::daemon
