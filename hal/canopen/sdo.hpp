#pragma once
// Expedited SDO frames (CiA 301): download (write) and upload (read) of up to 4 bytes, and abort with
// the standard abort codes. Only the expedited transfer is used: every object stewartd configures is
// 4 bytes or less. Encoders and decoders are RT-safe: noexcept, no allocation.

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

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   ///< client -> server, expedited write
  kDownloadResponse,  ///< server -> client, 0x60
  kUploadRequest,     ///< client -> server, 0x40
  kUploadResponse,    ///< server -> client, expedited 0x43/0x47/0x4B/0x4F (or 0x42: size not indicated)
  kAbort,             ///< either way, 0x80 + code
  kUnsupported,       ///< segmented / block transfer, or garbage
};

/// One decoded expedited SDO message.
struct SdoMessage {
  SdoKind kind = SdoKind::kUnsupported;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 0;    ///< data bytes 1..4 (download request / upload response)
  std::uint32_t value = 0;  ///< little-endian data, zero-extended; abort code for kAbort
  std::uint8_t command = 0; ///< raw command byte (for diagnostics)
};

/// Download request: 0x23/0x27/0x2B/0x2F for 4/3/2/1 bytes. `size` outside 1..4 is clamped to 4.
can::CanFrame encode_sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                  std::uint8_t size) noexcept;
can::CanFrame encode_sdo_download_response(NodeId node, std::uint16_t index, std::uint8_t sub) noexcept;
can::CanFrame encode_sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub) noexcept;
can::CanFrame encode_sdo_upload_response(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                         std::uint8_t size) noexcept;
/// Abort frame. `to_server` = true: client -> server (0x600 + node), else server -> client (0x580 + node).
can::CanFrame encode_sdo_abort(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                               bool to_server) noexcept;

/// Decodes the 8 data bytes of an SDO frame (the caller checks the COB-ID and direction).
/// `from_server` selects how command byte 0x60 / 0x4x is read. nullopt when dlc != 8.
std::optional<SdoMessage> decode_sdo(const can::CanFrame& frame, bool from_server) noexcept;

}  // namespace stewart::canopen
