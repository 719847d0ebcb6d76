#include "firmware/canopen/sdo_server.hpp"

namespace canopen {

namespace {
// Command specifiers (byte 0, bits 7..5).
constexpr uint8_t kCcsDownloadSegment = 0;
constexpr uint8_t kCcsInitiateDownload = 1;
constexpr uint8_t kCcsInitiateUpload = 2;
constexpr uint8_t kCcsAbort = 4;
}  // namespace

void SdoServer::Abort(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t code, hal::CanFrame* r) {
  *r = MakeFrame(static_cast<uint16_t>(kCobSdoTxBase + node_id), 8);
  r->data[0] = 0x80;
  PutLe(&r->data[1], index, 2);
  r->data[3] = sub;
  PutLe(&r->data[4], code, 4);
  ++counters_.aborts_sent;
  last_abort_ = code;
}

SdoResult SdoServer::Handle(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r) {
  if (q.id != kCobSdoRxBase + node_id) return SdoResult::kNotForUs;
  if (q.rtr || q.dlc != 8) {
    ++counters_.bad_dlc;
    return SdoResult::kIgnored;
  }
  ++counters_.requests;
  const uint8_t cmd = q.data[0];
  const uint8_t ccs = static_cast<uint8_t>(cmd >> 5);
  const uint16_t index = GetU16(&q.data[1]);
  const uint8_t sub = q.data[3];

  if (ccs == kCcsAbort) return SdoResult::kIgnored;  // the client gave up; nothing to answer
  if (ccs != kCcsInitiateDownload && ccs != kCcsInitiateUpload) {
    // Segment and block protocols: we never start a segmented transfer, so any segment
    // request is out of sequence; blocks are not supported.
    (void)kCcsDownloadSegment;
    Abort(node_id, index, sub, sdo_abort::kCommandSpecifier, r);
    return SdoResult::kReplied;
  }

  const OdLookup found = OdFind(*table_, index, sub);
  if (found.entry == nullptr) {
    Abort(node_id, index, sub, found.kind == 2 ? sdo_abort::kNoSubIndex : sdo_abort::kNoObject, r);
    return SdoResult::kReplied;
  }
  const OdEntry& e = *found.entry;
  const int size = OdSize(e.type);

  if (ccs == kCcsInitiateUpload) {
    if (!OdReadable(e.access)) {
      Abort(node_id, index, sub, sdo_abort::kWriteOnly, r);
      return SdoResult::kReplied;
    }
    if (hooks_ != nullptr) hooks_->BeforeRead(e);
    const uint32_t v = OdReadRaw(e, objects_);
    *r = MakeFrame(static_cast<uint16_t>(kCobSdoTxBase + node_id), 8);
    // scs=2, n = 4-size unused bytes, e=1, s=1.
    r->data[0] = static_cast<uint8_t>(0x40u | (static_cast<unsigned>(4 - size) << 2) | 0x03u);
    PutLe(&r->data[1], index, 2);
    r->data[3] = sub;
    PutLe(&r->data[4], v, size);
    ++counters_.uploads;
    return SdoResult::kReplied;
  }

  // Initiate download.
  const bool expedited = (cmd & 0x02u) != 0;
  const bool size_indicated = (cmd & 0x01u) != 0;
  if (!expedited) {
    Abort(node_id, index, sub, sdo_abort::kCommandSpecifier, r);
    return SdoResult::kReplied;
  }
  if (!OdWritable(e.access)) {
    Abort(node_id, index, sub, sdo_abort::kReadOnly, r);
    return SdoResult::kReplied;
  }
  if (size_indicated) {
    const int n = (cmd >> 2) & 0x03;
    if (4 - n != size) {
      Abort(node_id, index, sub, sdo_abort::kLengthMismatch, r);
      return SdoResult::kReplied;
    }
  }
  const uint32_t raw = GetLe(&q.data[4], size);
  uint32_t code = OdCheckValue(e, raw);
  if (code == 0 && hooks_ != nullptr) code = hooks_->BeforeWrite(e, raw);
  if (code != 0) {
    Abort(node_id, index, sub, code, r);
    return SdoResult::kReplied;
  }
  OdWriteRaw(e, objects_, raw);
  if (hooks_ != nullptr) hooks_->AfterWrite(e);
  *r = MakeFrame(static_cast<uint16_t>(kCobSdoTxBase + node_id), 8);
  r->data[0] = 0x60;
  PutLe(&r->data[1], index, 2);
  r->data[3] = sub;
  ++counters_.downloads;
  return SdoResult::kReplied;
}

hal::CanFrame SdoUploadRequest(uint8_t node_id, uint16_t index, uint8_t sub) {
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobSdoRxBase + node_id), 8);
  f.data[0] = 0x40;
  PutLe(&f.data[1], index, 2);
  f.data[3] = sub;
  return f;
}

hal::CanFrame SdoDownloadRequest(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value, int size) {
  if (size < 1) size = 1;
  if (size > 4) size = 4;
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobSdoRxBase + node_id), 8);
  f.data[0] = static_cast<uint8_t>(0x20u | (static_cast<unsigned>(4 - size) << 2) | 0x03u);
  PutLe(&f.data[1], index, 2);
  f.data[3] = sub;
  PutLe(&f.data[4], value, size);
  return f;
}

SdoReply ParseSdoReply(const hal::CanFrame& f, uint8_t node_id) {
  SdoReply r;
  if (f.id != kCobSdoTxBase + node_id || f.rtr || f.dlc != 8) return r;
  r.index = GetU16(&f.data[1]);
  r.sub = f.data[3];
  const uint8_t cmd = f.data[0];
  if (cmd == 0x80) {
    r.kind = SdoReply::kAbort;
    r.value = GetLe(&f.data[4], 4);
  } else if (cmd == 0x60) {
    r.kind = SdoReply::kDownloadOk;
  } else if ((cmd & 0xE0u) == 0x40u && (cmd & 0x02u) != 0) {
    r.kind = SdoReply::kUploadOk;
    r.size = (cmd & 0x01u) != 0 ? 4 - ((cmd >> 2) & 0x03) : 0;
    r.value = GetLe(&f.data[4], r.size != 0 ? r.size : 4);
  }
  return r;
}

}  // namespace canopen
