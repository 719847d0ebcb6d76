#pragma once
#include <cstdint>

#include "firmware/canopen/od.hpp"

// Minimal object dictionary of the ERM master node (node id 1), as described by eds/master.eds.
// Only what every master has: identity, heartbeat producer/consumer, SYNC production.
// TODO(master application): the host command object, the telemetry PDOs (alpha, beta, rho
// estimate, state, faults), the drive/wrist TPDO consumers and the NMT slave assignment
// (0x1F81) are added by the master application together with their EDS entries.
//
//  index  sub  name                              type  access  default
//  1000   0    device type                       U32   ro      0x00000000  (no device profile)
//  1001   0    error register                    U8    ro      0
//  1005   0    COB-ID SYNC                       U32   const   0x40000080  (bit 30: producer)
//  1006   0    communication cycle period (us)   U32   rw      2000        (500 Hz SYNC)
//  1016   0-4  consumer heartbeat: drives 2,3,4, wrist 5, 250 ms each
//  1017   0    producer heartbeat time (ms)      U16   rw      50
//  1018   0-4  identity
//  1F80   0    NMT startup                       U32   const   0x00000001  (NMT master)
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
};

extern const OdTable kMasterOd;

constexpr uint32_t kMasterProductCode = 0x00000401;
constexpr uint32_t kMasterRevision = 0x00010000;

}  // namespace canopen
