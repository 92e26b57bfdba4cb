// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// SocketCAN backend: one raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to a named interface, can0
// on the rig and vcan0 in tests. Classic CAN frames only.
//
// Set-up (constructor, set_filters) may throw SocketCanError with a message that says what is wrong and
// how to fix it: kernel without CAN (CONFIG_CAN / can-raw module missing), interface missing, not a CAN
// interface, interface down. The cycle calls (send, receive, state, counters) are noexcept, never
// allocate and report failures as std::error_code.
//
// Bus state: the socket subscribes to the controller's error frames (CAN_RAW_ERR_FILTER) and derives
// the ISO 11898 state and error counters from them as they are received. vcan has no controller and so
// stays error-active.

#include <atomic>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/can/can_bus.hpp"

namespace stewart::can {

class SocketCanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One acceptance filter: a frame passes when (frame.id & mask) == (id & mask) and its format
/// (standard / extended) matches; `invert` passes the frames that do not match instead.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  bool invert = false;
};

struct SocketCanOptions {
  std::vector<CanFilter> filters;     ///< empty: receive every frame
  bool receive_error_frames = false;  ///< hand error frames to receive() callers (they always update state())
  bool receive_own_frames = false;    ///< CAN_RAW_RECV_OWN_MSGS: see our own transmissions too
  int send_buffer_bytes = 0;          ///< SO_SNDBUF; 0 keeps the kernel default
};

class SocketCanBus final : public CanBus {
 public:
  /// Set-up: opens and binds the socket. Throws SocketCanError (see the file comment).
  explicit SocketCanBus(std::string interface, SocketCanOptions options = {});
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Returns "" when `interface` can be opened here, otherwise the reason (the message the constructor
  /// would throw). Set-up: allocates. Used by tests to skip with the reason.
  static std::string probe(const std::string& interface);

  /// Replaces the acceptance filters (empty: all frames). Set-up, not RT: throws SocketCanError.
  void set_filters(std::span<const CanFilter> filters);

  /// RT-safe: one non-blocking write. Errors: no_buffer_space when the interface queue or the socket
  /// buffer is full (ENOBUFS / EAGAIN: the frame was not sent), network_down when the interface went
  /// down or the controller is bus-off, invalid_argument for dlc > 8 or an id out of range, otherwise
  /// the errno. Error frames (frame.error) are passed to the kernel as such (vcan accepts them: that is
  /// how tests inject controller errors).
  std::error_code send(const CanFrame& frame) noexcept override;

  /// RT-safe with a past deadline (one non-blocking read); otherwise waits in ppoll until a frame
  /// arrives or the deadline passes (timed_out). When nothing arrived, the interface flags are checked
  /// (one ioctl) so that a downed interface reports network_down instead of timed_out. Error frames
  /// update state() and counters and are only returned when options.receive_error_frames is set.
  std::error_code receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept override;

  /// RT-safe: the state the last received error frame announced (kErrorActive until one arrives;
  /// receiving a data frame while bus-off means the controller restarted).
  BusState state() const noexcept override { return state_.load(std::memory_order_relaxed); }
  /// RT-safe snapshot; tec/rec as carried by the last error frame with CAN_ERR_CNT.
  BusCounters counters() const noexcept override;
  /// The interface name. RT-safe.
  const char* name() const noexcept override { return interface_.c_str(); }

  /// The socket, for callers that multiplex it with other descriptors. Owned by this object.
  int fd() const noexcept { return fd_; }

 private:
  void account_error_frame(const CanFrame& frame) noexcept;
  bool interface_up() const noexcept;

  std::string interface_;
  bool deliver_errors_;
  int fd_ = -1;
  std::atomic<BusState> state_{BusState::kErrorActive};
  std::atomic<std::uint64_t> tx_frames_{0}, rx_frames_{0}, tx_errors_{0}, rx_errors_{0};
  std::atomic<std::uint16_t> tec_{0}, rec_{0};
};

}  // namespace stewart::can
