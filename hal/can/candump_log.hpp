// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The candump log format, as `candump -l` writes and `canplayer` / `log2asc` read it:
//   (1702461234.123456) vcan0 181#2700E8030000
// Seconds are zero-padded to 10 digits, microseconds to 6. Identifiers in upper-case hex: 3 digits for
// standard frames, 8 for extended ones; error frames as 8 digits with the CAN_ERR_FLAG bit (0x20000000)
// set; remote frames as `ID#R` followed by the DLC when it is not zero (`123#R4`). Classic CAN only:
// a CAN FD line (`ID##...`) is rejected with a clear error.
//
// Formatting is allocation-free (fixed buffer); parsing is set-up / offline code and throws
// CandumpError with "file:line: what" messages.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hal/can/can_frame.hpp"

namespace stewart::can {

class CandumpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One line of a candump log.
struct CandumpRecord {
  std::int64_t seconds = 0;       ///< wall-clock seconds (candump uses the kernel's receive time)
  std::uint32_t microseconds = 0; ///< 0..999999
  std::string interface;          ///< e.g. "vcan0"
  CanFrame frame;

  friend bool operator==(const CandumpRecord&, const CandumpRecord&) = default;
};

/// Longest line format_candump_line() writes, including the newline (no terminating NUL counted).
inline constexpr std::size_t kCandumpLineMax = 80;

/// Writes `(secs.micros) iface ID#DATA\n` into `out` (at least kCandumpLineMax + 1 bytes; NUL-terminated)
/// and returns its length. The interface name is cut at 16 characters. No allocation; any thread.
std::size_t format_candump_line(std::int64_t seconds, std::uint32_t microseconds, std::string_view interface,
                                const CanFrame& frame, char* out) noexcept;

/// Convenience wrapper for tests and tools (allocates): the line without the trailing newline.
std::string format_candump_line(const CandumpRecord& record);

/// Parses one line (no trailing newline). `source` and `line_number` only go into error messages.
/// Throws CandumpError("source:line: ...") naming what is wrong. Accepts and ignores a trailing
/// direction marker (" R" / " T", written by newer candump versions with -x).
CandumpRecord parse_candump_line(std::string_view line, std::string_view source = "<line>", std::size_t line_number = 1);

/// Parses a whole log text; empty lines and lines starting with '#' (comments) are skipped.
std::vector<CandumpRecord> parse_candump_log(std::string_view text, std::string_view source);

/// Reads and parses a log file. Throws CandumpError when the file cannot be read or a line is malformed.
std::vector<CandumpRecord> read_candump_log(const std::string& path);

}  // namespace stewart::can
