#pragma once
#include <cstdint>

#include "firmware/canopen/od.hpp"

// Object dictionary of the ERM master node (node id 1), as described by eds/master.eds:
// identity, heartbeat producer/consumer, SYNC production, and the host command / telemetry
// PDOs of firmware/apps/erm_host_protocol.hpp (static mapping, all 8 bytes):
//
//   PDO    COB-ID      trans. type          object (sub: field)
//   RPDO1  0x200+id    0xFF event-driven    0x2200 host command: 1 type U8, 2 sequence U8,
//                                                  3..8 payload bytes 2..7 U8
//   TPDO1  0x180+id    10 (every 10th SYNC) 0x2210 pose: 1 alpha I16 0.01 deg, 2 beta I16
//                                                  0.01 deg, 3 rho estimate U16 0.01 mm,
//                                                  4 controller mode U8, 5 master state U8
//   TPDO2  0x280+id    10 (every 10th SYNC) 0x2211 status: 1 first fault U8, 2 active faults
//                                                  U8, 3 refused commands U16, 4 last refusal
//                                                  U8, 5 last sequence U8, 6 last result U8,
//                                                  7 bad host frames U8
// erm_master::ErmMasterNode mirrors the telemetry into 0x2210/0x2211 and the last host command
// into 0x2200 before every SDO read.
// TODO(master application): RPDOs consuming the drives' TPDO1 (0x182..0x184) and the wrist
// node's TPDO1 (0x185) (the master decodes them in code, not through mapping objects); the NMT
// slave assignment (0x1F81).  Add them here and in master.eds together.
//
//  index  sub  name                              type  access  default
//  1000   0    device type                       U32   ro      0x00000000  (no device profile)
//  1001   0    error register                    U8    ro      0
//  1005   0    COB-ID SYNC                       U32   const   0x40000080  (bit 30: producer)
//  1006   0    communication cycle period (us)   U32   ro      2000        (500 Hz SYNC; the controller's period)
//  1016   0-4  consumer heartbeat: drives 2,3,4, wrist 5, 250 ms each (rw, not while starting/enabling/running)
//  1017   0    producer heartbeat time (ms)      U16   rw      50
//  1018   0-4  identity
//  1400/1600, 1800/1A00, 1801/1A01   the PDOs above (const; TPDO COB-IDs with bit 30 set: no RTR)
//  1F80   0    NMT startup                       U32   const   0x00000001  (NMT master)
//  2020   0    reason of the last reset          U8    ro      (fw::ResetReason)
//  2021   0    boot count                        U32   ro      (boots kept by the retained block)
//  2200, 2210, 2211                  the PDO-mapped host objects above
//  2230   0-8  EMCY history                      U32   ro      node<<24 | fault<<16 | code, newest first
namespace canopen {

struct MasterObjects {
  uint32_t device_type;
  uint32_t cob_id_sync;
  uint32_t cycle_period_us;
  uint32_t hb_consumer[4];
  uint32_t vendor_id;
  uint32_t product_code;
  uint32_t revision;
  uint32_t serial;
  uint32_t nmt_startup;
  uint16_t hb_producer_ms;
  uint8_t error_register;
  uint8_t hb_consumer_count;
  uint8_t identity_count;
  // PDO communication and mapping parameters (const)
  uint32_t rpdo1_cob_id;
  uint32_t tpdo1_cob_id;
  uint32_t tpdo2_cob_id;
  uint32_t rpdo1_map[8];
  uint32_t tpdo1_map[5];
  uint32_t tpdo2_map[7];
  uint8_t rpdo1_comm_count;
  uint8_t rpdo1_type;
  uint8_t rpdo1_map_count;
  uint8_t tpdo1_comm_count;
  uint8_t tpdo1_type;
  uint8_t tpdo1_map_count;
  uint8_t tpdo2_comm_count;
  uint8_t tpdo2_type;
  uint8_t tpdo2_map_count;
  // 0x2200 host command (as last received)
  uint8_t host_count;
  uint8_t host_type;
  uint8_t host_sequence;
  uint8_t host_payload[6];
  // 0x2210 telemetry pose
  uint8_t pose_count;
  int16_t pose_alpha_cdeg;
  int16_t pose_beta_cdeg;
  uint16_t pose_rho_cmm;
  uint8_t pose_mode;
  uint8_t pose_master_state;
  // 0x2211 telemetry status
  uint8_t status_count;
  uint8_t status_first_fault;
  uint8_t status_active_faults;
  uint16_t status_refused;
  uint8_t status_last_reason;
  uint8_t status_last_sequence;
  uint8_t status_last_result;
  uint8_t status_bad_frames;
  // 0x2020 / 0x2021 reset reason (fw::ResetReason) and boots since the retained block was
  // initialised; 0x2230 the last EMCYs received (kept across master resets)
  uint8_t reset_reason;
  uint8_t emcy_history_count;
  uint32_t boot_count;
  uint32_t emcy_history[8];  // node << 24 | fw::Fault << 16 | EMCY code, newest first
};

extern const OdTable kMasterOd;

constexpr uint32_t kMasterProductCode = 0x00000401;
constexpr uint32_t kMasterRevision = 0x00010000;

}  // namespace canopen
