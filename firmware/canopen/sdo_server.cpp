#include "firmware/canopen/sdo_server.hpp"

#include <cstring>

namespace canopen {

namespace {
// Client command specifiers (byte 0, bits 7..5).
constexpr uint8_t kCcsDownloadSegment = 0;
constexpr uint8_t kCcsInitiateDownload = 1;
constexpr uint8_t kCcsInitiateUpload = 2;
constexpr uint8_t kCcsUploadSegment = 3;
constexpr uint8_t kCcsAbort = 4;
constexpr uint8_t kToggle = 0x10;
constexpr size_t kSegmentBytes = 7;

hal::CanFrame Reply(uint8_t node_id, uint8_t cmd) {
  hal::CanFrame r = MakeFrame(static_cast<uint16_t>(kCobSdoTxBase + node_id), 8);
  r.data[0] = cmd;
  return r;
}
hal::CanFrame Reply(uint8_t node_id, uint8_t cmd, uint16_t index, uint8_t sub) {
  hal::CanFrame r = Reply(node_id, cmd);
  PutLe(&r.data[1], index, 2);
  r.data[3] = sub;
  return r;
}
}  // namespace

void SdoServer::Abort(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t code, hal::CanFrame* r) {
  *r = Reply(node_id, 0x80, index, sub);
  PutLe(&r->data[4], code, 4);
  ++counters_.aborts_sent;
  last_abort_ = code;
  segmented_ = Segmented::kNone;
}

SdoResult SdoServer::Handle(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r) {
  if (q.id != kCobSdoRxBase + node_id) return SdoResult::kNotForUs;
  if (q.rtr || q.dlc != 8) {
    ++counters_.bad_dlc;
    return SdoResult::kIgnored;
  }
  ++counters_.requests;
  const uint8_t ccs = static_cast<uint8_t>(q.data[0] >> 5);
  const uint16_t index = GetU16(&q.data[1]);
  const uint8_t sub = q.data[3];

  if (ccs == kCcsAbort) {  // the client gave up; nothing to answer
    segmented_ = Segmented::kNone;
    return SdoResult::kIgnored;
  }
  if (ccs == kCcsUploadSegment) return UploadSegment(q, node_id, r);
  if (ccs == kCcsDownloadSegment) return DownloadSegment(q, node_id, r);
  if (ccs != kCcsInitiateDownload && ccs != kCcsInitiateUpload) {  // block transfers
    Abort(node_id, index, sub, sdo_abort::kCommandSpecifier, r);
    return SdoResult::kReplied;
  }
  segmented_ = Segmented::kNone;  // a new initiate ends whatever was unfinished

  const OdLookup found = OdFind(*table_, index, sub);
  if (found.entry == nullptr) {
    Abort(node_id, index, sub, found.kind == 2 ? sdo_abort::kNoSubIndex : sdo_abort::kNoObject, r);
    return SdoResult::kReplied;
  }
  return ccs == kCcsInitiateUpload ? InitiateUpload(*found.entry, node_id, r)
                                   : InitiateDownload(*found.entry, q, node_id, r);
}

SdoResult SdoServer::InitiateUpload(const OdEntry& e, uint8_t node_id, hal::CanFrame* r) {
  if (!OdReadable(e.access)) {
    Abort(node_id, e.index, e.sub, sdo_abort::kWriteOnly, r);
    return SdoResult::kReplied;
  }
  if (hooks_ != nullptr) hooks_->BeforeRead(e);
  const bool text = e.type == OdType::kVisibleString;
  const size_t size = text ? OdTextLength(e.text) : static_cast<size_t>(OdSize(e.type));
  if (size > 4 || size == 0) {
    // Segmented (an empty string too: expedited cannot say "0 bytes").
    *r = Reply(node_id, 0x41, e.index, e.sub);  // scs=2, e=0, s=1: size in bytes 4..7
    PutLe(&r->data[4], static_cast<uint32_t>(size), 4);
    segmented_ = Segmented::kUpload;
    entry_ = &e;
    toggle_ = 0;
    offset_ = 0;
    total_ = size;
    return SdoResult::kReplied;
  }
  uint32_t v = 0;
  if (text) {
    for (size_t i = 0; i < size; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(e.text[i])) << (8 * i);
  } else {
    v = OdReadRaw(e, objects_);
  }
  // scs=2, n = 4-size unused bytes, e=1, s=1.
  *r = Reply(node_id, static_cast<uint8_t>(0x40u | (static_cast<unsigned>(4 - size) << 2) | 0x03u), e.index, e.sub);
  PutLe(&r->data[4], v, static_cast<int>(size));
  ++counters_.uploads;
  return SdoResult::kReplied;
}

SdoResult SdoServer::UploadSegment(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r) {
  if (segmented_ != Segmented::kUpload) {
    Abort(node_id, 0, 0, sdo_abort::kCommandSpecifier, r);
    return SdoResult::kReplied;
  }
  const OdEntry& e = *entry_;
  if ((q.data[0] & kToggle) != toggle_) {
    Abort(node_id, e.index, e.sub, sdo_abort::kToggleBit, r);
    return SdoResult::kReplied;
  }
  size_t n = total_ - offset_;
  if (n > kSegmentBytes) n = kSegmentBytes;
  const bool last = offset_ + n == total_;
  // scs=0, t, n = unused bytes (bits 3..1), c = last (bit 0).
  *r = Reply(node_id, static_cast<uint8_t>(toggle_ | ((kSegmentBytes - n) << 1) | (last ? 1u : 0u)));
  for (size_t i = 0; i < n; ++i) r->data[1 + i] = static_cast<uint8_t>(e.text[offset_ + i]);
  offset_ += n;
  toggle_ ^= kToggle;
  if (last) {
    segmented_ = Segmented::kNone;
    ++counters_.uploads;
  }
  return SdoResult::kReplied;
}

SdoResult SdoServer::InitiateDownload(const OdEntry& e, const hal::CanFrame& q, uint8_t node_id,
                                      hal::CanFrame* r) {
  const uint8_t cmd = q.data[0];
  const bool expedited = (cmd & 0x02u) != 0;
  const bool size_indicated = (cmd & 0x01u) != 0;
  if (!OdWritable(e.access)) {
    Abort(node_id, e.index, e.sub, sdo_abort::kReadOnly, r);
    return SdoResult::kReplied;
  }
  const int size = OdSize(e.type);
  if (!expedited) {
    const uint32_t indicated = size_indicated ? GetLe(&q.data[4], 4) : 0;
    if (size_indicated && indicated != static_cast<uint32_t>(size)) {
      Abort(node_id, e.index, e.sub, sdo_abort::kLengthMismatch, r);
      return SdoResult::kReplied;
    }
    *r = Reply(node_id, 0x60, e.index, e.sub);
    segmented_ = Segmented::kDownload;
    entry_ = &e;
    toggle_ = 0;
    offset_ = 0;
    total_ = indicated;
    return SdoResult::kReplied;
  }
  if (size_indicated) {
    const int n = (cmd >> 2) & 0x03;
    if (4 - n != size) {
      Abort(node_id, e.index, e.sub, sdo_abort::kLengthMismatch, r);
      return SdoResult::kReplied;
    }
  }
  return Store(e, GetLe(&q.data[4], size), node_id, 0x60, r);
}

SdoResult SdoServer::DownloadSegment(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r) {
  if (segmented_ != Segmented::kDownload) {
    Abort(node_id, 0, 0, sdo_abort::kCommandSpecifier, r);
    return SdoResult::kReplied;
  }
  const OdEntry& e = *entry_;
  const uint8_t cmd = q.data[0];
  const uint8_t t = cmd & kToggle;
  if (t != toggle_) {
    Abort(node_id, e.index, e.sub, sdo_abort::kToggleBit, r);
    return SdoResult::kReplied;
  }
  const size_t n = kSegmentBytes - ((cmd >> 1) & 0x07u);
  const bool last = (cmd & 0x01u) != 0;
  const auto size = static_cast<size_t>(OdSize(e.type));
  if (offset_ + n > size) {
    Abort(node_id, e.index, e.sub, sdo_abort::kLengthTooHigh, r);
    return SdoResult::kReplied;
  }
  for (size_t i = 0; i < n; ++i) buffer_[offset_ + i] = q.data[1 + i];
  offset_ += n;
  toggle_ ^= kToggle;
  const auto reply = static_cast<uint8_t>(0x20u | t);  // scs=1, the segment's toggle
  if (!last) {
    *r = Reply(node_id, reply);
    return SdoResult::kReplied;
  }
  segmented_ = Segmented::kNone;
  if (offset_ != size || (total_ != 0 && total_ != offset_)) {
    Abort(node_id, e.index, e.sub, sdo_abort::kLengthTooLow, r);
    return SdoResult::kReplied;
  }
  const SdoResult res = Store(e, GetLe(buffer_, static_cast<int>(size)), node_id, reply, r);
  if (r->data[0] == reply) std::memset(&r->data[1], 0, 7);  // a segment reply has no multiplexer
  return res;
}

SdoResult SdoServer::Store(const OdEntry& e, uint32_t raw, uint8_t node_id, uint8_t reply_cmd,
                           hal::CanFrame* r) {
  uint32_t code = OdCheckValue(e, raw);
  if (code == 0 && hooks_ != nullptr) code = hooks_->BeforeWrite(e, raw);
  if (code != 0) {
    Abort(node_id, e.index, e.sub, code, r);
    return SdoResult::kReplied;
  }
  OdWriteRaw(e, objects_, raw);
  if (hooks_ != nullptr) hooks_->AfterWrite(e);
  *r = Reply(node_id, reply_cmd, e.index, e.sub);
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
  } else if (cmd == 0x41 || cmd == 0x40) {
    r.kind = SdoReply::kUploadSegmented;
    r.value = cmd == 0x41 ? GetLe(&f.data[4], 4) : 0;
  } else if ((cmd & 0xE0u) == 0x00u) {
    r.kind = SdoReply::kUploadSegment;
    r.size = 7 - ((cmd >> 1) & 0x07);
    r.last = (cmd & 0x01u) != 0;
    r.value = GetLe(&f.data[1], 4);
  } else if ((cmd & 0xEFu) == 0x20u) {
    r.kind = SdoReply::kDownloadSegmentOk;
  }
  return r;
}

}  // namespace canopen
