// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Real-time settings of the loop thread: SCHED_FIFO priority, memory locking and CPU affinity. Each is a
// config setting; when the system refuses it (no CAP_SYS_NICE / RLIMIT_RTPRIO, RLIMIT_MEMLOCK too low,
// CPU not present) the daemon logs a warning and runs without it, so a developer machine still works.

#include <string>
#include <vector>

namespace stewart::daemon {

struct RealtimeSettings {
  int fifo_priority = 0;     ///< SCHED_FIFO priority 1..99 for the loop thread; 0 = keep SCHED_OTHER
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) at start-up
  int cpu = -1;              ///< pin the loop thread to this CPU; -1 = no affinity
  bool required = false;     ///< any setting the system refuses is fatal at start-up (the rig's config)
};

/// What was actually obtained, for `status` and the start-up log.
struct RealtimeOutcome {
  bool fifo = false;
  bool memory_locked = false;
  bool pinned = false;
  std::vector<std::string> warnings;  ///< one line per setting that could not be had, with the reason
};

/// Process-wide: mlockall and pre-faulting of the stack. Call once before the loop starts. Not RT.
void lock_memory(const RealtimeSettings& settings, RealtimeOutcome& outcome);

/// Applies priority and affinity to the calling thread (call it first thing in the loop thread, before
/// the first cycle). Allocates only for warnings. Not RT.
void apply_to_current_thread(const RealtimeSettings& settings, RealtimeOutcome& outcome);

}  // namespace stewart::daemon
