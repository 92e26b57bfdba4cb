// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The control commands of stewart-drivesim (one per stdin line), parsed and applied to a
// SimulatedDriveSet. Kept apart from main() so the tests can drive them without a CAN interface.
// Not RT: allocates, returns the reply text. Only the legs the set serves are listed, and `all` means
// them; naming another leg is an error.
//
//   status                       one line per drive: node, NMT state, CiA 402 state, position, velocity, last EMCY
//   stops                        one key=value line per drive: the master's last heartbeat loss as the drive
//                                met it (0x6007 option, detection time after the last heartbeat, both
//                                instants on the machine's steady clock, velocity then, when and where it
//                                came to rest and in which state)
//   objects                      one key=value line per drive: 0x1017, 0x1016:1 and the drive objects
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

/// The value of `key` in one key=value line of `stops` or `objects` ("" when the line has no such key).
std::string drivesim_field(const std::string& line, const std::string& key);

}  // namespace stewart::sim
