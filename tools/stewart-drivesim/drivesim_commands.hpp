// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The control commands of stewart-drivesim (one per stdin line), parsed and applied to a
// SimulatedDriveSet. Kept apart from main() so the tests can drive them without a CAN interface.
// Not RT: allocates, returns the reply text.
//
//   status                       one line per drive: node, NMT state, CiA 402 state, position, velocity, last EMCY
//   fault LEG|all [CODE]         fault now with EMCY CODE (hex, default 1000)
//   silent LEG|all on|off        stop answering anything (as if unplugged)
//   heartbeat LEG|all on|off     stop / resume the heartbeat only
//   enable-fail LEG|all on|off   refuse "enable operation"
//   device-type LEG|all HEX      report this 0x1000 value (0 = the real one)
//   abort LEG|all INDEX CODE     abort every SDO to INDEX with CODE (hex; INDEX 0 = off)
//   ignore-write LEG|all INDEX   confirm writes to INDEX but keep the old value (hex; 0 = off)
//   power LEG|all off|on         power loss (brake holds, configuration lost) / power back (boot-up)
//   clear LEG|all                remove every injected fault
//   help                         this list

#include <string>

#include "hal/virtual/simulated_drive_set.hpp"

namespace stewart::sim {

struct CommandReply {
  bool ok = true;
  bool quit = false;
  std::string text;  ///< what to print (error message when !ok)
};

/// Parses and applies one command line. Errors (unknown command, bad leg, bad number) come back with
/// ok = false and a message naming the problem; nothing is applied then.
CommandReply run_drivesim_command(SimulatedDriveSet& drives, const std::string& line);

}  // namespace stewart::sim
