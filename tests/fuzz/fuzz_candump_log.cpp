// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the candump log reader (golden logs, captures replayed by the tests and tools).
// Any text must parse or fail with a CandumpError whose message starts with "source:line:"; every
// record read is a valid classic CAN frame, and writing it back gives a line that reads back to the
// same record (the writer and the reader agree on the format).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "hal/can/candump_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stewart::can;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<CandumpRecord> records;
  try {
    records = parse_candump_log(text, "fuzz.log");
  } catch (const CandumpError& e) {
    if (std::string_view(e.what()).substr(0, 9) != "fuzz.log:") std::abort();
    return 0;
  }
  for (const CandumpRecord& r : records) {
    const CanFrame& f = r.frame;
    if (f.dlc > 8 || r.microseconds > 999999 || r.seconds < 0 || r.interface.empty()) std::abort();
    if (f.error ? (f.extended || f.rtr) : f.extended ? f.id > 0x1FFFFFFFU : f.id > 0x7FFU) std::abort();
    char line[kCandumpLineMax + 1];
    const std::size_t n = format_candump_line(r.seconds, r.microseconds, r.interface, f, line);
    if (n == 0 || n > kCandumpLineMax || line[n - 1] != '\n' || line[n] != '\0') std::abort();
    if (r.interface.size() > 16) continue;  // the writer cuts interface names at 16 characters
    const CandumpRecord again = parse_candump_line(std::string_view(line, n - 1), "written", 1);
    if (!(again == r)) std::abort();
  }
  return 0;
}
