#pragma once
// The local command socket: a Unix stream socket (path and mode from the config), newline-delimited
// JSON, several clients at once, served by one non-RT thread with poll(). Each client has a request
// budget (token bucket), a line-length limit and a bounded output buffer; a client that floods gets
// `rate_limited` errors, one that does not read its responses is disconnected. Nothing here can make
// the loop thread wait: commands reach it through the handler's lock-free queue.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/protocol.hpp"

namespace stewart::daemon {

struct ServerOptions {
  std::string socket_path = "/run/stewartd/stewartd.sock";
  mode_t socket_mode = 0660;              ///< permission bits of the socket file
  std::size_t max_clients = 16;
  std::size_t max_line_bytes = protocol::kDefaultMaxLineBytes;
  double requests_per_second = 2000.0;    ///< sustained request budget per client (streams run at <= 500 Hz)
  double request_burst = 200.0;           ///< bucket depth [requests]
  std::size_t max_output_bytes = 1 << 20; ///< unread responses before the client is dropped
  protocol::Limits limits;                ///< parser range limits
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
  std::atomic<std::uint64_t> clients_rejected{0};   ///< over max_clients
  std::atomic<std::uint64_t> clients_dropped{0};    ///< output buffer overflow
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> errors{0};             ///< requests answered with an error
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
  bool read_client(Client& client);    // false: connection closed
  void process_lines(Client& client);
  bool flush_client(Client& client);   // false: connection broken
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
