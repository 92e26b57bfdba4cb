// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the command socket's request parser. Any byte string must give exactly one of a
// valid request or an error with a code and a message, never a crash, hang or exception; a valid
// request has finite values inside the parser's limits, and every response serialises to one line.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/protocol.hpp"

namespace protocol = stewart::daemon::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const protocol::Limits limits;
  const protocol::ParseResult r = protocol::parse_request(line, limits);
  if (r.request.has_value() == (r.error.code != protocol::ErrorCode::kOk)) std::abort();
  if (r.request) {
    for (int i = 0; i < 6; ++i) {
      const double v = r.request->pose[i];
      if (!std::isfinite(v) || std::abs(v) > (i < 3 ? limits.max_abs_position : limits.max_abs_angle)) std::abort();
    }
    if (!std::isfinite(r.request->duration) || r.request->duration < 0 || !std::isfinite(r.request->t)) std::abort();
    if (r.request->drive < 0 || r.request->drive > 5) std::abort();
  } else if (r.error.message.empty()) {
    std::abort();
  }
  const std::string out = protocol::to_line(r.request ? protocol::ok_response(r.id)
                                                      : protocol::error_response(r.id, r.error.code, r.error.message));
  if (out.empty() || out.back() != '\n' || out.find('\n') != out.size() - 1) std::abort();
  return 0;
}
