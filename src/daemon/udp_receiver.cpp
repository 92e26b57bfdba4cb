// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/udp_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "stewart/inputs/axis_format.hpp"
#include "stewart/inputs/dof_packet.hpp"
#include "stewart/inputs/json_datagram.hpp"

namespace stewart::daemon {
namespace {

using inputs::DecodeError;
using inputs::InputSample;
using inputs::PacketFormat;
using Clock = StreamGate::Clock;

constexpr unsigned kBatch = 32;             // datagrams per recvmmsg()
constexpr std::size_t kMaxDatagram = 2048;  // longer ones are refused as too long (MSG_TRUNC)
constexpr int kReceiverNice = 5;            // below the loop and the command server under a flood

std::string describe(const sockaddr* a) {
  char text[INET6_ADDRSTRLEN] = "?";
  if (a->sa_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(a);
    inet_ntop(AF_INET, &v4->sin_addr, text, sizeof(text));
    return fmt::format("{}:{}", text, ntohs(v4->sin_port));
  }
  if (a->sa_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(a);
    inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof(text));
    return fmt::format("[{}]:{}", text, ntohs(v6->sin6_port));
  }
  return "?";
}

inputs::DecodeResult decode(const inputs::UdpInputConfig& config,
                            std::span<const std::uint8_t> bytes) noexcept {
  switch (config.format) {
    case PacketFormat::kAxis:
      return inputs::decode_axis_packet(bytes, config.axis);
    case PacketFormat::kJson:
      return inputs::decode_json_datagram(bytes);
    case PacketFormat::kDof:
      return inputs::decode_dof_packet(bytes);
  }
  return {};
}

}  // namespace

Pose target_pose(const InputSample& sample, const PivotFrame& frame) noexcept {
  Pose pose;
  for (int i = 0; i < 6; ++i) pose[i] = sample.values[static_cast<std::size_t>(i)];
  if (sample.kind != InputSample::Kind::kAxisValues) return pose;
  FrameTarget target;  // axis order = pose order: surge = x ...
  if (!frame.to_absolute(pose, target)) return Pose::Constant(std::numeric_limits<double>::quiet_NaN());
  return target.pose;
}

struct UdpReceiver::Datagram {
  std::uint8_t bytes[kMaxDatagram];
  sockaddr_storage source;
  std::size_t length;
  bool truncated;
  alignas(cmsghdr) std::uint8_t control[CMSG_SPACE(sizeof(std::uint32_t))];  // SO_RXQ_OVFL
};

namespace {
/// The socket's running drop count carried by a datagram (SO_RXQ_OVFL), if the kernel attached one.
bool kernel_drop_count(msghdr& header, std::uint32_t& count) noexcept {
  for (cmsghdr* c = CMSG_FIRSTHDR(&header); c != nullptr; c = CMSG_NXTHDR(&header, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&count, CMSG_DATA(c), sizeof(count));
      return true;
    }
  }
  return false;
}
}  // namespace

UdpReceiver::UdpReceiver(const Context& context) : ctx_(context), gate_(context.stream_timeout) {
  tokens_ = ctx_.config->burst;
}

UdpReceiver::~UdpReceiver() {
  close();
}

void UdpReceiver::open() {
  const auto& c = *ctx_.config;
  sockaddr_storage address{};
  socklen_t length = 0;
  auto* v4 = reinterpret_cast<sockaddr_in*>(&address);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&address);
  if (inet_pton(AF_INET, c.bind.c_str(), &v4->sin_addr) == 1) {
    v4->sin_family = AF_INET;
    v4->sin_port = htons(c.port);
    length = sizeof(sockaddr_in);
  } else if (inet_pton(AF_INET6, c.bind.c_str(), &v6->sin6_addr) == 1) {
    v6->sin6_family = AF_INET6;
    v6->sin6_port = htons(c.port);
    length = sizeof(sockaddr_in6);
  } else {
    throw std::runtime_error(fmt::format("UDP input: bind address '{}' is not an IP address", c.bind));
  }
  const std::string where = fmt::format("UDP input {}:{}", c.bind, c.port);
  fd_ = ::socket(address.ss_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    throw std::runtime_error(
        fmt::format("{}: socket: {} (systemd: RestrictAddressFamilies must allow AF_INET/"
                    "AF_INET6)",
                    where, std::strerror(errno)));
  }
  if (address.ss_family == AF_INET6) {
    const int off = 0;  // "::" takes IPv4 senders too (their sources appear IPv4-mapped)
    ::setsockopt(fd_, IPPROTO_IPV6, IPV6_V6ONLY, &off, sizeof(off));
  }
  const int buffer = c.receive_buffer_kib * 1024;
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof(buffer)) != 0) {
    spdlog::warn("{}: SO_RCVBUF {} KiB: {}", where, c.receive_buffer_kib, std::strerror(errno));
  }
  const int on = 1;  // each datagram carries the count of those the full buffer made the kernel drop
  if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) != 0) {
    spdlog::warn("{}: SO_RXQ_OVFL: {} (kernel buffer drops will not be counted)", where,
                 std::strerror(errno));
  }
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), length) != 0) {
    const int err = errno;
    close();
    throw std::runtime_error(fmt::format("{}: bind: {}", where, std::strerror(err)));
  }
  port_ = c.port;
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw std::runtime_error(fmt::format("{}: eventfd: {}", where, std::strerror(errno)));
}

void UdpReceiver::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
  fd_ = wake_fd_ = -1;
}

void UdpReceiver::request_stop() noexcept {
  stop_.store(true);
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd_, &one, sizeof(one));
  }
}

void UdpReceiver::run() {
  // A flood must not take CPU time from the loop: this thread runs at a lower priority (nice).
  const int nice_now = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), std::min(19, nice_now + kReceiverNice));
  std::vector<Datagram> batch(kBatch);
  std::vector<mmsghdr> headers(kBatch);
  std::vector<iovec> vectors(kBatch);
  while (!stop_.load()) {
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    const int n = ::poll(fds, 2, 200);
    if (n < 0 && errno != EINTR) {
      spdlog::error("UDP input: poll failed: {}", std::strerror(errno));
      return;
    }
    if (n <= 0 || !(fds[0].revents & POLLIN)) continue;
    // Read until the socket is empty (or a stop is asked for).
    while (!stop_.load()) {
      for (unsigned i = 0; i < kBatch; ++i) {
        vectors[i] = {batch[i].bytes, kMaxDatagram};
        headers[i] = {};
        headers[i].msg_hdr.msg_iov = &vectors[i];
        headers[i].msg_hdr.msg_iovlen = 1;
        headers[i].msg_hdr.msg_name = &batch[i].source;
        headers[i].msg_hdr.msg_namelen = sizeof(sockaddr_storage);
        headers[i].msg_hdr.msg_control = batch[i].control;
        headers[i].msg_hdr.msg_controllen = sizeof(batch[i].control);
      }
      const int got = ::recvmmsg(fd_, headers.data(), kBatch, MSG_DONTWAIT, nullptr);
      if (got < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
          spdlog::warn("UDP input: recvmmsg: {}", std::strerror(errno));
        }
        break;
      }
      for (int i = 0; i < got; ++i) {
        const auto k = static_cast<std::size_t>(i);
        batch[k].length = headers[k].msg_len;
        batch[k].truncated = (headers[k].msg_hdr.msg_flags & MSG_TRUNC) != 0;
        if (headers[k].msg_hdr.msg_namelen == 0) batch[k].source.ss_family = AF_UNSPEC;
        std::uint32_t dropped = 0;
        if (kernel_drop_count(headers[k].msg_hdr, dropped)) counters_.kernel_dropped.store(dropped);
      }
      handle_batch(batch.data(), static_cast<unsigned>(got), Clock::now());
      if (static_cast<unsigned>(got) < kBatch) break;
    }
  }
}

bool UdpReceiver::allowed(const sockaddr* source) const noexcept {
  for (const auto& net : ctx_.config->allow) {
    if (net.contains(source)) return true;
  }
  return false;
}

bool UdpReceiver::take_token(Clock::time_point now) noexcept {
  const double elapsed = std::chrono::duration<double>(now - refilled_).count();
  refilled_ = now;
  tokens_ = std::min(ctx_.config->burst, tokens_ + ctx_.config->max_rate_hz * std::max(0.0, elapsed));
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

void UdpReceiver::note_malformed(DecodeError error, const sockaddr* source) {
  const auto k = static_cast<std::size_t>(error);
  if (k >= counters_.malformed.size()) return;
  counters_.malformed[k]++;
  if (!logged_[k]) {  // once per reason: the counters in `status` tell the rest
    logged_[k] = true;
    spdlog::warn("UDP input: packet from {} refused: {} (format {}; further ones are only counted)",
                 describe(source), inputs::to_string(error), inputs::to_string(ctx_.config->format));
  }
}

void UdpReceiver::handle_batch(Datagram* batch, unsigned count, Clock::time_point now) {
  const InputSample* latest = nullptr;  // the newest valid target of this batch
  const sockaddr* latest_source = nullptr;
  InputSample decoded[kBatch];
  const bool dof = ctx_.config->format == PacketFormat::kDof;
  const bool json = ctx_.config->format == PacketFormat::kJson;
  for (unsigned i = 0; i < count; ++i) {
    Datagram& d = batch[i];
    const auto* source = reinterpret_cast<const sockaddr*>(&d.source);
    counters_.received++;
    if (!allowed(source)) {
      counters_.dropped_source++;
      continue;
    }
    if (!take_token(now)) {
      counters_.rate_limited++;
      continue;
    }
    if (d.truncated) {
      note_malformed(DecodeError::kTooLong, source);
      continue;
    }
    const inputs::DecodeResult r = decode(*ctx_.config, std::span<const std::uint8_t>(d.bytes, d.length));
    if (!r.ok()) {
      note_malformed(r.error, source);
      continue;
    }
    if (r.sample.kind == InputSample::Kind::kEngage || r.sample.kind == InputSample::Kind::kPark) {
      request_action(r.sample.kind);
      continue;
    }
    if (!gate_.same_stream(now)) have_sequence_ = false;  // a new stream counts afresh
    if (dof) {
      // Serial number arithmetic (RFC 1982): "after" means less than half the range ahead.
      if (have_sequence_ && static_cast<std::int32_t>(r.sample.sequence - last_sequence_) <= 0) {
        counters_.out_of_order++;
        continue;
      }
      have_sequence_ = true;
      last_sequence_ = r.sample.sequence;
    }
    if (json && latest != nullptr && r.sample.time <= latest->time) {
      counters_.out_of_order++;
      continue;
    }
    decoded[i] = r.sample;
    if (latest != nullptr) counters_.superseded++;
    latest = &decoded[i];
    latest_source = source;
  }
  if (latest != nullptr) hand_over(*latest, latest_source, now);
}

void UdpReceiver::request_action(InputSample::Kind kind) {
  if (!ctx_.config->engage_park) {
    counters_.actions_refused++;
    return;
  }
  // The controller's engage (enable if needed, move to neutral) and park (move to the park pose at the
  // reduced limits, then disable).
  LoopCommand command;
  command.kind = kind == InputSample::Kind::kEngage ? LoopCommand::Kind::kEngage : LoopCommand::Kind::kPark;
  command.ticket = 0;  // nobody waits for an answer; `status` shows the outcome
  if (!ctx_.queue->try_push(command)) {
    counters_.queue_full++;
    return;
  }
  (kind == InputSample::Kind::kEngage ? counters_.engage : counters_.park)++;
}

void UdpReceiver::hand_over(const InputSample& sample, const sockaddr* source, Clock::time_point now) {
  using protocol::ErrorCode;
  // Targets without a sender time are timed by their arrival [s since the receiver started].
  const double t = sample.has_time ? sample.time : std::chrono::duration<double>(now - started_).count();
  const Telemetry telemetry = ctx_.telemetry->load();
  if (const auto refused = gate_.check(telemetry, t, now, ctx_.mode)) {
    switch (refused->code) {
      case ErrorCode::kStreamOrder:
        counters_.out_of_order++;
        break;
      case ErrorCode::kBadState:
        counters_.not_at_rest++;
        break;
      default:
        counters_.not_enabled++;
        break;
    }
    return;
  }
  const auto checked =
      ctx_.planner->validate_sample(planner::StreamSample{t, target_pose(sample, *ctx_.frame)}, ctx_.mode);
  if (!checked.ok()) {
    if (counters_.outside_workspace++ == 0) spdlog::warn("UDP input: target refused: {}", checked.reason);
    return;
  }
  LoopCommand command;
  command.kind = LoopCommand::Kind::kStreamSample;
  command.sample = checked.value;
  if (!ctx_.queue->try_push(command)) {
    counters_.queue_full++;
    return;
  }
  gate_.accepted(t, now);
  counters_.accepted++;
  if (checked.value.clipped()) counters_.clipped++;
  counters_.last_target_ns.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
  counters_.last_source_v4.store(
      source->sa_family == AF_INET ? reinterpret_cast<const sockaddr_in*>(source)->sin_addr.s_addr : 0);
  // Rate over windows of about one second.
  ++window_count_;
  const double window = std::chrono::duration<double>(now - window_start_).count();
  if (window >= 1.0) {
    counters_.rate_hz.store(static_cast<double>(window_count_) / window);
    window_count_ = 0;
    window_start_ = now;
  }
}

}  // namespace stewart::daemon
