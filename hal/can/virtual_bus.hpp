// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The in-process virtual CAN bus: several endpoints on one bus, each an implementation of CanBus.
// Every frame one endpoint sends is received by all the others (not by itself, like SocketCAN's
// default). Used by the CANopen tests and by the simulated drives when no kernel CAN exists.
//
// Threads: any endpoint may be used from its own thread; send/receive never lock and never allocate
// (each endpoint has a fixed-capacity receive ring; a full ring drops the frame for that endpoint and
// counts an overflow). receive() sleeps on an eventfd until a frame arrives or the deadline passes.
// Order: each receiver sees the frames of one sender in send order; frames of two senders sending at the
// same instant may interleave differently at different receivers (there is no arbitration).
//
// Fault injection: bus-wide (faults(): every frame) and per sender (Endpoint::tx_faults()): drop the
// n-th frame, drop or delay frames by id/mask; per endpoint: forced error-warning / error-passive /
// bus-off with manual or timed recovery. Lifetime: the bus owns its endpoints; it must outlive every user.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "hal/can/bounded_queue.hpp"
#include "hal/can/can_bus.hpp"
#include "hal/can/fault_injector.hpp"

namespace stewart::can {

struct VirtualEndpointOptions {
  std::size_t rx_capacity = 1024;     ///< frames queued for this endpoint before it overflows
  std::size_t delayed_capacity = 64;  ///< frames held back by delay faults for this endpoint
  /// Deliver SocketCAN-style error frames to this endpoint when its injected state changes (as a raw
  /// socket with CAN_RAW_ERR_FILTER set would see them).
  bool receive_error_frames = false;
};

class VirtualBus {
 public:
  static constexpr std::size_t kMaxEndpoints = 64;
  class Endpoint;

  /// Set-up. `name` prefixes the endpoint names ("virtual" -> "virtual:0", "virtual:1", ...).
  explicit VirtualBus(std::string name = "virtual");
  ~VirtualBus();
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  /// Set-up (allocates, may throw std::length_error beyond kMaxEndpoints). Safe while other endpoints
  /// are sending. An empty `name` gives "<bus>:<index>". The returned endpoint lives as long as the bus.
  Endpoint& add_endpoint(std::string name = {}, const VirtualEndpointOptions& options = {});

  /// Bus-wide fault injection: judged for every frame any endpoint sends (after the sender's own).
  FaultInjector& faults() noexcept { return faults_; }

  /// Frames that reached the bus (sent by a node that was not bus-off and not dropped). RT-safe.
  std::uint64_t frames_on_bus() const noexcept { return frames_on_bus_.load(std::memory_order_relaxed); }
  /// Endpoints added so far. RT-safe.
  std::size_t endpoint_count() const noexcept { return count_.load(std::memory_order_acquire); }
  /// The bus name given at construction. RT-safe (no copy).
  const std::string& name() const noexcept { return name_; }

 private:
  friend class Endpoint;
  void deliver(const Endpoint& sender, const CanFrame& frame, std::int64_t due_ns) noexcept;

  std::string name_;
  FaultInjector faults_;
  std::mutex add_mutex_;  // serialises add_endpoint only; never taken by send/receive
  std::array<std::unique_ptr<Endpoint>, kMaxEndpoints> endpoints_{};
  std::atomic<std::size_t> count_{0};
  std::atomic<std::uint64_t> frames_on_bus_{0};
};

class VirtualBus::Endpoint final : public CanBus {
 public:
  ~Endpoint() override;
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  /// RT-safe: no allocation, no lock, never blocks. Hands the frame to every other endpoint. Errors:
  /// network_down while this endpoint is bus-off, invalid_argument for dlc > 8, an id out of range or
  /// an error frame (those come from a controller, see inject_state()).
  /// A frame dropped by fault injection still returns success (the sender cannot tell) and counts
  /// as a tx error.
  std::error_code send(const CanFrame& frame) noexcept override;

  /// RT-safe when `deadline` is now or past (no wait); otherwise sleeps on an eventfd until a frame
  /// arrives or the deadline passes (timed_out). Returns network_down while this endpoint is bus-off.
  std::error_code receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept override;

  /// RT-safe. Applies a timed recovery from an injected state when its hold time has passed.
  BusState state() const noexcept override;
  /// RT-safe snapshot. rx_errors includes receive-ring overflows; tec/rec follow the injected state.
  BusCounters counters() const noexcept override;
  /// RT-safe (no copy).
  const char* name() const noexcept override { return name_.c_str(); }

  /// Fault injection on the frames this endpoint sends. Thread-safe; see FaultInjector for which calls
  /// are set-up (may throw) and which are RT-safe.
  FaultInjector& tx_faults() noexcept { return tx_faults_; }

  /// Forces this endpoint's controller into `state` (error-warning, error-passive, bus-off, or
  /// error-active to recover). With `hold` > 0 it returns to error-active by itself after `hold`
  /// (like the kernel's restart-ms for bus-off); with hold = 0 it stays until recover(). While
  /// bus-off the endpoint neither sends nor receives (frames arriving meanwhile are lost). Not RT
  /// (test / simulation control), but lock-free and allocation-free.
  void inject_state(BusState state, std::chrono::milliseconds hold = std::chrono::milliseconds{0}) noexcept;
  /// Returns to error-active with zeroed error counters (emits a "restarted" error frame if enabled).
  void recover() noexcept { inject_state(BusState::kErrorActive); }

  /// Frames lost because this endpoint's receive ring (or its delayed-frame store) was full.
  std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }
  /// Frames waiting to be received (approximate under concurrency). RT-safe.
  std::size_t pending() const noexcept;

 private:
  friend class VirtualBus;
  Endpoint(VirtualBus& bus, std::string name, const VirtualEndpointOptions& options);

  struct Delayed {
    std::atomic<std::uint8_t> state{0};  // 0 free, 1 being written, 2 ready, 3 being read
    std::atomic<std::int64_t> due_ns{0};  // atomic: scanned while a sender may refill the slot
    CanFrame frame;
  };

  /// Sender side (any thread): queue a frame, or a delayed frame due at `due_ns` (0 = now).
  void enqueue(const CanFrame& frame, std::int64_t due_ns) noexcept;
  /// Consumer side: pops a due frame; sets `next_due_ns` to the earliest pending delayed frame (or max).
  bool pop(CanFrame& frame, std::int64_t now_ns, std::int64_t& next_due_ns) noexcept;
  void wake() noexcept;
  /// Applies a timed recovery; returns the current state.
  BusState refresh_state(std::int64_t now_ns) noexcept;
  BusState current_state() noexcept;  ///< refresh_state() that reads the clock only when it matters
  std::error_code received() noexcept;  ///< bookkeeping after a frame was taken
  void set_state(BusState state) noexcept;

  VirtualBus& bus_;
  std::string name_;
  bool receive_error_frames_;
  BoundedQueue<CanFrame> rx_;
  std::unique_ptr<Delayed[]> delayed_;
  std::size_t delayed_capacity_;
  std::atomic<std::size_t> delayed_count_{0};
  int event_fd_ = -1;
  std::atomic<int> waiters_{0};
  FaultInjector tx_faults_;

  std::atomic<BusState> state_{BusState::kErrorActive};
  std::atomic<std::int64_t> recover_at_ns_{0};  ///< 0 = no timed recovery pending

  std::atomic<std::uint64_t> tx_frames_{0}, rx_frames_{0}, tx_errors_{0}, rx_errors_{0};
  std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace stewart::can
