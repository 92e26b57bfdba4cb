#pragma once
// Blocking expedited SDO client (set-up code: may block, allocate and throw; never used on the RT
// thread, and by the master only outside Operational). One transfer at a time per client. Late
// answers (to an earlier, timed-out request) are recognised by their index/sub-index and ignored.

#include <chrono>
#include <cstdint>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/failure.hpp"

namespace stewart::canopen {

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
  /// `timeout` per attempt; `retries` extra attempts after a time-out (an abort is final).
  SdoClient(SdoLink& link, std::chrono::milliseconds timeout, unsigned retries) noexcept
      : link_(link), timeout_(timeout), retries_(retries) {}

  /// Reads an object of up to 4 bytes. Throws CanopenError (kSdoTimeout, kSdoAbort).
  std::uint32_t upload(NodeId node, std::uint16_t index, std::uint8_t sub);
  /// Writes `size` (1..4) bytes. Throws CanopenError (kSdoTimeout, kSdoAbort).
  void download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);

  /// Number of attempts that timed out so far (diagnostics).
  std::uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  std::uint32_t transfer(NodeId node, const can::CanFrame& request, bool upload);

  SdoLink& link_;
  std::chrono::milliseconds timeout_;
  unsigned retries_;
  std::uint64_t timeouts_ = 0;
};

}  // namespace stewart::canopen
