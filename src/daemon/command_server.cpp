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

std::runtime_error socket_error(const std::string& path, const std::string& what, int err) {
  return std::runtime_error(fmt::format("command socket {}: {}: {}", path, what, std::strerror(err)));
}

sockaddr_un make_address(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    throw std::runtime_error(fmt::format("command socket path '{}' is empty or longer than {} bytes", path,
                                         sizeof(address.sun_path) - 1));
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

}  // namespace

struct CommandServer::Client {
  int fd = -1;
  std::uint64_t id = 0;
  std::string input;
  std::string output;
  bool discarding = false;         // inside an over-long line: drop bytes up to the next newline
  std::uint64_t pending_ticket = 0;  // a request awaiting the loop's answer: later lines wait
  double tokens = 0.0;
  Clock::time_point refilled = Clock::now();
  bool closing = false;            // peer closed its side: flush, then close
};

CommandServer::CommandServer(ServerOptions options, RequestHandler& handler)
    : options_(std::move(options)), handler_(handler) {}

CommandServer::~CommandServer() { close(); }

void CommandServer::open() {
  const sockaddr_un address = make_address(options_.socket_path);
  struct stat info {};
  if (lstat(options_.socket_path.c_str(), &info) == 0) {
    if (!S_ISSOCK(info.st_mode)) {
      throw std::runtime_error(
          fmt::format("command socket {}: the path exists and is not a socket; refusing to replace it",
                      options_.socket_path));
    }
    // A socket file exists: if somebody answers, another daemon is running; otherwise it is stale.
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe >= 0) {
      const bool alive = ::connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
      ::close(probe);
      if (alive) {
        throw std::runtime_error(fmt::format(
            "command socket {}: another stewartd is already listening there", options_.socket_path));
      }
    }
    ::unlink(options_.socket_path.c_str());
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw socket_error(options_.socket_path, "socket(AF_UNIX)", errno);
  // Bind with a restrictive umask so that the file never exists with wider permissions than asked.
  const mode_t old_mask = ::umask(0177);
  const int bound = ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int bind_errno = errno;
  ::umask(old_mask);
  if (bound != 0) {
    const int err = bind_errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw socket_error(options_.socket_path, "bind (does the directory exist and is it writable?)", err);
  }
  if (::chmod(options_.socket_path.c_str(), options_.socket_mode) != 0) {
    throw socket_error(options_.socket_path, fmt::format("chmod {:04o}", options_.socket_mode), errno);
  }
  if (::listen(listen_fd_, 16) != 0) throw socket_error(options_.socket_path, "listen", errno);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw socket_error(options_.socket_path, "eventfd", errno);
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
  while (!stop_.load()) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_fd_, POLLIN, 0});
    for (const auto& client : clients_) {
      short events = client->closing ? 0 : POLLIN;
      if (!client->output.empty()) events = static_cast<short>(events | POLLOUT);
      fds.push_back({client->fd, events, 0});
    }
    // While the loop owes answers, look every millisecond; otherwise sleep until something happens.
    const int timeout_ms = handler_.has_pending() ? 1 : 200;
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
        client.closing = true;
        client.output.clear();
        continue;
      }
      if ((revents & (POLLIN | POLLHUP)) && !client.closing) {
        if (!read_client(client)) client.closing = true;
      }
    }
    deliver_ready();
    for (auto& client : clients_) process_lines(*client);
    deliver_ready();
    for (auto& client : clients_) {
      if (!flush_client(*client)) {
        client->closing = true;
        client->output.clear();
      }
    }
    // Close clients that hung up once nothing more is owed to them.
    const auto before = clients_.size();
    clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                  [](const std::unique_ptr<Client>& c) {
                                    const bool done = c->closing && c->output.empty() && c->pending_ticket == 0;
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
    client->id = next_client_id_++;
    client->tokens = options_.request_burst;
    clients_.push_back(std::move(client));
    counters_.clients_accepted++;
    counters_.clients_connected = static_cast<std::uint32_t>(clients_.size());
    spdlog::debug("command server: client {} connected", clients_.back()->id);
  }
}

bool CommandServer::read_client(Client& client) {
  char buffer[16384];
  for (;;) {
    // Do not buffer without bound while the client's earlier request waits for the loop.
    if (client.input.size() > options_.max_line_bytes * 64) return true;
    const ssize_t n = ::recv(client.fd, buffer, sizeof(buffer), 0);
    if (n > 0) {
      client.input.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return false;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
    if (errno == EINTR) continue;
    return false;
  }
}

void CommandServer::process_lines(Client& client) {
  using protocol::ErrorCode;
  std::size_t start = 0;
  while (client.pending_ticket == 0) {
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
      if (client.input.size() - start > options_.max_line_bytes) {
        counters_.requests++;
        respond(client, protocol::error_response(
                            std::nullopt, ErrorCode::kLineTooLong,
                            fmt::format("request line longer than {} bytes; discarded up to the next newline",
                                        options_.max_line_bytes)));
        client.discarding = true;
        start = client.input.size();
      }
      break;
    }
    std::string_view line(client.input.data() + start, newline - start);
    start = newline + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;  // blank lines are ignored
    counters_.requests++;
    if (line.size() > options_.max_line_bytes) {
      respond(client, protocol::error_response(
                          std::nullopt, ErrorCode::kLineTooLong,
                          fmt::format("request line of {} bytes is longer than {} bytes", line.size(),
                                      options_.max_line_bytes)));
      continue;
    }
    // Token bucket: refill by elapsed time, one token per request.
    const auto now = Clock::now();
    client.tokens = std::min(options_.request_burst,
                             client.tokens + options_.requests_per_second *
                                                 std::chrono::duration<double>(now - client.refilled).count());
    client.refilled = now;
    if (client.tokens < 1.0) {
      counters_.rate_limited++;
      respond(client, protocol::error_response(
                          std::nullopt, ErrorCode::kRateLimited,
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
  client.output += protocol::to_line(response);
  if (client.output.size() > options_.max_output_bytes) {
    spdlog::warn("command server: client {} does not read its responses ({} bytes queued): disconnected",
                 client.id, client.output.size());
    counters_.clients_dropped++;
    client.output.clear();
    client.input.clear();
    client.closing = true;
    client.pending_ticket = 0;
  }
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

bool CommandServer::flush_client(Client& client) {
  while (!client.output.empty()) {
    const ssize_t n = ::send(client.fd, client.output.data(), client.output.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      client.output.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0 && errno == EINTR) continue;
    return false;
  }
  return true;
}

}  // namespace stewart::daemon
