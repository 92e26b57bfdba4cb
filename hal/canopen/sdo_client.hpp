// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Blocking SDO client (set-up code: may block, allocate and throw; never used on the RT thread, and by
// the master only outside Operational). One transfer at a time per client. Objects of up to 4 bytes go
// expedited, longer ones segmented (CiA 301: initiate with the size, 7-byte segments with an
// alternating toggle bit); the client checks the toggle bit and the announced size of what it receives
// and aborts the transfer with the standard code when either is wrong. Late answers (to an earlier,
// timed-out request) are recognised by their index/sub-index and ignored.

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/failure.hpp"

namespace stewart::canopen {

struct SdoMessage;

/// What the SDO client needs from the master: send a frame, wait for the next frame (the master keeps
/// serving heartbeats and EMCY meanwhile), and the time.
class SdoLink {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  virtual ~SdoLink() = default;
  /// Throws CanopenError when the frame cannot be sent.
  virtual void sdo_send(const can::CanFrame& frame) = 0;
  /// Next received frame before `deadline`; false at the deadline.
  virtual bool sdo_wait(can::CanFrame& frame, TimePoint deadline) = 0;
  virtual TimePoint sdo_now() = 0;
};

class SdoClient {
 public:
  /// Longest object an upload accepts [bytes]; a longer one is aborted (out of memory).
  static constexpr std::size_t kMaxBytes = 4096;

  /// `timeout` per answer awaited; `retries` extra attempts of the whole transfer after a time-out
  /// (an abort is final).
  SdoClient(SdoLink& link, std::chrono::milliseconds timeout, unsigned retries) noexcept
      : link_(link), timeout_(timeout), retries_(retries) {}

  /// Reads an object of up to 4 bytes (little-endian, zero-extended). Throws CanopenError (kSdoTimeout,
  /// kSdoAbort; a longer object is aborted with kLengthTooHigh).
  std::uint32_t upload(NodeId node, std::uint16_t index, std::uint8_t sub);
  /// Writes `size` (1..4) bytes, expedited. Throws CanopenError (kSdoTimeout, kSdoAbort).
  void download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);

  /// Reads an object of any length up to kMaxBytes (expedited or segmented, as the server offers).
  std::vector<std::uint8_t> upload_bytes(NodeId node, std::uint16_t index, std::uint8_t sub);
  /// Writes `data`: expedited for 1..4 bytes, segmented otherwise (also for 0 bytes).
  void download_bytes(NodeId node, std::uint16_t index, std::uint8_t sub,
                      const std::vector<std::uint8_t>& data);

  /// Number of attempts that timed out so far (diagnostics).
  std::uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  /// Runs `attempt` up to 1 + retries times; it returns false when an answer timed out.
  template <typename Attempt>
  void with_retries(NodeId node, std::uint16_t index, std::uint8_t sub, Attempt&& attempt);
  /// Next SDO answer of `node` before now + timeout that belongs to this transfer: an answer with this
  /// index/sub-index, or (in the segment phase, `segments`) a segment frame. nullopt on time-out.
  std::optional<SdoMessage> await(NodeId node, std::uint16_t index, std::uint8_t sub, bool segments);
  /// Aborts the transfer towards the server with `code` and throws it as kSdoAbort (detected here).
  [[noreturn]] void abort_transfer(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                                   const char* why);
  bool upload_attempt(NodeId node, std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out);
  bool download_attempt(NodeId node, std::uint16_t index, std::uint8_t sub,
                        const std::vector<std::uint8_t>& data);

  SdoLink& link_;
  std::chrono::milliseconds timeout_;
  unsigned retries_;
  std::uint64_t timeouts_ = 0;
  bool in_segments_ = false;  ///< the current attempt got past the initiate of a segmented transfer
};

}  // namespace stewart::canopen
