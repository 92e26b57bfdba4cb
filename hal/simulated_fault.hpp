// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Faults the virtual backend can inject into one simulated drive (tests and demos; never on real
// drives). One definition for the HAL and the command protocol (inject_fault), which names them
// "fault", "no_heartbeat", "silent", "reboot" and "can_warning". Header-only, no dependencies: the protocol library uses it
// without the HAL.

#include <cstdint>

namespace stewart::hal {

enum class SimulatedFault : std::uint8_t {
  kFault,        ///< the drive faults now (statusword FAULT, EMCY)
  kNoHeartbeat,  ///< the drive stops producing its heartbeat
  kSilent,       ///< the drive stops answering altogether (no TPDO, no heartbeat)
  kReboot,       ///< power loss and return: the drive reboots and has lost its configuration
  kCanWarning,   ///< the drive sends EMCY 0x8120 (CAN error passive) and keeps working
};

}  // namespace stewart::hal
