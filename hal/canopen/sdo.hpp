// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// SDO frames (CiA 301 7.2.4.3): expedited download (write) and upload (read) of up to 4 bytes, the
// segmented transfer for longer objects (strings, domains: an initiate frame with the size, then
// segments of up to 7 bytes with an alternating toggle bit, each confirmed), and abort with the
// standard abort codes. Block transfer is not used. Encoders and decoders are RT-safe: noexcept, no
// allocation.

#include <array>
#include <cstdint>
#include <optional>

#include "hal/can/can_frame.hpp"
#include "hal/canopen/cob_id.hpp"

namespace stewart::canopen {

/// Standard SDO abort codes (CiA 301 table 22).
enum class SdoAbort : std::uint32_t {
  kToggleBit = 0x05030000,
  kTimeout = 0x05040000,
  kBadCommand = 0x05040001,
  kOutOfMemory = 0x05040005,
  kUnsupportedAccess = 0x06010000,
  kWriteOnly = 0x06010001,
  kReadOnly = 0x06010002,
  kNoObject = 0x06020000,
  kNotMappable = 0x06040041,
  kPdoTooLong = 0x06040042,
  kParameterIncompatible = 0x06040043,
  kInternalIncompatible = 0x06040047,
  kHardwareError = 0x06060000,
  kLengthMismatch = 0x06070010,
  kLengthTooHigh = 0x06070012,
  kLengthTooLow = 0x06070013,
  kNoSubIndex = 0x06090011,
  kBadValue = 0x06090030,
  kValueTooHigh = 0x06090031,
  kValueTooLow = 0x06090032,
  kMaxBelowMin = 0x06090036,
  kNoResource = 0x060A0023,
  kGeneral = 0x08000000,
  kCannotStore = 0x08000020,
  kLocalControl = 0x08000021,
  kWrongState = 0x08000022,
  kNoDictionary = 0x08000023,
  kNoData = 0x08000024,
};

/// Text of a standard abort code, or "unknown abort code" (never null). RT-safe.
const char* sdo_abort_name(std::uint32_t code) noexcept;

/// Data bytes in one segment frame (bytes 1..7 of the frame).
inline constexpr std::size_t kSdoSegmentBytes = 7;

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   ///< client -> server, expedited write 0x23/0x27/0x2B/0x2F (0x22: size not indicated)
  kDownloadInitiate,  ///< client -> server, segmented write 0x21 (size in `value`) or 0x20
  kDownloadResponse,  ///< server -> client, 0x60 (to either initiate)
  kDownloadSegment,   ///< client -> server, 0x00..0x1F: toggle, bytes, last
  kDownloadSegmentResponse,  ///< server -> client, 0x20 / 0x30 (toggle)
  kUploadRequest,            ///< client -> server, 0x40
  kUploadResponse,          ///< server -> client, expedited 0x43/0x47/0x4B/0x4F (or 0x42: size not indicated)
  kUploadInitiateResponse,  ///< server -> client, segmented 0x41 (size in `value`) or 0x40
  kUploadSegmentRequest,    ///< client -> server, 0x60 / 0x70 (toggle)
  kUploadSegment,           ///< server -> client, 0x00..0x1F: toggle, bytes, last
  kAbort,                   ///< either way, 0x80 + code
  kUnsupported,             ///< block transfer, or garbage
};

/// One decoded SDO message. Segment frames carry no index / sub-index (both 0 here).
struct SdoMessage {
  SdoKind kind = SdoKind::kUnsupported;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 0;        ///< data bytes 1..4 (expedited) or 0..7 (segment)
  std::uint32_t value = 0;      ///< little-endian data, zero-extended; abort code for kAbort; total size for
                                ///< a segmented initiate with size_indicated
  bool size_indicated = false;  ///< initiate frames: the s bit
  bool toggle = false;          ///< segment frames and their confirmations: the t bit
  bool last = false;            ///< segment frames: the c bit (no more segments)
  std::array<std::uint8_t, kSdoSegmentBytes> segment{};  ///< segment frames: the data (first `size` valid)
  std::uint8_t command = 0;                              ///< raw command byte (for diagnostics)
};

/// Download request: 0x23/0x27/0x2B/0x2F for 4/3/2/1 bytes. `size` outside 1..4 is clamped to 4.
can::CanFrame encode_sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                  std::uint8_t size) noexcept;
can::CanFrame encode_sdo_download_response(NodeId node, std::uint16_t index, std::uint8_t sub) noexcept;
can::CanFrame encode_sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub) noexcept;
can::CanFrame encode_sdo_upload_response(NodeId node, std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t value, std::uint8_t size) noexcept;
/// Abort frame. `to_server` = true: client -> server (0x600 + node), else server -> client (0x580 + node).
can::CanFrame encode_sdo_abort(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                               bool to_server) noexcept;

// ---- segmented transfer (more than 4 bytes) ----
/// Initiate a segmented download of `total` bytes: 0x21, size in bytes 4..7.
can::CanFrame encode_sdo_download_initiate(NodeId node, std::uint16_t index, std::uint8_t sub,
                                           std::uint32_t total) noexcept;
/// One download segment: `n` (0..7, clamped) bytes of `data`, `last` = no more segments.
can::CanFrame encode_sdo_download_segment(NodeId node, bool toggle, const std::uint8_t* data, std::size_t n,
                                          bool last) noexcept;
can::CanFrame encode_sdo_download_segment_response(NodeId node, bool toggle) noexcept;
/// Server's answer to an upload request of a long object: 0x41, size in bytes 4..7.
can::CanFrame encode_sdo_upload_initiate_response(NodeId node, std::uint16_t index, std::uint8_t sub,
                                                  std::uint32_t total) noexcept;
can::CanFrame encode_sdo_upload_segment_request(NodeId node, bool toggle) noexcept;
/// One upload segment (server -> client), layout as the download segment.
can::CanFrame encode_sdo_upload_segment(NodeId node, bool toggle, const std::uint8_t* data, std::size_t n,
                                        bool last) noexcept;

/// Decodes the 8 data bytes of an SDO frame (the caller checks the COB-ID and direction).
/// `from_server` selects how command byte 0x60 / 0x4x is read. nullopt when dlc != 8.
std::optional<SdoMessage> decode_sdo(const can::CanFrame& frame, bool from_server) noexcept;

}  // namespace stewart::canopen
