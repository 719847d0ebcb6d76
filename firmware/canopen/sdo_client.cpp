#include "firmware/canopen/sdo_client.hpp"

namespace canopen {

bool SdoClient::StartUpload(uint8_t node, uint16_t index, uint8_t sub, uint64_t now_us, hal::CanFrame* out) {
  if (Busy() || !ValidNodeId(node)) return false;
  *out = SdoUploadRequest(node, index, sub);
  Begin(true, node, index, sub, now_us);
  return true;
}

bool SdoClient::StartDownload(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size,
                              uint64_t now_us, hal::CanFrame* out) {
  if (Busy() || !ValidNodeId(node) || size < 1 || size > 4) return false;
  *out = SdoDownloadRequest(node, index, sub, value, size);
  Begin(false, node, index, sub, now_us);
  return true;
}

void SdoClient::Begin(bool upload, uint8_t node, uint16_t index, uint8_t sub, uint64_t now_us) {
  upload_ = upload;
  node_ = node;
  index_ = index;
  sub_ = sub;
  started_us_ = now_us;
  value_ = abort_ = 0;
  result_ = Result::kPending;
}

bool SdoClient::OnFrame(const hal::CanFrame& f) {
  if (!Busy() || f.id != kCobSdoTxBase + node_) return false;
  const SdoReply r = ParseSdoReply(f, node_);
  if (r.kind == SdoReply::kInvalid) {
    result_ = Result::kProtocol;
    return true;
  }
  if (r.index != index_ || r.sub != sub_) return false;  // a stale answer to something else
  switch (r.kind) {
    case SdoReply::kAbort:
      abort_ = r.value;
      result_ = Result::kAborted;
      break;
    case SdoReply::kUploadOk:
      value_ = r.value;
      result_ = upload_ ? Result::kDone : Result::kProtocol;
      break;
    case SdoReply::kDownloadOk:
      result_ = upload_ ? Result::kProtocol : Result::kDone;
      break;
    default:
      result_ = Result::kProtocol;
      break;
  }
  return true;
}

bool SdoClient::Poll(uint64_t now_us) {
  if (!Busy() || now_us - started_us_ < timeout_us_) return false;
  abort_ = sdo_abort::kTimeout;
  result_ = Result::kTimeout;
  return true;
}

}  // namespace canopen
