// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/command_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace stewart::daemon {
namespace {

using Clock = std::chrono::steady_clock;

/// A failure on the socket path: a ConfigError at the config key when the path came from the config.
[[noreturn]] void fail(const ServerOptions& options, const std::string& message) {
  if (!options.socket_source.file.empty()) throw ConfigError(options.socket_source, message);
  throw std::runtime_error(message);
}

[[noreturn]] void socket_error(const ServerOptions& options, const std::string& what, int err) {
  fail(options, fmt::format("command socket {}: {}: {}", options.socket_path, what, std::strerror(err)));
}

sockaddr_un make_address(const ServerOptions& options) {
  const std::string& path = options.socket_path;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    fail(options, fmt::format("command socket path '{}' is empty or longer than {} bytes", path,
                              sizeof(address.sun_path) - 1));
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

}  // namespace

struct CommandServer::Client {
  int fd = -1;
  std::uint64_t id = 0;
  std::string input;                 // received, not yet processed
  std::string output;                // answers not yet sent
  bool discarding = false;           // inside an over-long line: drop bytes up to the next newline
  std::uint64_t pending_ticket = 0;  // a request awaiting the loop's answer: later lines wait
  double tokens = 0.0;
  Clock::time_point refilled = Clock::now();
  Clock::time_point progressed = Clock::now();  // last time output was empty or some of it was sent
  bool eof = false;                             // peer finished sending: answer what came, flush, then close
  bool broken = false;                          // socket error or stalled: close now, nothing more is sent
};

CommandServer::CommandServer(ServerOptions options, RequestHandler& handler)
    : options_(std::move(options)), handler_(handler) {}

CommandServer::~CommandServer() {
  close();
}

void CommandServer::open() {
  const sockaddr_un address = make_address(options_);
  struct stat info {};
  if (lstat(options_.socket_path.c_str(), &info) == 0) {
    if (!S_ISSOCK(info.st_mode)) {
      fail(options_,
           fmt::format("command socket {}: the path exists and is not a socket; refusing to replace it",
                       options_.socket_path));
    }
    // A socket file exists: if somebody answers, another daemon is running; otherwise it is stale.
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe >= 0) {
      const bool alive = ::connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
      ::close(probe);
      if (alive) {
        fail(options_, fmt::format("command socket {}: another stewartd is already listening there",
                                   options_.socket_path));
      }
    }
    ::unlink(options_.socket_path.c_str());
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) socket_error(options_, "socket(AF_UNIX)", errno);
  // Bind with a restrictive umask so that the file never exists with wider permissions than asked.
  const mode_t old_mask = ::umask(0177);
  const int bound = ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int bind_errno = errno;
  ::umask(old_mask);
  if (bound != 0) {
    const int err = bind_errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    socket_error(options_, "bind (does the directory exist and is it writable?)", err);
  }
  if (::chmod(options_.socket_path.c_str(), options_.socket_mode) != 0) {
    socket_error(options_, fmt::format("chmod {:04o}", options_.socket_mode), errno);
  }
  // The kernel's maximum backlog (net.core.somaxconn): a burst of connects waits to be accepted (and
  // then served, or told "too many clients") instead of failing with EAGAIN.
  if (::listen(listen_fd_, SOMAXCONN) != 0) socket_error(options_, "listen", errno);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) socket_error(options_, "eventfd", errno);
}

void CommandServer::close() {
  for (auto& client : clients_) ::close(client->fd);
  clients_.clear();
  counters_.clients_connected = 0;
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(options_.socket_path.c_str());
  }
  if (wake_fd_ >= 0) {
    ::close(wake_fd_);
    wake_fd_ = -1;
  }
}

void CommandServer::request_stop() noexcept {
  stop_.store(true);
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd_, &one, sizeof(one));
  }
}

void CommandServer::run() {
  std::vector<pollfd> fds;
  bool more_lines = false;  // some client has a line it could take now: do not sleep in poll
  while (!stop_.load()) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_fd_, POLLIN, 0});
    for (const auto& client : clients_) {
      // Backpressure: a client's socket is read only while its unprocessed input is below capacity.
      short events = !client->eof && client->input.size() < options_.input_capacity() ? POLLIN : 0;
      if (!client->output.empty()) events = static_cast<short>(events | POLLOUT);
      fds.push_back({client->fd, events, 0});
    }
    // While the loop owes answers, look every millisecond; otherwise sleep until something happens.
    const int timeout_ms = more_lines ? 0 : handler_.has_pending() ? 1 : 200;
    const int n = ::poll(fds.data(), fds.size(), timeout_ms);
    if (n < 0 && errno != EINTR) {
      spdlog::error("command server: poll failed: {}", std::strerror(errno));
      break;
    }
    if (fds[0].revents & POLLIN) accept_clients();
    // Clients accepted just now are not in fds yet; index by position for the others.
    for (std::size_t i = 0; i + 2 < fds.size() && i < clients_.size(); ++i) {
      Client& client = *clients_[i];
      const short revents = fds[i + 2].revents;
      if (revents & (POLLERR | POLLNVAL)) {
        client.broken = true;
        continue;
      }
      if ((revents & (POLLIN | POLLHUP)) && !client.eof) read_client(client);
    }
    deliver_ready();
    for (auto& client : clients_) process_lines(*client);
    deliver_ready();
    const auto now = Clock::now();
    more_lines = false;
    for (auto& client : clients_) {
      flush_client(*client);
      if (!client->output.empty() && now - client->progressed > options_.stall_timeout && !client->broken) {
        spdlog::warn(
            "command server: client {} has not read its answers for {} ms ({} bytes unsent): disconnected",
            client->id, options_.stall_timeout.count(), client->output.size());
        counters_.clients_dropped++;
        client->broken = true;
      }
      more_lines = more_lines || can_take_line(*client);
    }
    // Close broken clients, and those that hung up once everything they sent is answered.
    const auto before = clients_.size();
    clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                  [this](const std::unique_ptr<Client>& c) {
                                    const bool done =
                                        c->broken || (c->eof && c->output.empty() && c->pending_ticket == 0 &&
                                                      !can_take_line(*c));
                                    if (done) ::close(c->fd);
                                    return done;
                                  }),
                   clients_.end());
    if (clients_.size() != before) counters_.clients_connected = static_cast<std::uint32_t>(clients_.size());
  }
}

void CommandServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        spdlog::warn("command server: accept failed: {}", std::strerror(errno));
      }
      return;
    }
    if (clients_.size() >= options_.max_clients) {
      const std::string line = protocol::to_line(protocol::error_response(
          std::nullopt, protocol::ErrorCode::kBadState,
          fmt::format("too many clients (limit {}); try again later", options_.max_clients)));
      [[maybe_unused]] const auto n = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      counters_.clients_rejected++;
      spdlog::warn("command server: refused a client: already {} connected", clients_.size());
      continue;
    }
    auto client = std::make_unique<Client>();
    client->fd = fd;
    client->progressed = Clock::now();
    client->id = next_client_id_++;
    client->tokens = options_.request_burst;
    clients_.push_back(std::move(client));
    counters_.clients_accepted++;
    counters_.clients_connected = static_cast<std::uint32_t>(clients_.size());
    spdlog::debug("command server: client {} connected", clients_.back()->id);
  }
}

void CommandServer::read_client(Client& client) {
  char buffer[16384];
  const std::size_t capacity = options_.input_capacity();
  while (client.input.size() < capacity) {
    const std::size_t room = std::min(sizeof(buffer), capacity - client.input.size());
    const ssize_t n = ::recv(client.fd, buffer, room, 0);
    if (n > 0) {
      client.input.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {
      client.eof = true;
      return;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) return;
    if (errno == EINTR) continue;
    client.broken = true;
    return;
  }
}

bool CommandServer::can_take_line(const Client& client) const {
  return !client.broken && client.pending_ticket == 0 && client.output.size() < options_.output_high_water &&
         client.input.find('\n') != std::string::npos;
}

void CommandServer::process_lines(Client& client) {
  using protocol::ErrorCode;
  std::size_t start = 0;
  while (!client.broken && client.pending_ticket == 0 && client.output.size() < options_.output_high_water) {
    const std::size_t newline = client.input.find('\n', start);
    if (client.discarding) {
      if (newline == std::string::npos) {
        start = client.input.size();
        break;
      }
      client.discarding = false;
      start = newline + 1;
      continue;
    }
    if (newline == std::string::npos) {
      // A partial line: wait for its end, unless it is already too long (or will never end).
      if (client.input.size() - start > options_.max_line_bytes) {
        counters_.requests++;
        respond(client, protocol::error_response(
                            std::nullopt, ErrorCode::kLineTooLong,
                            fmt::format("request line longer than {} bytes; discarded up to the next newline",
                                        options_.max_line_bytes)));
        client.discarding = true;
        start = client.input.size();
      } else if (client.eof) {
        start = client.input.size();  // the peer closed in the middle of a line: nothing to answer
      }
      break;
    }
    std::string_view line(client.input.data() + start, newline - start);
    start = newline + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;  // blank lines are ignored
    counters_.requests++;
    if (line.size() > options_.max_line_bytes) {
      respond(client, protocol::error_response(std::nullopt, ErrorCode::kLineTooLong,
                                               fmt::format("request line of {} bytes is longer than {} bytes",
                                                           line.size(), options_.max_line_bytes)));
      continue;
    }
    // Token bucket: refill by elapsed time, one token per request.
    const auto now = Clock::now();
    client.tokens =
        std::min(options_.request_burst,
                 client.tokens + options_.requests_per_second *
                                     std::chrono::duration<double>(now - client.refilled).count());
    client.refilled = now;
    if (client.tokens < 1.0) {
      counters_.rate_limited++;
      respond(client,
              protocol::error_response(std::nullopt, ErrorCode::kRateLimited,
                                       fmt::format("more than {} requests/s (burst {}): request dropped",
                                                   options_.requests_per_second, options_.request_burst)));
      continue;
    }
    client.tokens -= 1.0;
    const protocol::ParseResult parsed = protocol::parse_request(line, options_.limits);
    if (!parsed.request) {
      respond(client, protocol::error_response(parsed.id, parsed.error.code, parsed.error.message));
      continue;
    }
    const std::uint64_t ticket = next_ticket_++;
    std::optional<nlohmann::json> response;
    try {
      response = handler_.handle(ticket, *parsed.request);
    } catch (const std::exception& e) {
      response = protocol::error_response(parsed.id, ErrorCode::kInternal, e.what());
    }
    if (response) {
      respond(client, *response);
    } else {
      client.pending_ticket = ticket;
    }
  }
  client.input.erase(0, start);
}

void CommandServer::respond(Client& client, const nlohmann::json& response) {
  if (!response.value("ok", false)) counters_.errors++;
  if (client.output.empty()) client.progressed = Clock::now();
  client.output += protocol::to_line(response);
}

void CommandServer::deliver_ready() {
  ready_.clear();
  handler_.collect(ready_);
  for (auto& [ticket, response] : ready_) {
    for (auto& client : clients_) {
      if (client->pending_ticket == ticket) {
        client->pending_ticket = 0;
        respond(*client, response);
        process_lines(*client);  // lines that waited behind this request
        break;
      }
    }
    // A client that disconnected meanwhile simply does not get its answer.
  }
}

void CommandServer::flush_client(Client& client) {
  while (!client.broken && !client.output.empty()) {
    const ssize_t n =
        ::send(client.fd, client.output.data(), client.output.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      client.output.erase(0, static_cast<std::size_t>(n));
      client.progressed = Clock::now();
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n < 0 && errno == EINTR) continue;
    client.broken = true;
  }
}

}  // namespace stewart::daemon
