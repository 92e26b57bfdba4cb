// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "hal/can/can_error.hpp"

namespace stewart::can {
namespace {

std::string errno_text(int err) { return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")"; }

std::string no_can_message(const std::string& iface, int err) {
  return "SocketCAN: cannot open a raw CAN socket for '" + iface + "': " + errno_text(err) +
         ". The running kernel has no CAN support (it needs CONFIG_CAN and CONFIG_CAN_RAW, plus "
         "CONFIG_CAN_VCAN for vcan0). On a kernel with CAN modules: `sudo modprobe can-raw vcan`. On a kernel "
         "built without CAN (like these build machines) run the SocketCAN tests in the throwaway VM: "
         "tools/vcan-vm/run-vcan-tests.sh --build-dir build";
}

std::string setup_hint(const std::string& iface) {
  if (iface.rfind("vcan", 0) == 0) {
    return "sudo ip link add dev " + iface + " type vcan && sudo ip link set up " + iface;
  }
  return "sudo ip link set " + iface + " up type can bitrate 1000000";
}

class Fd {  // closes on scope exit unless released
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Opens and binds the socket or returns the reason why not (empty `why` means success).
int open_socket(const std::string& iface, std::string& why) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    why = "SocketCAN: interface name '" + iface + "' must be 1.." + std::to_string(IFNAMSIZ - 1) + " characters";
    return -1;
  }
  Fd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT || err == EINVAL) {
      why = no_can_message(iface, err);
    } else {
      why = "SocketCAN: socket(PF_CAN, SOCK_RAW, CAN_RAW) for '" + iface + "' failed: " + errno_text(err);
    }
    return -1;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    if (err == ENODEV) {
      why = "SocketCAN: interface '" + iface + "' does not exist (see `ip link show`); create or bring it up with: " +
            setup_hint(iface);
    } else {
      why = "SocketCAN: cannot look up interface '" + iface + "': " + errno_text(err);
    }
    return -1;
  }
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd.get(), SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    why = "SocketCAN: interface '" + iface + "' is not a CAN interface (link type " +
          std::to_string(ifr.ifr_hwaddr.sa_family) + ", CAN is " + std::to_string(ARPHRD_CAN) + ")";
    return -1;
  }
  if (::ioctl(fd.get(), SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    why = "SocketCAN: interface '" + iface + "' is down; bring it up with: " +
          (iface.rfind("vcan", 0) == 0 ? "sudo ip link set up " + iface : setup_hint(iface));
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    why = "SocketCAN: bind to '" + iface + "' failed: " + errno_text(errno);
    return -1;
  }
  return fd.release();
}

void set_option(int fd, int level, int name, const void* value, socklen_t size, const std::string& iface,
                const char* what) {
  if (::setsockopt(fd, level, name, value, size) < 0) {
    throw SocketCanError("SocketCAN: setting " + std::string(what) + " on '" + iface + "' failed: " + errno_text(errno));
  }
}

bool frame_valid(const CanFrame& f) noexcept {
  if (f.dlc > 8) return false;
  if (f.error) return f.id <= CAN_ERR_MASK;
  return f.extended ? f.id <= CAN_EFF_MASK : f.id <= CAN_SFF_MASK;
}

}  // namespace

SocketCanBus::SocketCanBus(std::string interface, SocketCanOptions options)
    : interface_(std::move(interface)), deliver_errors_(options.receive_error_frames) {
  std::string why;
  fd_ = open_socket(interface_, why);
  if (fd_ < 0) throw SocketCanError(why);
  try {
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    set_option(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, interface_, "CAN_RAW_ERR_FILTER");
    const int own = options.receive_own_frames ? 1 : 0;
    set_option(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, interface_, "CAN_RAW_RECV_OWN_MSGS");
    if (options.send_buffer_bytes > 0) {
      set_option(fd_, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes, sizeof options.send_buffer_bytes, interface_,
                 "SO_SNDBUF");
    }
    if (!options.filters.empty()) set_filters(options.filters);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SocketCanBus::probe(const std::string& interface) {
  std::string why;
  const int fd = open_socket(interface, why);
  if (fd >= 0) ::close(fd);
  return why;
}

void SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  std::vector<can_filter> raw;
  raw.reserve(filters.size());
  for (const CanFilter& f : filters) {
    const std::uint32_t limit = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    if (f.id > limit || f.mask > limit) {
      throw SocketCanError("SocketCAN: filter id 0x" + std::to_string(f.id) + " / mask 0x" + std::to_string(f.mask) +
                           " on '" + interface_ + "' exceeds the " + (f.extended ? "29" : "11") + "-bit range");
    }
    can_filter k{};
    // Match the frame format too (CAN_EFF_FLAG in both id and mask) and never match RTR specially.
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    k.can_mask = f.mask | CAN_EFF_FLAG;
    if (f.invert) k.can_id |= CAN_INV_FILTER;
    raw.push_back(k);
  }
  // An empty list means "everything": one filter with a zero mask.
  if (raw.empty()) raw.push_back(can_filter{0, 0});
  set_option(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(), static_cast<socklen_t>(raw.size() * sizeof(can_filter)),
             interface_, "CAN_RAW_FILTER");
}

std::error_code SocketCanBus::send(const CanFrame& frame) noexcept {
  if (!frame_valid(frame)) {
    tx_errors_.fetch_add(1, std::memory_order_relaxed);
    return std::make_error_code(std::errc::invalid_argument);
  }
  can_frame raw{};
  raw.can_id = frame.id;
  if (frame.error) {
    raw.can_id |= CAN_ERR_FLAG;
  } else {
    if (frame.extended) raw.can_id |= CAN_EFF_FLAG;
    if (frame.rtr) raw.can_id |= CAN_RTR_FLAG;
  }
  raw.len = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), 8);
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    tx_frames_.fetch_add(1, std::memory_order_relaxed);
    return {};
  }
  tx_errors_.fetch_add(1, std::memory_order_relaxed);
  if (n >= 0) return std::make_error_code(std::errc::io_error);  // short write: cannot happen on CAN_RAW
  const int err = errno;
  if (err == ENOBUFS || err == EAGAIN) return std::make_error_code(std::errc::no_buffer_space);
  if (err == ENETDOWN) return std::make_error_code(std::errc::network_down);
  return {err, std::system_category()};
}

void SocketCanBus::account_error_frame(const CanFrame& frame) noexcept {
  rx_errors_.fetch_add(1, std::memory_order_relaxed);
  const ErrorFrameInfo info = decode_error_frame(frame);
  if (info.has_counters) {
    tec_.store(info.tec, std::memory_order_relaxed);
    rec_.store(info.rec, std::memory_order_relaxed);
  }
  if (info.state_changed) state_.store(info.state, std::memory_order_relaxed);
}

std::error_code SocketCanBus::receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept {
  for (;;) {
    can_frame raw{};
    const ssize_t n = ::recv(fd_, &raw, sizeof raw, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      CanFrame f;
      f.error = (raw.can_id & CAN_ERR_FLAG) != 0U;
      f.extended = !f.error && (raw.can_id & CAN_EFF_FLAG) != 0U;
      f.rtr = !f.error && (raw.can_id & CAN_RTR_FLAG) != 0U;
      f.id = raw.can_id & (f.error ? CAN_ERR_MASK : f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      f.dlc = raw.len > 8 ? 8 : raw.len;
      std::memcpy(f.data.data(), raw.data, 8);
      if (f.error) {
        account_error_frame(f);
        if (!deliver_errors_) continue;
      } else {
        rx_frames_.fetch_add(1, std::memory_order_relaxed);
        // Traffic flows again: a bus-off that the controller left without a "restarted" frame is over.
        if (state_.load(std::memory_order_relaxed) == BusState::kBusOff) {
          state_.store(BusState::kErrorActive, std::memory_order_relaxed);
        }
      }
      frame = f;
      return {};
    }
    if (n >= 0) {  // a CAN FD or otherwise unexpected size: not for this classic-CAN socket
      rx_errors_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err != EAGAIN) {
      rx_errors_.fetch_add(1, std::memory_order_relaxed);
      if (err == ENETDOWN) return std::make_error_code(std::errc::network_down);
      return {err, std::system_category()};
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      // The kernel reports a downed interface once, to whichever call comes first (often a send):
      // look at the flags so that a receiver does not mistake it for silence.
      if (!interface_up()) return std::make_error_code(std::errc::network_down);
      return std::make_error_code(std::errc::timed_out);
    }
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
    const timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::ppoll(&pfd, 1, &ts, nullptr);
    if (r < 0 && errno != EINTR) return {errno, std::system_category()};
    if (r > 0 && (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (pfd.revents & POLLIN) == 0) {
      // Interface gone or down: report it instead of spinning.
      return std::make_error_code(std::errc::network_down);
    }
  }
}

bool SocketCanBus::interface_up() const noexcept {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_.c_str(), std::min(interface_.size() + 1, sizeof ifr.ifr_name));
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) < 0) return false;  // gone (ENODEV)
  return (ifr.ifr_flags & IFF_UP) != 0;
}

BusCounters SocketCanBus::counters() const noexcept {
  BusCounters c;
  c.tx_frames = tx_frames_.load(std::memory_order_relaxed);
  c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  c.tx_errors = tx_errors_.load(std::memory_order_relaxed);
  c.rx_errors = rx_errors_.load(std::memory_order_relaxed);
  c.tec = tec_.load(std::memory_order_relaxed);
  c.rec = rec_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace stewart::can
