// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The "known session" of the golden CANopen log (tests/data/golden-boot-move.log): the master boots,
// configures and starts six drives, enables them and moves every leg a few millimetres, then
// deactivates. The same script runs twice:
//   - generation: master + the six simulated drives on the in-process bus, manual clock; every frame the
//     master sends or receives is recorded with the manual time (deterministic, byte for byte);
//   - replay: the master alone, against a bus that plays the DRIVE side of a log back and checks every
//     frame the master sends against the log (same ids, same order, same bytes).
// Set-up / test code: allocates and throws.

#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hal/can/can_bus.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/canopen/canopen_config.hpp"

namespace stewart::test {

using TimePoint = std::chrono::steady_clock::time_point;

/// The manual clock of a session: starts at a fixed origin, log stamps are relative to it.
struct ManualClock {
  static constexpr TimePoint kOrigin = TimePoint{} + std::chrono::seconds(1000);
  TimePoint now = kOrigin;
};

/// The canopen configuration of the golden session (defaults, drives start at 1.6 m).
canopen::CanopenConfig golden_config();

/// True for the frames the master sends (NMT, SYNC, RPDO, SDO request, its own heartbeat).
bool sent_by_master(const can::CanFrame& frame, const canopen::CanopenConfig& config);

/// What happens between the master's steps in a session: the drives (generation) or nothing (replay).
struct SessionHooks {
  /// Called when the master's set-up code waits; the clock has already advanced by 200 us.
  std::function<void()> after_wait;
  /// Called after each cycle_write, before the clock advances by one cycle.
  std::function<void()> after_cycle;
};

/// Runs the golden session's script on a master over `bus`. Returns an empty string on success or the
/// reason the master gave up (a CanopenError text, "enable did not complete", ...).
std::string run_golden_session(can::CanBus& bus, ManualClock& clock, const SessionHooks& hooks);

/// Generation: master + simulated drives; returns the master's view of the bus as candump records.
std::vector<can::CandumpRecord> generate_golden_log();

/// Writes records as a candump -l file (throws naming the path on failure).
void write_candump_file(const std::string& path, const std::vector<can::CandumpRecord>& records);

/// Outcome of replaying a log's drive side against a fresh master.
struct ReplayResult {
  std::string session_error;  ///< what run_golden_session() returned
  std::string mismatch;       ///< first difference, naming the log line; empty when none
  std::size_t consumed = 0;   ///< records of the log the replay got through
  std::size_t total = 0;
  std::size_t master_frames = 0;  ///< frames the master sent that matched the log
};

/// Replays `records` (a log written by generate_golden_log(), `source` names it in messages).
ReplayResult replay_golden_log(const std::vector<can::CandumpRecord>& records, const std::string& source);

}  // namespace stewart::test
