// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// CiA 402 drive profile facts shared by the master and the simulated drives: the power state machine's
// states as read from the statusword (0x6041), the controlword (0x6040) commands, the objects used.
// RT-safe: noexcept, no allocation.

#include <cstdint>

namespace stewart::canopen::cia402 {

/// Device type 0x1000, low 16 bits: the device profile number.
inline constexpr std::uint16_t kProfile = 402;
inline constexpr std::int8_t kModeCsp = 8;  ///< 0x6060 / 0x6061: cyclic synchronous position
inline constexpr std::int8_t kModeHoming = 6;  ///< 0x6060 / 0x6061: homing mode

namespace object {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kSyncCobId = 0x1005;
inline constexpr std::uint16_t kCyclePeriod = 0x1006;          ///< [us]
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;    ///< sub 1: node << 16 | time [ms]
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;    ///< [ms]
inline constexpr std::uint16_t kRpdoCommunication = 0x1400;    ///< + PDO number - 1
inline constexpr std::uint16_t kRpdoMapping = 0x1600;
inline constexpr std::uint16_t kTpdoCommunication = 0x1800;
inline constexpr std::uint16_t kTpdoMapping = 0x1A00;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kErrorCode = 0x603F;            ///< last error code (as in the EMCY)
inline constexpr std::uint16_t kModeOfOperation = 0x6060;
inline constexpr std::uint16_t kModeDisplay = 0x6061;
inline constexpr std::uint16_t kActualPosition = 0x6064;       ///< [counts]
inline constexpr std::uint16_t kActualVelocity = 0x606C;       ///< [counts/s]
inline constexpr std::uint16_t kTargetPosition = 0x607A;       ///< [counts]
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;  ///< sub 1 value, sub 2 exponent (s = v * 10^e)
}  // namespace object

/// The power state machine's states (CiA 402 figure "state machine").
enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< statusword matches no pattern
};

const char* to_string(State state) noexcept;

/// Decodes the state from a statusword with the (mask, value) table of CiA 402.
State decode_statusword(std::uint16_t statusword) noexcept;

/// The state bits of a statusword for `state` (bits 0-3, 5, 6); the simulated drive adds bit 4
/// (voltage enabled), 9 (remote) and the mode-specific bits.
std::uint16_t statusword_bits(State state) noexcept;

namespace statusword {
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kFollowingError = 1u << 13;  ///< CSP: following error
inline constexpr std::uint16_t kHomingAttained = 1u << 12;  ///< homing mode: the reference was found
inline constexpr std::uint16_t kHomingError = 1u << 13;     ///< homing mode: homing failed
}  // namespace statusword

namespace controlword {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;  ///< acts on the rising edge of bit 7
inline constexpr std::uint16_t kHomingStart =
    0x0010;  ///< homing mode: bit 4 starts (rising edge) / keeps homing
}  // namespace controlword

/// The command a controlword carries (bit 7 handled separately as an edge). Table of CiA 402.
enum class Command : std::uint8_t { kShutdown, kSwitchOn /*also "disable operation"*/, kDisableVoltage, kQuickStop,
                                    kEnableOperation, kNone };
Command decode_controlword(std::uint16_t controlword) noexcept;

}  // namespace stewart::canopen::cia402
