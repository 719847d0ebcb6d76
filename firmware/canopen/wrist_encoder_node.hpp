#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/od.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "firmware/core/reset_reason.hpp"
#include "hal/can_port.hpp"

// The ERM's passive-wrist encoder node (default node id 5): reads theta4 and theta5 and
// publishes them at every SYNC.  A CANopen node application like DriveNode (no heap, no
// clock reads, never blocks, hal:: only): the host's wrist_node executable, the whole-ERM
// simulation and its processor-in-the-loop image run this code, as a wrist board would.
//
// Bus interface (CANopen, predefined connection set):
//   boot-up / heartbeat   0x700+id, 1 byte (NMT state); heartbeat every 0x1017 ms
//   NMT                   0x000: start, stop, pre-operational, reset node / communication
//   TPDO1                 0x180+id, DLC 8, sent on every SYNC in NMT operational:
//                           bytes 0..3  theta4, INTEGER32, micro-radians (0x6064 sub 1 style)
//                           bytes 4..7  theta5, INTEGER32, micro-radians
//                         (beta = -theta5 and alpha = theta2 + theta3 + theta4: ERM eq. 14)
//   SDO server            0x600+id / 0x580+id, objects (eds/wrist.eds describes them):
//     1000/0 device type U32 ro 0 (no device profile: two encoders, not a CiA 406 encoder)
//     1001/0 error register U8 ro 0 (the node has no fault of its own)
//     1017/0 producer heartbeat time U16 rw 100 ms
//     1018/1-4 identity U32 ro (vendor 0, product 0x405, revision 1.0, serial = node id)
//     2100/1 theta4 INTEGER32 ro micro-radians, 2100/2 theta5 INTEGER32 ro
//     2101/0 TPDOs sent U32 ro
//     2020/0 reason of the last reset U8 ro (fw::ResetReason, as on every ERM node)
// Bad frames (wrong DLC, NMT for another node, unknown COB-IDs) are counted, never acted on.
namespace canopen {

struct WristObjects {
  uint32_t device_type;
  uint32_t vendor_id;
  uint32_t product_code;
  uint32_t revision;
  uint32_t serial;
  uint16_t hb_producer_ms;
  uint8_t error_register;
  uint8_t identity_count;
  uint8_t angles_count;
  int32_t theta4_urad;
  int32_t theta5_urad;
  uint32_t tpdos_sent;
  uint8_t reset_reason;
};

struct WristCounters {
  uint32_t frames = 0;
  uint32_t syncs = 0;
  uint32_t tpdos = 0;
  uint32_t bad_dlc = 0;
  uint32_t nmt_other_node = 0;
  uint32_t nmt_bad = 0;
  uint32_t unknown_cob_id = 0;
  uint32_t tx_failed = 0;
};

constexpr uint32_t kWristProductCode = 0x00000405;
constexpr uint32_t kWristRevision = 0x00010000;
extern const OdTable kWristOd;

class WristEncoderNode {
 public:
  static constexpr uint8_t kDefaultNodeId = 5;
  static constexpr uint8_t kTpdoLength = 8;
  static constexpr int kMaxFramesPerPoll = 16;

  WristEncoderNode(uint8_t node_id, hal::CanPort* can);

  // Power-on / reset: objects to defaults, boot-up frame, NMT pre-operational; `reason` in 0x2020.
  void Boot(uint64_t now_us, fw::ResetReason reason = fw::ResetReason::kPowerOn);
  // Latest encoder angles (rad), sampled into the next TPDO.
  void SetAngles(float theta4_rad, float theta5_rad);
  // Receives up to kMaxFramesPerPoll frames, answers, sends heartbeat when due.
  void Step(uint64_t now_us);
  void HandleFrame(const hal::CanFrame& f, uint64_t now_us);

  canopen::NmtState nmt_state() const { return nmt_; }
  const WristCounters& counters() const { return counters_; }
  uint8_t node_id() const { return node_id_; }

 private:
  void Send(const hal::CanFrame& f);

  uint8_t node_id_;
  hal::CanPort* can_;
  WristObjects od_{};
  canopen::SdoServer sdo_;
  canopen::HeartbeatProducer hb_;
  canopen::NmtState nmt_ = canopen::NmtState::kInitialising;
  WristCounters counters_;
};

// Encodes / decodes the wrist TPDO (for the master, tools and tests).
hal::CanFrame EncodeWristTpdo(uint8_t node_id, int32_t theta4_urad, int32_t theta5_urad);
bool DecodeWristTpdo(const hal::CanFrame& f, uint8_t node_id, int32_t* theta4_urad,
                     int32_t* theta5_urad);

}  // namespace canopen
