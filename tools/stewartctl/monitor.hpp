// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// `stewartctl monitor`: a live terminal view of stewartd's `status` (the only request it sends), for
// the rig engineer: state and fault, the six legs as bars against the stroke with their velocity and
// acceleration use, pose vs target, lambda_v / kappa / workspace level, the input, the loop timing.
//
// Drawing: the alternate screen, cursor hidden; every frame is composed off-screen and written in one
// write(): cursor home, each line overwritten and cleared to its end, the rest of the screen cleared.
// Nothing is ever erased before it is redrawn, so there is no flicker. Plain ANSI escape sequences,
// no curses. Keys: q (or Q, Esc) quits; SIGINT / SIGTERM / SIGHUP quit too; the terminal (mode, screen,
// cursor) is restored in every case.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace stewartctl {

/// What the monitor computes between two status snapshots (rates need two).
struct MonitorRates {
  double input_rate_hz = 0;  ///< accepted stream samples per second
  bool valid = false;
};

/// One frame as lines of at most `width` visible characters (no escape sequences), from a status
/// object. Exposed for tests; pure function.
std::vector<std::string> render_monitor(const nlohmann::json& status, const MonitorRates& rates, int width,
                                        const std::string& socket);

/// Runs the monitor until q or a signal; returns the exit status (0 on a clean quit, 2 when the
/// socket cannot be reached at start).
int run_monitor(const std::string& socket, double interval_s);

}  // namespace stewartctl
