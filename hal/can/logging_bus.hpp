// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// A CanBus decorator that records every frame sent (successfully) and received through it in candump
// log format, e.g. to compare a session with a `candump -l` capture or replay it with canplayer.
//
// The RT side (send / receive) only stamps the frame with CLOCK_REALTIME (like candump) and pushes it
// into a pre-allocated ring; a non-RT writer thread formats and writes the lines. When the ring is full
// the record is lost and counted in dropped(), never waited for.

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "hal/can/bounded_queue.hpp"
#include "hal/can/can_bus.hpp"

namespace stewart::can {

struct CandumpLoggerOptions {
  std::string interface_name;       ///< name written in each line; empty: the inner bus's name()
  std::size_t ring_capacity = 16384;  ///< records buffered between RT side and writer (~2.5 s at 500 Hz x 13 frames)
  bool log_sent = true;             ///< record frames this side sent
  bool log_received = true;         ///< record frames this side received (error frames included)
};

class CandumpLoggingBus final : public CanBus {
 public:
  /// Set-up: opens (truncates) `path` and starts the writer thread. Throws std::runtime_error naming
  /// the path when it cannot be opened. `inner` must outlive this object.
  CandumpLoggingBus(CanBus& inner, const std::string& path, CandumpLoggerOptions options = {});
  /// Not RT: stops the writer after it has written everything queued, closes the file.
  ~CandumpLoggingBus() override;
  CandumpLoggingBus(const CandumpLoggingBus&) = delete;
  CandumpLoggingBus& operator=(const CandumpLoggingBus&) = delete;

  /// RT-safe when the inner bus's send is: forwards, then queues a record if the send succeeded.
  std::error_code send(const CanFrame& frame) noexcept override;
  /// Same waiting rules as the inner bus; queues a record for every frame received.
  std::error_code receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept override;
  /// state / counters / name: the inner bus's (RT-safe when the inner bus's are).
  BusState state() const noexcept override { return inner_.state(); }
  BusCounters counters() const noexcept override { return inner_.counters(); }
  const char* name() const noexcept override { return inner_.name(); }

  /// Not RT, may block: returns once every record queued before the call is written and flushed.
  void flush();

  /// Records lost because the ring was full. RT-safe.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// Lines written to the file so far. RT-safe.
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }

 private:
  struct Record {
    std::int64_t seconds = 0;
    std::uint32_t microseconds = 0;
    CanFrame frame;
  };
  void record(const CanFrame& frame) noexcept;
  void writer_loop();
  std::size_t drain();

  CanBus& inner_;
  std::string interface_;
  bool log_sent_, log_received_;
  BoundedQueue<Record> ring_;
  std::FILE* file_ = nullptr;
  std::atomic<std::uint64_t> queued_{0}, written_{0}, dropped_{0};

  std::mutex mutex_;  // writer thread wake-ups / stop / flush only; never taken by send/receive
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace stewart::can
