#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/od.hpp"
#include "firmware/canopen/sdo_abort.hpp"

namespace canopen {

// The application's say in SDO access beyond type, access and limits: state-dependent
// refusals, cross-object checks, side effects.  Default: accept everything.
class OdHooks {
 public:
  // Called after the generic checks passed, before the value is stored.  Return an abort code
  // to refuse (nothing is stored), 0 to accept.
  virtual uint32_t BeforeWrite(const OdEntry& e, uint32_t raw) {
    (void)e;
    (void)raw;
    return 0;
  }
  // Called after the value was stored.
  virtual void AfterWrite(const OdEntry& e) { (void)e; }
  // Called before a value is read, so computed objects can be refreshed.
  virtual void BeforeRead(const OdEntry& e) { (void)e; }

 protected:
  ~OdHooks() = default;
};

enum class SdoResult : uint8_t {
  kNotForUs = 0,  // not 0x600+id: the frame is someone else's
  kIgnored,       // for us but produces no reply (bad DLC, client abort)
  kReplied,       // *response holds the reply (success or abort)
};

struct SdoCounters {
  uint32_t requests = 0;
  uint32_t aborts_sent = 0;
  uint32_t bad_dlc = 0;
  uint32_t uploads = 0;
  uint32_t downloads = 0;
};

// SDO server (CiA 301 7.2.4.3): request on 0x600+id, response on 0x580+id.
// Expedited transfers are the fast path (one request, one reply, every numeric object fits);
// segmented transfers exist for what does not fit in 4 bytes (the identity strings) and for
// configuration tools that always download segmented.  One transfer at a time; a new initiate
// abandons an unfinished segmented one (a client that restarts is obeyed, never blocked).
// Supported:
//   initiate upload       expedited (objects <= 4 bytes) or segmented (strings, size indicated)
//   upload segment        7 data bytes per segment, toggle bit checked
//   initiate download     expedited (1..4 bytes, size indicated or not) or segmented
//   download segment      the bytes are collected; the value is checked and stored only when
//                         the last segment (c = 1) arrives and the length matches
//   abort (client)        ends the transfer, not answered
// Aborts:
//   block transfers, a segment without a transfer  0x05040001
//   toggle bit wrong                               0x05030000
//   object missing / sub-index missing             0x06020000 / 0x06090011
//   write ro/const / read wo                       0x06010002 / 0x06010001
//   size indicated != object size                  0x06070010 (0x06070012/13 for segments)
//   outside the table's limits, NaN                0x06090030
//   refused by the application hook                its code (e.g. 0x08000022 wrong device state)
// A request with DLC != 8 or RTR is counted and not answered (its index can't be trusted).
class SdoServer {
 public:
  SdoServer(const OdTable* table, void* objects, OdHooks* hooks)
      : table_(table), objects_(objects), hooks_(hooks) {}

  SdoResult Handle(const hal::CanFrame& request, uint8_t node_id, hal::CanFrame* response);

  const SdoCounters& counters() const { return counters_; }
  void ClearCounters() { counters_ = SdoCounters{}; }
  uint32_t last_abort() const { return last_abort_; }
  // A segmented transfer is under way.
  bool InTransfer() const { return segmented_ != Segmented::kNone; }
  // Forgets an unfinished transfer (NMT reset communication).
  void Reset() { segmented_ = Segmented::kNone; }

 private:
  enum class Segmented : uint8_t { kNone = 0, kUpload, kDownload };

  void Abort(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t code, hal::CanFrame* r);
  SdoResult InitiateUpload(const OdEntry& e, uint8_t node_id, hal::CanFrame* r);
  SdoResult InitiateDownload(const OdEntry& e, const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r);
  SdoResult UploadSegment(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r);
  SdoResult DownloadSegment(const hal::CanFrame& q, uint8_t node_id, hal::CanFrame* r);
  // Checks and stores a complete value (expedited or the end of a segmented download).
  SdoResult Store(const OdEntry& e, uint32_t raw, uint8_t node_id, uint8_t reply_cmd, hal::CanFrame* r);

  const OdTable* table_;
  void* objects_;
  OdHooks* hooks_;
  SdoCounters counters_;
  uint32_t last_abort_ = 0;
  // The segmented transfer in progress.
  Segmented segmented_ = Segmented::kNone;
  const OdEntry* entry_ = nullptr;
  uint8_t toggle_ = 0;     // expected toggle bit of the next segment (0x10 or 0)
  size_t offset_ = 0;      // bytes moved so far
  size_t total_ = 0;       // upload: bytes of the value; download: size indicated (0: not)
  uint8_t buffer_[4] = {0, 0, 0, 0};  // download: the bytes received
};

// Client-side helpers (for the master, tests and tools): build requests, parse replies.
hal::CanFrame SdoUploadRequest(uint8_t node_id, uint16_t index, uint8_t sub);
// size 1..4 (bytes of value to send).
hal::CanFrame SdoDownloadRequest(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value, int size);

// Segmented replies: kUploadSegmented (initiate, value = size indicated), kUploadSegment
// (value = its first 4 data bytes, size = data bytes in it, last = c bit; index/sub are not in
// a segment), kDownloadSegmentOk.
struct SdoReply {
  enum Kind : uint8_t {
    kUploadOk, kDownloadOk, kAbort, kInvalid, kUploadSegmented, kUploadSegment, kDownloadSegmentOk
  } kind = kInvalid;
  bool last = false;
  uint16_t index = 0;
  uint8_t sub = 0;
  uint32_t value = 0;     // uploaded value, or the abort code
  int size = 0;           // uploaded bytes (0 if not indicated)
};
// Parses a frame from server `node_id` (0x580+id); kInvalid if not one.
SdoReply ParseSdoReply(const hal::CanFrame& f, uint8_t node_id);

}  // namespace canopen
