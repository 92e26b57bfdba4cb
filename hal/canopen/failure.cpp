// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/failure.hpp"

#include <fmt/format.h>

#include <cstring>

#include "hal/canopen/emcy.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/sdo.hpp"

namespace stewart::canopen {

const char* to_string(FailureKind kind) noexcept {
  switch (kind) {
    case FailureKind::kNone: return "none";
    case FailureKind::kBootTimeout: return "boot time-out";
    case FailureKind::kSdoTimeout: return "SDO time-out";
    case FailureKind::kSdoAbort: return "SDO abort";
    case FailureKind::kWrongDeviceType: return "wrong device type";
    case FailureKind::kWrongMode: return "wrong mode of operation";
    case FailureKind::kEnableTimeout: return "enable time-out";
    case FailureKind::kDriveFault: return "drive fault";
    case FailureKind::kEmcy: return "emergency";
    case FailureKind::kHeartbeatLost: return "heartbeat lost";
    case FailureKind::kNmtState: return "unexpected NMT state";
    case FailureKind::kDriveRebooted: return "drive rebooted";
    case FailureKind::kTpdoMissing: return "TPDO missing";
    case FailureKind::kBusOff: return "bus-off";
    case FailureKind::kSendFailed: return "send failed";
    case FailureKind::kBadTarget: return "bad target";
    case FailureKind::kVerifyMismatch: return "read-back mismatch";
    case FailureKind::kIdentityMismatch: return "identity mismatch";
    case FailureKind::kFoundEnabled: return "found enabled";
    case FailureKind::kHomingError:
      return "homing error";
    case FailureKind::kHomingTimeout:
      return "homing time-out";
  }
  return "unknown";
}

std::string describe(const Failure& f) {
  const std::string who = f.node == 0 ? std::string("bus") : fmt::format("node {}", f.node);
  switch (f.kind) {
    case FailureKind::kNone: return "no failure";
    case FailureKind::kBootTimeout:
      return fmt::format("{}: boot time-out: {}", who,
                         f.code == 0 ? "no boot-up message" : fmt::format("NMT state did not become {}",
                                                                          to_string(static_cast<NmtState>(f.code))));
    case FailureKind::kSdoTimeout:
      return fmt::format("{}: SDO time-out on 0x{:04X}:{:02X} after {} attempts", who, f.index, f.sub, f.code);
    case FailureKind::kSdoAbort:
      return fmt::format("{}: SDO abort 0x{:08X} ({}) on 0x{:04X}:{:02X}", who, f.code, sdo_abort_name(f.code), f.index,
                         f.sub);
    case FailureKind::kWrongDeviceType:
      return fmt::format("{}: wrong device type 0x{:08X} (profile {}, expected {})", who, f.code, f.code & 0xFFFF,
                         cia402::kProfile);
    case FailureKind::kWrongMode:
      return fmt::format(
          "{}: mode display 0x6061 = {} after writing 0x6060 = {} ({})", who,
          static_cast<std::int8_t>(f.code), f.detail == 0 ? cia402::kModeCsp : static_cast<int>(f.detail),
          f.detail == 0 || f.detail == static_cast<std::uint32_t>(cia402::kModeCsp) ? "CSP" : "homing");
    case FailureKind::kEnableTimeout:
      return fmt::format("{}: enable time-out: stuck in '{}' for more than {} ms", who, cia402::to_string(f.state), f.code);
    case FailureKind::kDriveFault:
      if (f.detail != 0) {
        return fmt::format("{}: drive fault (statusword 0x{:04X}), error code 0x{:04X} ({})", who, f.code, f.detail,
                           emcy_code_name(static_cast<std::uint16_t>(f.detail)));
      }
      return fmt::format("{}: drive fault (statusword 0x{:04X})", who, f.code);
    case FailureKind::kEmcy:
      return fmt::format("{}: EMCY 0x{:04X} ({}), error register 0x{:02X}", who, f.code,
                         emcy_code_name(static_cast<std::uint16_t>(f.code)), f.detail);
    case FailureKind::kHeartbeatLost:
      return fmt::format("{}: heartbeat lost (none for {} ms)", who, f.code);
    case FailureKind::kNmtState:
      return fmt::format("{}: heartbeat reports NMT state '{}' while operational", who,
                         to_string(static_cast<NmtState>(f.code)));
    case FailureKind::kDriveRebooted: return fmt::format("{}: drive rebooted (boot-up message while operational)", who);
    case FailureKind::kTpdoMissing: return fmt::format("{}: no TPDO for {} consecutive cycles", who, f.code);
    case FailureKind::kBusOff: return fmt::format("{}: CAN controller bus-off", who);
    case FailureKind::kSendFailed:
      return fmt::format("{}: frame could not be sent ({})", who, std::strerror(static_cast<int>(f.code)));
    case FailureKind::kBadTarget: return fmt::format("{}: target position not finite or outside the count range", who);
    case FailureKind::kVerifyMismatch:
      return fmt::format("{}: 0x{:04X}:{:02X} read back {} (0x{:08X}) after writing {} (0x{:08X})", who, f.index, f.sub,
                         f.detail, f.detail, f.code, f.code);
    case FailureKind::kIdentityMismatch: {
      static constexpr const char* kField[] = {"?", "vendor id", "product code", "revision number", "serial number"};
      return fmt::format("{}: identity 0x1018:{:02X} ({}) is 0x{:08X}, the config expects 0x{:08X}", who, f.sub,
                         kField[f.sub <= 4 ? f.sub : 0], f.detail, f.code);
    }
    case FailureKind::kHomingError:
      return fmt::format(
          "{}: homing error (statusword 0x{:04X}, bit 13): the drive did not find its reference "
          "(switch missing or broken, or the end of the stroke reached first)",
          who, f.code);
    case FailureKind::kHomingTimeout:
      return fmt::format("{}: homing did not attain its reference within {} ms (statusword 0x{:04X})", who,
                         f.code, f.detail);
    case FailureKind::kFoundEnabled:
      return fmt::format("{}: found in operation enabled at start-up (statusword 0x{:04X}) and "
                         "supervision.enabled_at_start is refuse: bring the platform to rest and disable the drive "
                         "(or set hold to take it over)",
                         who, f.code);
  }
  return "unknown failure";
}

}  // namespace stewart::canopen
