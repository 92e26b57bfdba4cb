// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace stewart::daemon {
namespace {

std::string rlimit_text(int resource) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0) return "unknown";
  if (limit.rlim_cur == RLIM_INFINITY) return "unlimited";
  return fmt::format("{}", limit.rlim_cur);
}

// Touches a stack region now so that page faults do not happen later on the loop thread.
void prefault_stack() {
  constexpr std::size_t kBytes = 256 * 1024;
  unsigned char buffer[kBytes];
  std::memset(buffer, 0, kBytes);
  asm volatile("" : : "r"(buffer) : "memory");  // keep the writes: the point is the page faults
}

}  // namespace

void lock_memory(const RealtimeSettings& settings, RealtimeOutcome& outcome) {
  if (!settings.lock_memory) return;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    outcome.memory_locked = true;
    return;
  }
  const int err = errno;
  outcome.warnings.push_back(fmt::format(
      "mlockall failed ({}); RLIMIT_MEMLOCK is {} bytes: the loop may page-fault (set LimitMEMLOCK=infinity "
      "in the unit or run with CAP_IPC_LOCK)",
      std::strerror(err), rlimit_text(RLIMIT_MEMLOCK)));
}

void apply_to_current_thread(const RealtimeSettings& settings, RealtimeOutcome& outcome) {
  if (settings.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(settings.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err == 0) {
      outcome.pinned = true;
    } else {
      outcome.warnings.push_back(fmt::format("cannot pin the loop thread to CPU {} ({}; this machine has {} CPUs)",
                                             settings.cpu, std::strerror(err), sysconf(_SC_NPROCESSORS_ONLN)));
    }
  }
  if (settings.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = settings.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0) {
      outcome.fifo = true;
    } else {
      outcome.warnings.push_back(fmt::format(
          "cannot set SCHED_FIFO priority {} ({}); RLIMIT_RTPRIO is {}: the loop runs as SCHED_OTHER (set "
          "LimitRTPRIO in the unit or grant CAP_SYS_NICE)",
          settings.fifo_priority, std::strerror(err), rlimit_text(RLIMIT_RTPRIO)));
    }
  }
  if (outcome.memory_locked) prefault_stack();
}

}  // namespace stewart::daemon
