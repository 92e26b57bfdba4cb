// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The local command socket: a Unix stream socket (path and mode from the config), newline-delimited
// JSON, several clients at once, served by one non-RT thread with poll(). Each client has a request
// budget (token bucket), a line-length limit and a bounded output buffer; a client that floods gets
// `rate_limited` errors, one that does not read its responses is disconnected. Nothing here can make
// the loop thread wait: commands reach it through the handler's lock-free queue.
//
// Pipelining: a client may write any number of request lines without waiting; they are answered in
// order. Backpressure is by not reading: lines are taken from a client only while fewer than
// `output_high_water` bytes of its answers are unsent, and its socket is read only while less than
// input_capacity() bytes wait, so a client that writes faster than it reads blocks in its own write().
// A client whose unsent answers make no progress for `stall_timeout` is disconnected.

#include <sys/types.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/protocol.hpp"
#include "stewart/config/config_error.hpp"

namespace stewart::daemon {

struct ServerOptions {
  std::string socket_path = "/run/stewartd/stewartd.sock";
  mode_t socket_mode = 0660;  ///< permission bits of the socket file
  std::size_t max_clients = 16;
  std::size_t max_line_bytes = protocol::kDefaultMaxLineBytes;
  double requests_per_second = 2000.0;  ///< sustained request budget per client (streams run at <= 500 Hz)
  double request_burst = 200.0;         ///< bucket depth [requests]
  std::size_t output_high_water = 64 * 1024;       ///< unsent answer bytes above which no line is taken
  std::chrono::milliseconds stall_timeout{10000};  ///< unsent answers without progress: disconnect
  protocol::Limits limits;                         ///< parser range limits
  /// Where socket_path was configured (daemon.socket): errors binding it are ConfigErrors there.
  /// Empty file: the path came from elsewhere (--socket) and errors are std::runtime_error.
  ConfigLocation socket_source;

  /// Bytes of unprocessed input read from one client at most (at least two maximal lines).
  std::size_t input_capacity() const noexcept { return std::max<std::size_t>(2 * max_line_bytes, 64 * 1024); }
};

/// What the server asks of the daemon. All calls come from the server thread.
class RequestHandler {
 public:
  virtual ~RequestHandler() = default;
  /// Handles a valid request. Returns the response now, or nullopt when it will be delivered later
  /// through collect() under the same ticket. Non-RT, may allocate.
  virtual std::optional<nlohmann::json> handle(std::uint64_t ticket, const protocol::Request& request) = 0;
  /// Appends the responses that became ready since the last call. Non-RT.
  virtual void collect(std::vector<std::pair<std::uint64_t, nlohmann::json>>& ready) = 0;
  /// True while any ticket awaits its response (the server then polls every millisecond).
  virtual bool has_pending() const = 0;
};

/// Counters for `status` (read from any thread).
struct ServerCounters {
  std::atomic<std::uint64_t> clients_accepted{0};
  std::atomic<std::uint64_t> clients_rejected{0};  ///< over max_clients
  std::atomic<std::uint64_t> clients_dropped{0};   ///< disconnected: answers unread for stall_timeout
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> errors{0};  ///< requests answered with an error
  std::atomic<std::uint64_t> rate_limited{0};
  std::atomic<std::uint32_t> clients_connected{0};
};

class CommandServer {
 public:
  CommandServer(ServerOptions options, RequestHandler& handler);
  ~CommandServer();
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  /// Creates, binds and listens (replacing a stale socket file left by a dead daemon, but refusing to
  /// take over a socket a live daemon still answers on). Throws std::runtime_error with the path and
  /// the reason. Set-up, not RT.
  void open();
  /// Serves clients until request_stop(). Run it on its own (non-RT) thread.
  void run();
  /// Any thread: makes run() return soon.
  void request_stop() noexcept;
  /// Closes the listening socket and removes its file.
  void close();

  const ServerCounters& counters() const noexcept { return counters_; }

 private:
  struct Client;
  void accept_clients();
  void read_client(Client& client);
  void process_lines(Client& client);
  bool can_take_line(const Client& client) const;
  void flush_client(Client& client);
  void respond(Client& client, const nlohmann::json& response);
  void deliver_ready();

  ServerOptions options_;
  RequestHandler& handler_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: request_stop() wakes poll()
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<Client>> clients_;
  std::uint64_t next_ticket_ = 1;
  std::uint64_t next_client_id_ = 1;
  ServerCounters counters_;
  std::vector<std::pair<std::uint64_t, nlohmann::json>> ready_;
};

}  // namespace stewart::daemon
