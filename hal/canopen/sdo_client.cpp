// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/canopen/sdo_client.hpp"

#include <fmt/format.h>

#include "hal/canopen/sdo.hpp"

namespace stewart::canopen {

namespace {
[[noreturn]] void throw_server_abort(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  Failure failure;
  failure.kind = FailureKind::kSdoAbort;
  failure.node = node;
  failure.index = index;
  failure.sub = sub;
  failure.code = code;
  throw CanopenError(failure);
}

std::uint32_t code_of(SdoAbort a) noexcept {
  return static_cast<std::uint32_t>(a);
}
}  // namespace

std::uint32_t SdoClient::upload(NodeId node, std::uint16_t index, std::uint8_t sub) {
  const std::vector<std::uint8_t> bytes = upload_bytes(node, index, sub);
  if (bytes.empty() || bytes.size() > 4) {
    Failure failure{FailureKind::kSdoAbort, node};
    failure.index = index;
    failure.sub = sub;
    failure.code = code_of(bytes.empty() ? SdoAbort::kLengthTooLow : SdoAbort::kLengthTooHigh);
    throw CanopenError(failure, fmt::format("{} (the drive sent {} bytes for a number of 1..4 bytes)",
                                            describe(failure), bytes.size()));
  }
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) value |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  return value;
}

void SdoClient::download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                         std::uint8_t size) {
  if (size < 1 || size > 4) size = 4;
  std::vector<std::uint8_t> bytes(size);
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(value >> (8 * i));
  download_bytes(node, index, sub, bytes);
}

std::vector<std::uint8_t> SdoClient::upload_bytes(NodeId node, std::uint16_t index, std::uint8_t sub) {
  std::vector<std::uint8_t> out;
  with_retries(node, index, sub, [&] { return upload_attempt(node, index, sub, out); });
  return out;
}

void SdoClient::download_bytes(NodeId node, std::uint16_t index, std::uint8_t sub,
                               const std::vector<std::uint8_t>& data) {
  with_retries(node, index, sub, [&] { return download_attempt(node, index, sub, data); });
}

template <typename Attempt>
void SdoClient::with_retries(NodeId node, std::uint16_t index, std::uint8_t sub, Attempt&& attempt) {
  bool aborted = false;
  for (unsigned k = 0; k <= retries_; ++k) {
    in_segments_ = false;
    if (attempt()) return;
    ++timeouts_;
    // A half-done segmented transfer is aborted before the next attempt starts again from the initiate.
    aborted = in_segments_;
    if (aborted) link_.sdo_send(encode_sdo_abort(node, index, sub, code_of(SdoAbort::kTimeout), true));
  }
  // Tell the server the transfer is over, so a late answer does not confuse its state.
  if (!aborted) link_.sdo_send(encode_sdo_abort(node, index, sub, code_of(SdoAbort::kTimeout), true));
  Failure failure{FailureKind::kSdoTimeout, node};
  failure.index = index;
  failure.sub = sub;
  failure.code = retries_ + 1;
  throw CanopenError(failure);
}

std::optional<SdoMessage> SdoClient::await(NodeId node, std::uint16_t index, std::uint8_t sub,
                                           bool segments) {
  const auto deadline = link_.sdo_now() + timeout_;
  can::CanFrame frame;
  while (link_.sdo_wait(frame, deadline)) {
    if (frame.id != cob::kSdoResponse + node) continue;
    const auto msg = decode_sdo(frame, true);
    if (!msg) continue;
    if (msg->kind == SdoKind::kAbort) {
      if (msg->index == index && msg->sub == sub) return msg;
      continue;  // the end of an earlier transfer
    }
    const bool segment_kind =
        msg->kind == SdoKind::kUploadSegment || msg->kind == SdoKind::kDownloadSegmentResponse;
    if (segments ? segment_kind : (!segment_kind && msg->index == index && msg->sub == sub)) return msg;
  }
  return std::nullopt;
}

void SdoClient::abort_transfer(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                               const char* why) {
  link_.sdo_send(encode_sdo_abort(node, index, sub, code, true));
  Failure failure{FailureKind::kSdoAbort, node};
  failure.index = index;
  failure.sub = sub;
  failure.code = code;
  throw CanopenError(failure, fmt::format("{} (aborted by the master: {})", describe(failure), why));
}

bool SdoClient::upload_attempt(NodeId node, std::uint16_t index, std::uint8_t sub,
                               std::vector<std::uint8_t>& out) {
  out.clear();
  link_.sdo_send(encode_sdo_upload(node, index, sub));
  std::optional<SdoMessage> msg;
  for (;;) {
    msg = await(node, index, sub, false);
    if (!msg) return false;
    if (msg->kind == SdoKind::kAbort) throw_server_abort(node, index, sub, msg->value);
    if (msg->kind == SdoKind::kUploadResponse || msg->kind == SdoKind::kUploadInitiateResponse) break;
    // a download response with our index: a late answer to an earlier write of the same object
  }
  if (msg->kind == SdoKind::kUploadResponse) {
    for (std::size_t i = 0; i < msg->size; ++i)
      out.push_back(static_cast<std::uint8_t>(msg->value >> (8 * i)));
    return true;
  }
  const bool sized = msg->size_indicated;
  const std::uint32_t total = msg->value;
  if (sized && total > kMaxBytes) {
    abort_transfer(node, index, sub, code_of(SdoAbort::kOutOfMemory),
                   fmt::format("{} bytes announced, at most {} accepted", total, kMaxBytes).c_str());
  }
  in_segments_ = true;
  bool toggle = false;
  for (;;) {
    link_.sdo_send(encode_sdo_upload_segment_request(node, toggle));
    const auto seg = await(node, index, sub, true);
    if (!seg) return false;
    if (seg->kind == SdoKind::kAbort) throw_server_abort(node, index, sub, seg->value);
    if (seg->kind != SdoKind::kUploadSegment) {
      abort_transfer(node, index, sub, code_of(SdoAbort::kBadCommand), "expected an upload segment");
    }
    if (seg->toggle != toggle) {
      abort_transfer(node, index, sub, code_of(SdoAbort::kToggleBit),
                     fmt::format("segment {} came with toggle bit {}", out.size() / kSdoSegmentBytes,
                                 seg->toggle ? 1 : 0)
                         .c_str());
    }
    out.insert(out.end(), seg->segment.begin(), seg->segment.begin() + seg->size);
    if (out.size() > kMaxBytes || (sized && out.size() > total)) {
      abort_transfer(node, index, sub, code_of(sized ? SdoAbort::kLengthTooHigh : SdoAbort::kOutOfMemory),
                     fmt::format("{} bytes received, {} announced", out.size(), total).c_str());
    }
    if (seg->last) break;
    toggle = !toggle;
  }
  if (sized && out.size() != total) {
    abort_transfer(node, index, sub, code_of(SdoAbort::kLengthTooLow),
                   fmt::format("{} bytes received, {} announced", out.size(), total).c_str());
  }
  return true;
}

bool SdoClient::download_attempt(NodeId node, std::uint16_t index, std::uint8_t sub,
                                 const std::vector<std::uint8_t>& data) {
  const bool expedited = !data.empty() && data.size() <= 4;
  if (expedited) {
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < data.size(); ++i) value |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    link_.sdo_send(encode_sdo_download(node, index, sub, value, static_cast<std::uint8_t>(data.size())));
  } else {
    link_.sdo_send(encode_sdo_download_initiate(node, index, sub, static_cast<std::uint32_t>(data.size())));
  }
  for (;;) {
    const auto msg = await(node, index, sub, false);
    if (!msg) return false;
    if (msg->kind == SdoKind::kAbort) throw_server_abort(node, index, sub, msg->value);
    if (msg->kind == SdoKind::kDownloadResponse) break;
    // an upload response with our index: a late answer to an earlier read of the same object
  }
  if (expedited) return true;
  in_segments_ = true;
  bool toggle = false;
  std::size_t at = 0;
  do {
    const std::size_t n = std::min(kSdoSegmentBytes, data.size() - at);
    const bool last = at + n == data.size();
    link_.sdo_send(encode_sdo_download_segment(node, toggle, data.data() + at, n, last));
    const auto seg = await(node, index, sub, true);
    if (!seg) return false;
    if (seg->kind == SdoKind::kAbort) throw_server_abort(node, index, sub, seg->value);
    if (seg->kind != SdoKind::kDownloadSegmentResponse) {
      abort_transfer(node, index, sub, code_of(SdoAbort::kBadCommand),
                     "expected a download segment confirmation");
    }
    if (seg->toggle != toggle) {
      abort_transfer(node, index, sub, code_of(SdoAbort::kToggleBit),
                     fmt::format("confirmation of segment {} came with toggle bit {}", at / kSdoSegmentBytes,
                                 seg->toggle ? 1 : 0)
                         .c_str());
    }
    at += n;
    toggle = !toggle;
  } while (at < data.size());
  return true;
}

}  // namespace stewart::canopen
