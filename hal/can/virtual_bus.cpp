// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/virtual_bus.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "hal/can/can_error.hpp"

namespace stewart::can {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

std::int64_t to_ns(std::chrono::steady_clock::time_point t) noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
std::int64_t now_ns() noexcept { return to_ns(std::chrono::steady_clock::now()); }

// Error counters a controller typically shows in each state (ISO 11898-1 thresholds).
std::uint16_t tec_of(BusState s) noexcept {
  switch (s) {
    case BusState::kErrorWarning: return 96;
    case BusState::kErrorPassive: return 128;
    case BusState::kBusOff: return 256;
    default: return 0;
  }
}

bool frame_valid(const CanFrame& f) noexcept {
  if (f.dlc > 8) return false;
  return f.extended ? f.id <= 0x1FFFFFFFU : f.id <= 0x7FFU;
}

}  // namespace

// ---------------------------------------------------------------------------------------------- bus

VirtualBus::VirtualBus(std::string name) : name_(std::move(name)) {}

VirtualBus::~VirtualBus() = default;

VirtualBus::Endpoint& VirtualBus::add_endpoint(std::string name, const VirtualEndpointOptions& options) {
  const std::lock_guard lock(add_mutex_);
  const std::size_t index = count_.load(std::memory_order_relaxed);
  if (index >= kMaxEndpoints) {
    throw std::length_error("VirtualBus '" + name_ + "': at most " + std::to_string(kMaxEndpoints) +
                            " endpoints per bus");
  }
  if (name.empty()) name = name_ + ":" + std::to_string(index);
  endpoints_[index].reset(new Endpoint(*this, std::move(name), options));
  count_.store(index + 1, std::memory_order_release);  // publishes the endpoint to senders
  return *endpoints_[index];
}

void VirtualBus::deliver(const Endpoint& sender, const CanFrame& frame, std::int64_t due_ns) noexcept {
  frames_on_bus_.fetch_add(1, std::memory_order_relaxed);
  const std::size_t n = count_.load(std::memory_order_acquire);
  for (std::size_t i = 0; i < n; ++i) {
    Endpoint& receiver = *endpoints_[i];
    if (&receiver != &sender) receiver.enqueue(frame, due_ns);
  }
}

// ----------------------------------------------------------------------------------------- endpoint

VirtualBus::Endpoint::Endpoint(VirtualBus& bus, std::string name, const VirtualEndpointOptions& options)
    : bus_(bus),
      name_(std::move(name)),
      receive_error_frames_(options.receive_error_frames),
      rx_(options.rx_capacity),
      delayed_(std::make_unique<Delayed[]>(options.delayed_capacity)),
      delayed_capacity_(options.delayed_capacity) {
  event_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (event_fd_ < 0) {
    throw std::system_error(errno, std::generic_category(), "VirtualBus endpoint '" + name_ + "': eventfd");
  }
}

VirtualBus::Endpoint::~Endpoint() {
  if (event_fd_ >= 0) ::close(event_fd_);
}

std::error_code VirtualBus::Endpoint::send(const CanFrame& frame) noexcept {
  if (!frame_valid(frame) || frame.error) {
    tx_errors_.fetch_add(1, std::memory_order_relaxed);
    return std::make_error_code(std::errc::invalid_argument);
  }
  if (current_state() == BusState::kBusOff) {
    tx_errors_.fetch_add(1, std::memory_order_relaxed);
    return std::make_error_code(std::errc::network_down);
  }
  // The sender's own faults first, then the bus-wide ones; both see every frame (drop_nth counts).
  const FaultVerdict own = tx_faults_.judge(frame);
  const FaultVerdict wide = bus_.faults_.judge(frame);
  if (own.drop || wide.drop) {
    tx_errors_.fetch_add(1, std::memory_order_relaxed);
    return {};
  }
  const auto delay = own.delay > wide.delay ? own.delay : wide.delay;
  bus_.deliver(*this, frame, delay.count() > 0 ? now_ns() + delay.count() : 0);
  tx_frames_.fetch_add(1, std::memory_order_relaxed);
  return {};
}

void VirtualBus::Endpoint::enqueue(const CanFrame& frame, std::int64_t due_ns) noexcept {
  if (state_.load(std::memory_order_acquire) == BusState::kBusOff) {
    rx_errors_.fetch_add(1, std::memory_order_relaxed);  // a bus-off controller hears nothing
    return;
  }
  bool queued = false;
  if (due_ns == 0) {
    queued = rx_.try_push(frame);
  } else {
    for (std::size_t i = 0; i < delayed_capacity_ && !queued; ++i) {
      Delayed& slot = delayed_[i];
      std::uint8_t expected = 0;
      if (slot.state.compare_exchange_strong(expected, 1, std::memory_order_acquire)) {
        slot.frame = frame;
        slot.due_ns.store(due_ns, std::memory_order_relaxed);
        slot.state.store(2, std::memory_order_release);
        delayed_count_.fetch_add(1, std::memory_order_release);
        queued = true;
      }
    }
  }
  if (!queued) {
    overflows_.fetch_add(1, std::memory_order_relaxed);
    rx_errors_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  wake();
}

void VirtualBus::Endpoint::wake() noexcept {
  // Pairs with the fence in receive(): either the receiver sees the new frame on its re-check, or we
  // see it waiting and signal the eventfd.
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (waiters_.load(std::memory_order_relaxed) > 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(event_fd_, &one, sizeof one);  // EAGAIN: already signalled
  }
}

bool VirtualBus::Endpoint::pop(CanFrame& frame, std::int64_t now, std::int64_t& next_due_ns) noexcept {
  next_due_ns = kNever;
  if (delayed_count_.load(std::memory_order_acquire) > 0) {
    // A delayed frame that is due goes first (earliest due first); then the ring in FIFO order.
    std::size_t best = delayed_capacity_;
    std::int64_t best_due = kNever;
    for (std::size_t i = 0; i < delayed_capacity_; ++i) {
      const Delayed& slot = delayed_[i];
      if (slot.state.load(std::memory_order_acquire) != 2) continue;
      const std::int64_t due = slot.due_ns.load(std::memory_order_relaxed);
      if (due <= now && due < best_due) {
        best = i;
        best_due = due;
      } else if (due > now && due < next_due_ns) {
        next_due_ns = due;
      }
    }
    if (best < delayed_capacity_) {
      Delayed& slot = delayed_[best];
      std::uint8_t expected = 2;
      if (slot.state.compare_exchange_strong(expected, 3, std::memory_order_acquire)) {
        frame = slot.frame;
        slot.state.store(0, std::memory_order_release);
        delayed_count_.fetch_sub(1, std::memory_order_relaxed);
        return true;
      }
      next_due_ns = now;  // lost a race with another consumer: look again at once
    }
  }
  return rx_.try_pop(frame);
}

std::error_code VirtualBus::Endpoint::receive(CanFrame& frame,
                                              std::chrono::steady_clock::time_point deadline) noexcept {
  // Fast path, without reading the clock: no timed recovery, no delayed frame, a frame in the ring.
  if (recover_at_ns_.load(std::memory_order_acquire) == 0 &&
      delayed_count_.load(std::memory_order_acquire) == 0 &&
      state_.load(std::memory_order_acquire) != BusState::kBusOff && rx_.try_pop(frame)) {
    return received();
  }
  const std::int64_t deadline_ns = to_ns(deadline);
  for (;;) {
    const std::int64_t now = now_ns();
    if (refresh_state(now) == BusState::kBusOff) return std::make_error_code(std::errc::network_down);
    std::int64_t next_due = kNever;
    if (pop(frame, now, next_due)) break;
    if (now >= deadline_ns) return std::make_error_code(std::errc::timed_out);

    waiters_.fetch_add(1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (pop(frame, now, next_due)) {
      waiters_.fetch_sub(1, std::memory_order_relaxed);
      break;
    }
    std::int64_t wait_ns = (next_due < deadline_ns ? next_due : deadline_ns) - now;
    if (wait_ns < 0) wait_ns = 0;
    const timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
    pollfd pfd{event_fd_, POLLIN, 0};
    const int r = ::ppoll(&pfd, 1, &ts, nullptr);
    waiters_.fetch_sub(1, std::memory_order_relaxed);
    if (r > 0) {
      std::uint64_t value = 0;
      [[maybe_unused]] const auto n = ::read(event_fd_, &value, sizeof value);
    }
  }
  return received();
}

std::error_code VirtualBus::Endpoint::received() noexcept {
  rx_frames_.fetch_add(1, std::memory_order_relaxed);
  // Another consumer of this endpoint may be asleep while frames remain (the eventfd read cleared all
  // signals at once): pass the wake-up on.
  if (rx_.size_approx() > 0) wake();
  return {};
}

BusState VirtualBus::Endpoint::current_state() noexcept {
  // The clock matters only while a timed recovery is pending.
  if (recover_at_ns_.load(std::memory_order_acquire) == 0) return state_.load(std::memory_order_acquire);
  return refresh_state(now_ns());
}

BusState VirtualBus::Endpoint::refresh_state(std::int64_t now) noexcept {
  const std::int64_t at = recover_at_ns_.load(std::memory_order_acquire);
  if (at != 0 && now >= at) {
    std::int64_t expected = at;
    if (recover_at_ns_.compare_exchange_strong(expected, 0, std::memory_order_acq_rel)) {
      set_state(BusState::kErrorActive);
    }
  }
  return state_.load(std::memory_order_acquire);
}

void VirtualBus::Endpoint::set_state(BusState state) noexcept {
  const BusState old = state_.exchange(state, std::memory_order_acq_rel);
  if (old == state || !receive_error_frames_) return;
  const CanFrame err = make_state_error_frame(state, tec_of(state), 0);
  if (rx_.try_push(err)) {
    wake();
  } else {
    overflows_.fetch_add(1, std::memory_order_relaxed);
  }
}

void VirtualBus::Endpoint::inject_state(BusState state, std::chrono::milliseconds hold) noexcept {
  if (state == BusState::kUnknown) state = BusState::kErrorActive;
  recover_at_ns_.store(0, std::memory_order_release);
  set_state(state);
  if (state != BusState::kErrorActive && hold.count() > 0) {
    recover_at_ns_.store(now_ns() + std::chrono::nanoseconds(hold).count(), std::memory_order_release);
  }
  wake();  // a receiver asleep in receive() re-evaluates the state
}

BusState VirtualBus::Endpoint::state() const noexcept {
  // The endpoint object is never const itself (the bus owns it non-const); a timed recovery that is due
  // must take effect whoever asks first.
  return const_cast<Endpoint*>(this)->current_state();
}

BusCounters VirtualBus::Endpoint::counters() const noexcept {
  BusCounters c;
  c.tx_frames = tx_frames_.load(std::memory_order_relaxed);
  c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  c.tx_errors = tx_errors_.load(std::memory_order_relaxed);
  c.rx_errors = rx_errors_.load(std::memory_order_relaxed);
  c.tec = tec_of(state());
  return c;
}

std::size_t VirtualBus::Endpoint::pending() const noexcept {
  return rx_.size_approx() + delayed_count_.load(std::memory_order_relaxed);
}

}  // namespace stewart::can
