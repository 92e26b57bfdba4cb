// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/logging_bus.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "hal/can/candump_log.hpp"

namespace stewart::can {

using namespace std::chrono_literals;

CandumpLoggingBus::CandumpLoggingBus(CanBus& inner, const std::string& path, CandumpLoggerOptions options)
    : inner_(inner),
      interface_(options.interface_name.empty() ? std::string(inner.name()) : options.interface_name),
      log_sent_(options.log_sent),
      log_received_(options.log_received),
      ring_(options.ring_capacity) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("candump logger: cannot open '" + path + "' for writing: " + std::strerror(errno));
  }
  writer_ = std::thread([this] { writer_loop(); });
}

CandumpLoggingBus::~CandumpLoggingBus() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  writer_.join();
  std::fclose(file_);
}

void CandumpLoggingBus::record(const CanFrame& frame) noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);  // vDSO: no syscall, no lock
  Record r;
  r.seconds = ts.tv_sec;
  r.microseconds = static_cast<std::uint32_t>(ts.tv_nsec / 1000);
  r.frame = frame;
  if (ring_.try_push(r)) {
    queued_.fetch_add(1, std::memory_order_release);
  } else {
    dropped_.fetch_add(1, std::memory_order_relaxed);
  }
}

std::error_code CandumpLoggingBus::send(const CanFrame& frame) noexcept {
  const std::error_code ec = inner_.send(frame);
  if (!ec && log_sent_) record(frame);
  return ec;
}

std::error_code CandumpLoggingBus::receive(CanFrame& frame, std::chrono::steady_clock::time_point deadline) noexcept {
  const std::error_code ec = inner_.receive(frame, deadline);
  if (!ec && log_received_) record(frame);
  return ec;
}

std::size_t CandumpLoggingBus::drain() {
  char line[kCandumpLineMax + 1];
  std::size_t n = 0;
  Record r;
  while (ring_.try_pop(r)) {
    const std::size_t len = format_candump_line(r.seconds, r.microseconds, interface_, r.frame, line);
    std::fwrite(line, 1, len, file_);
    ++n;
  }
  if (n > 0) {
    std::fflush(file_);
    written_.fetch_add(n, std::memory_order_release);
    cv_.notify_all();  // flush() waiters
  }
  return n;
}

void CandumpLoggingBus::writer_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    // The RT side never signals (that would need the mutex): poll the ring every 5 ms.
    cv_.wait_for(lock, 5ms, [this] { return stop_; });
    const bool stopping = stop_;
    lock.unlock();
    drain();
    lock.lock();
    if (stopping) break;
  }
  lock.unlock();
  drain();  // anything queued between the last drain and the stop
}

void CandumpLoggingBus::flush() {
  const std::uint64_t target = queued_.load(std::memory_order_acquire);
  std::unique_lock lock(mutex_);
  // written_ is advanced outside the mutex, so a notification can be missed: re-check every 5 ms.
  while (written_.load(std::memory_order_acquire) < target && !stop_) cv_.wait_for(lock, 5ms);
}

}  // namespace stewart::can
