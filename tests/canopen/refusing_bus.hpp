// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// A CanBus in front of another that refuses sends the way a full SocketCAN TX queue does (ENOBUFS):
// the frames matching an id/mask, for the next `count` matching sends. The refused frame never reaches
// the bus and the sender is told so (unlike a dropped frame, which the sender cannot see).

#include <atomic>
#include <cstdint>
#include <system_error>

#include "hal/can/can_bus.hpp"

namespace stewart::test {

class RefusingBus final : public can::CanBus {
 public:
  explicit RefusingBus(can::CanBus& inner) : inner_(inner) {}

  /// Refuses the next `count` sends whose (id & mask) == (id_value & mask).
  void refuse(std::uint32_t id_value, std::uint32_t mask, std::uint64_t count) noexcept {
    id_ = id_value;
    mask_ = mask;
    remaining_.store(count);
  }
  std::uint64_t refused() const noexcept { return refused_.load(); }

  std::error_code send(const can::CanFrame& frame) noexcept override {
    if (remaining_.load() > 0 && (frame.id & mask_) == (id_ & mask_)) {
      remaining_.fetch_sub(1);
      refused_.fetch_add(1);
      return std::make_error_code(std::errc::no_buffer_space);
    }
    return inner_.send(frame);
  }
  std::error_code receive(can::CanFrame& frame,
                          std::chrono::steady_clock::time_point deadline) noexcept override {
    return inner_.receive(frame, deadline);
  }
  can::BusState state() const noexcept override { return inner_.state(); }
  can::BusCounters counters() const noexcept override { return inner_.counters(); }
  const char* name() const noexcept override { return inner_.name(); }

 private:
  can::CanBus& inner_;
  std::uint32_t id_ = 0, mask_ = 0;
  std::atomic<std::uint64_t> remaining_{0};
  std::atomic<std::uint64_t> refused_{0};
};

}  // namespace stewart::test
