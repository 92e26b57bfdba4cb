#include "hal/canopen/sdo_client.hpp"

#include "hal/canopen/sdo.hpp"

namespace stewart::canopen {

std::uint32_t SdoClient::upload(NodeId node, std::uint16_t index, std::uint8_t sub) {
  return transfer(node, encode_sdo_upload(node, index, sub), true);
}

void SdoClient::download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  transfer(node, encode_sdo_download(node, index, sub, value, size), false);
}

std::uint32_t SdoClient::transfer(NodeId node, const can::CanFrame& request, bool upload) {
  const auto index = static_cast<std::uint16_t>(request.data[1] | (request.data[2] << 8));
  const std::uint8_t sub = request.data[3];
  Failure failure;
  failure.node = node;
  failure.index = index;
  failure.sub = sub;
  for (unsigned attempt = 0; attempt <= retries_; ++attempt) {
    link_.sdo_send(request);
    const auto deadline = link_.sdo_now() + timeout_;
    can::CanFrame frame;
    while (link_.sdo_wait(frame, deadline)) {
      if (frame.id != cob::kSdoResponse + node) continue;
      const auto msg = decode_sdo(frame, true);
      if (!msg || msg->index != index || msg->sub != sub) continue;  // late answer to another request
      switch (msg->kind) {
        case SdoKind::kAbort:
          failure.kind = FailureKind::kSdoAbort;
          failure.code = msg->value;
          throw CanopenError(failure);
        case SdoKind::kDownloadResponse:
          if (!upload) return 0;
          break;
        case SdoKind::kUploadResponse:
          if (upload) return msg->value;
          break;
        default:
          if (upload && (msg->command & 0xE0) == 0x40) {
            // segmented upload offered: this client only does expedited transfers
            link_.sdo_send(encode_sdo_abort(node, index, sub, static_cast<std::uint32_t>(SdoAbort::kBadCommand), true));
            failure.kind = FailureKind::kSdoAbort;
            failure.code = static_cast<std::uint32_t>(SdoAbort::kBadCommand);
            throw CanopenError(failure, describe(failure) + " (the drive offered a segmented transfer)");
          }
          break;
      }
    }
    ++timeouts_;
  }
  // Tell the server the transfer is over, so a late answer does not confuse its state.
  link_.sdo_send(encode_sdo_abort(node, index, sub, static_cast<std::uint32_t>(SdoAbort::kTimeout), true));
  failure.kind = FailureKind::kSdoTimeout;
  failure.code = retries_ + 1;
  throw CanopenError(failure);
}

}  // namespace stewart::canopen
