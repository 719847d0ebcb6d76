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

// Expedited SDO server (CiA 301 §7.2.4.3): request on 0x600+id, response on 0x580+id.
// Supported: initiate download (expedited, 1..4 bytes, size indicated or not) and initiate
// upload (answered expedited, every object is <= 4 bytes).  Anything else gets an abort:
//   segmented/block transfers          0x05040001
//   object missing / sub-index missing 0x06020000 / 0x06090011
//   write ro/const / read wo           0x06010002 / 0x06010001
//   size indicated != object size      0x06070010
//   outside the table's limits, NaN    0x06090030
//   refused by the application hook    its code (e.g. 0x08000022 wrong device state)
// A request with DLC != 8 or RTR is counted and not answered (its index can't be trusted).
class SdoServer {
 public:
  SdoServer(const OdTable* table, void* objects, OdHooks* hooks)
      : table_(table), objects_(objects), hooks_(hooks) {}

  SdoResult Handle(const hal::CanFrame& request, uint8_t node_id, hal::CanFrame* response);

  const SdoCounters& counters() const { return counters_; }
  void ClearCounters() { counters_ = SdoCounters{}; }
  uint32_t last_abort() const { return last_abort_; }

 private:
  void Abort(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t code, hal::CanFrame* r);

  const OdTable* table_;
  void* objects_;
  OdHooks* hooks_;
  SdoCounters counters_;
  uint32_t last_abort_ = 0;
};

// Client-side helpers (for the master, tests and tools): build requests, parse replies.
hal::CanFrame SdoUploadRequest(uint8_t node_id, uint16_t index, uint8_t sub);
// size 1..4 (bytes of value to send).
hal::CanFrame SdoDownloadRequest(uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value, int size);

struct SdoReply {
  enum Kind : uint8_t { kUploadOk, kDownloadOk, kAbort, kInvalid } kind = kInvalid;
  uint16_t index = 0;
  uint8_t sub = 0;
  uint32_t value = 0;     // uploaded value, or the abort code
  int size = 0;           // uploaded bytes (0 if not indicated)
};
// Parses a frame from server `node_id` (0x580+id); kInvalid if not one.
SdoReply ParseSdoReply(const hal::CanFrame& f, uint8_t node_id);

}  // namespace canopen
