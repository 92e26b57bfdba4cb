// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/recorder.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "stewart/types.hpp"

namespace stewart::daemon {

Recorder::Recorder() : ring_(std::make_unique<SpscQueue<RecordSample, 8192>>()) {}

Recorder::~Recorder() {
  const std::lock_guard lock(mutex_);
  stop_locked();
}

void Recorder::push(const RecordSample& sample) noexcept {
  if (!ring_->try_push(sample)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::start(const std::string& path) {
  const std::lock_guard lock(mutex_);
  stop_locked();
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) {
    throw std::runtime_error(fmt::format("record: cannot open '{}' for writing: {}", path, std::strerror(errno)));
  }
  std::fputs("t,power,planner_status,fault,level,s,sdot,sddot,lambda_v,kappa,v_bound,v_plus,a_minus,a_plus,"
             "x,y,z,roll,pitch,yaw",
             file);
  for (const char* group : {"l", "ldot", "lddot", "ldddot", "actual", "sent"}) {
    for (std::size_t i = 0; i < kLegs; ++i) std::fprintf(file, ",%s%zu", group, i);
  }
  std::fputc('\n', file);
  // Rows left from an earlier recording (pushed just after it stopped) do not belong to this file.
  RecordSample stale;
  while (ring_->try_pop(stale)) {
  }
  file_ = file;
  path_ = path;
  rows_ = 0;
  active_.store(true, std::memory_order_release);
}

std::uint64_t Recorder::stop() {
  const std::lock_guard lock(mutex_);
  return stop_locked();
}

std::uint64_t Recorder::stop_locked() {
  if (file_ == nullptr) return 0;
  active_.store(false, std::memory_order_release);
  RecordSample sample;
  while (ring_->try_pop(sample)) write_locked(sample);
  std::fclose(file_);
  file_ = nullptr;
  return rows_;
}

void Recorder::drain() {
  const std::lock_guard lock(mutex_);
  if (file_ == nullptr) return;
  RecordSample sample;
  while (ring_->try_pop(sample)) write_locked(sample);
  std::fflush(file_);
}

std::string Recorder::path() const {
  const std::lock_guard lock(mutex_);
  return path_;
}

void Recorder::write_locked(const RecordSample& r) {
  std::fprintf(file_, "%.4f,%u,%d,%d,%u,%.9g,%.9g,%.9g,%.6g,%.6g,%.9g,%.9g,%.9g,%.9g", r.t, r.power, r.planner_status,
               r.fault ? 1 : 0, r.level, r.s, r.sdot, r.sddot, r.lambda_v, r.kappa, r.v_bound, r.v_plus, r.a_minus, r.a_plus);
  // The commanded lengths exactly (17 digits): their finite differences over 2 ms are the ones the drives
  // get; 9 digits would round a ~2 m length to 1e-9 m, 1e-3 m/s^2 in a second difference.
  for (const auto* group : {&r.pose, &r.velocities, &r.accelerations, &r.jerks, &r.actual}) {
    if (group == &r.velocities) {
      for (double v : r.legs) std::fprintf(file_, ",%.17g", v);
    }
    for (double v : *group) std::fprintf(file_, ",%.9g", v);
  }
  // The sent targets exactly too, so that each converts back to the very count on the bus.
  for (double v : r.sent) std::fprintf(file_, ",%.17g", v);
  std::fputc('\n', file_);
  ++rows_;
}

}  // namespace stewart::daemon
