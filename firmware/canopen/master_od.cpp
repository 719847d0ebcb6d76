#include "firmware/canopen/master_od.hpp"

#include <cstddef>

namespace canopen {

namespace {
using T = OdType;
using A = OdAccess;
constexpr uint8_t kLim = od_flags::kLimits;
constexpr uint8_t kNid = od_flags::kNodeIdRelative;
constexpr uint8_t kPdo = od_flags::kPdoMappable;
#define OFF(field) offsetof(MasterObjects, field)

constexpr OdEntry kEntries[] = {
    OdVar(0x1000, 0, T::kU32, A::kRo, OFF(device_type), "Device type", 0x00000000),
    OdVar(0x1001, 0, T::kU8, A::kRo, OFF(error_register), "Error register", 0, od_flags::kPdoMappable),
    OdVar(0x1005, 0, T::kU32, A::kConst, OFF(cob_id_sync), "COB-ID SYNC", 0x40000080),
    OdVar(0x1006, 0, T::kU32, A::kRo, OFF(cycle_period_us), "Communication cycle period", 2000),
    OdVar(0x1016, 0, T::kU8, A::kConst, OFF(hb_consumer_count), "Consumer heartbeat time: entries", 4),
    OdVar(0x1016, 1, T::kU32, A::kRw, OFF(hb_consumer[0]), "Consumer heartbeat time: drive 2", 0x000200FA, kLim, 0, 0x007FFFFF),
    OdVar(0x1016, 2, T::kU32, A::kRw, OFF(hb_consumer[1]), "Consumer heartbeat time: drive 3", 0x000300FA, kLim, 0, 0x007FFFFF),
    OdVar(0x1016, 3, T::kU32, A::kRw, OFF(hb_consumer[2]), "Consumer heartbeat time: drive 4", 0x000400FA, kLim, 0, 0x007FFFFF),
    OdVar(0x1016, 4, T::kU32, A::kRw, OFF(hb_consumer[3]), "Consumer heartbeat time: wrist 5", 0x000500FA, kLim, 0, 0x007FFFFF),
    OdVar(0x1017, 0, T::kU16, A::kRw, OFF(hb_producer_ms), "Producer heartbeat time", 50),
    OdVar(0x1018, 0, T::kU8, A::kConst, OFF(identity_count), "Identity object: entries", 4),
    OdVar(0x1018, 1, T::kU32, A::kRo, OFF(vendor_id), "Vendor-ID", 0),
    OdVar(0x1018, 2, T::kU32, A::kRo, OFF(product_code), "Product code", kMasterProductCode),
    OdVar(0x1018, 3, T::kU32, A::kRo, OFF(revision), "Revision number", kMasterRevision),
    OdVar(0x1018, 4, T::kU32, A::kRo, OFF(serial), "Serial number", 0),
    OdVar(0x1400, 0, T::kU8, A::kConst, OFF(rpdo1_comm_count), "RPDO1 communication: entries", 2),
    OdVar(0x1400, 1, T::kU32, A::kConst, OFF(rpdo1_cob_id), "RPDO1 COB-ID", 0x200, kNid),
    OdVar(0x1400, 2, T::kU8, A::kConst, OFF(rpdo1_type), "RPDO1 transmission type", 0xFF),
    OdVar(0x1600, 0, T::kU8, A::kConst, OFF(rpdo1_map_count), "RPDO1 mapping: entries", 8),
    OdVar(0x1600, 1, T::kU32, A::kConst, OFF(rpdo1_map[0]), "RPDO1 mapping 1: command type", 0x22000108),
    OdVar(0x1600, 2, T::kU32, A::kConst, OFF(rpdo1_map[1]), "RPDO1 mapping 2: sequence", 0x22000208),
    OdVar(0x1600, 3, T::kU32, A::kConst, OFF(rpdo1_map[2]), "RPDO1 mapping 3: payload byte 2", 0x22000308),
    OdVar(0x1600, 4, T::kU32, A::kConst, OFF(rpdo1_map[3]), "RPDO1 mapping 4: payload byte 3", 0x22000408),
    OdVar(0x1600, 5, T::kU32, A::kConst, OFF(rpdo1_map[4]), "RPDO1 mapping 5: payload byte 4", 0x22000508),
    OdVar(0x1600, 6, T::kU32, A::kConst, OFF(rpdo1_map[5]), "RPDO1 mapping 6: payload byte 5", 0x22000608),
    OdVar(0x1600, 7, T::kU32, A::kConst, OFF(rpdo1_map[6]), "RPDO1 mapping 7: payload byte 6", 0x22000708),
    OdVar(0x1600, 8, T::kU32, A::kConst, OFF(rpdo1_map[7]), "RPDO1 mapping 8: payload byte 7", 0x22000808),
    OdVar(0x1800, 0, T::kU8, A::kConst, OFF(tpdo1_comm_count), "TPDO1 communication: entries", 2),
    OdVar(0x1800, 1, T::kU32, A::kConst, OFF(tpdo1_cob_id), "TPDO1 COB-ID", 0x40000180, kNid),
    OdVar(0x1800, 2, T::kU8, A::kConst, OFF(tpdo1_type), "TPDO1 transmission type", 10),
    OdVar(0x1801, 0, T::kU8, A::kConst, OFF(tpdo2_comm_count), "TPDO2 communication: entries", 2),
    OdVar(0x1801, 1, T::kU32, A::kConst, OFF(tpdo2_cob_id), "TPDO2 COB-ID", 0x40000280, kNid),
    OdVar(0x1801, 2, T::kU8, A::kConst, OFF(tpdo2_type), "TPDO2 transmission type", 10),
    OdVar(0x1A00, 0, T::kU8, A::kConst, OFF(tpdo1_map_count), "TPDO1 mapping: entries", 5),
    OdVar(0x1A00, 1, T::kU32, A::kConst, OFF(tpdo1_map[0]), "TPDO1 mapping 1: alpha", 0x22100110),
    OdVar(0x1A00, 2, T::kU32, A::kConst, OFF(tpdo1_map[1]), "TPDO1 mapping 2: beta", 0x22100210),
    OdVar(0x1A00, 3, T::kU32, A::kConst, OFF(tpdo1_map[2]), "TPDO1 mapping 3: rho estimate", 0x22100310),
    OdVar(0x1A00, 4, T::kU32, A::kConst, OFF(tpdo1_map[3]), "TPDO1 mapping 4: controller mode", 0x22100408),
    OdVar(0x1A00, 5, T::kU32, A::kConst, OFF(tpdo1_map[4]), "TPDO1 mapping 5: master state", 0x22100508),
    OdVar(0x1A01, 0, T::kU8, A::kConst, OFF(tpdo2_map_count), "TPDO2 mapping: entries", 7),
    OdVar(0x1A01, 1, T::kU32, A::kConst, OFF(tpdo2_map[0]), "TPDO2 mapping 1: first fault", 0x22110108),
    OdVar(0x1A01, 2, T::kU32, A::kConst, OFF(tpdo2_map[1]), "TPDO2 mapping 2: active faults", 0x22110208),
    OdVar(0x1A01, 3, T::kU32, A::kConst, OFF(tpdo2_map[2]), "TPDO2 mapping 3: refused commands", 0x22110310),
    OdVar(0x1A01, 4, T::kU32, A::kConst, OFF(tpdo2_map[3]), "TPDO2 mapping 4: last refusal", 0x22110408),
    OdVar(0x1A01, 5, T::kU32, A::kConst, OFF(tpdo2_map[4]), "TPDO2 mapping 5: last sequence", 0x22110508),
    OdVar(0x1A01, 6, T::kU32, A::kConst, OFF(tpdo2_map[5]), "TPDO2 mapping 6: last result", 0x22110608),
    OdVar(0x1A01, 7, T::kU32, A::kConst, OFF(tpdo2_map[6]), "TPDO2 mapping 7: bad host frames", 0x22110708),
    OdVar(0x1F80, 0, T::kU32, A::kConst, OFF(nmt_startup), "NMT startup", 0x00000001),
    OdVar(0x2020, 0, T::kU8, A::kRo, OFF(reset_reason), "Reset reason", 0),
    OdVar(0x2021, 0, T::kU32, A::kRo, OFF(boot_count), "Boot count", 0),
    OdVar(0x2200, 0, T::kU8, A::kConst, OFF(host_count), "Host command: entries", 8),
    OdVar(0x2200, 1, T::kU8, A::kRw, OFF(host_type), "Host command type", 0, kPdo),
    OdVar(0x2200, 2, T::kU8, A::kRw, OFF(host_sequence), "Host command sequence", 0, kPdo),
    OdVar(0x2200, 3, T::kU8, A::kRw, OFF(host_payload[0]), "Host command byte 2", 0, kPdo),
    OdVar(0x2200, 4, T::kU8, A::kRw, OFF(host_payload[1]), "Host command byte 3", 0, kPdo),
    OdVar(0x2200, 5, T::kU8, A::kRw, OFF(host_payload[2]), "Host command byte 4", 0, kPdo),
    OdVar(0x2200, 6, T::kU8, A::kRw, OFF(host_payload[3]), "Host command byte 5", 0, kPdo),
    OdVar(0x2200, 7, T::kU8, A::kRw, OFF(host_payload[4]), "Host command byte 6", 0, kPdo),
    OdVar(0x2200, 8, T::kU8, A::kRw, OFF(host_payload[5]), "Host command byte 7", 0, kPdo),
    OdVar(0x2210, 0, T::kU8, A::kConst, OFF(pose_count), "Telemetry pose: entries", 5),
    OdVar(0x2210, 1, T::kI16, A::kRo, OFF(pose_alpha_cdeg), "Alpha measured (0.01 deg)", 0, kPdo),
    OdVar(0x2210, 2, T::kI16, A::kRo, OFF(pose_beta_cdeg), "Beta measured (0.01 deg)", 0, kPdo),
    OdVar(0x2210, 3, T::kU16, A::kRo, OFF(pose_rho_cmm), "Rho estimate (0.01 mm)", 0, kPdo),
    OdVar(0x2210, 4, T::kU8, A::kRo, OFF(pose_mode), "Controller mode", 0, kPdo),
    OdVar(0x2210, 5, T::kU8, A::kRo, OFF(pose_master_state), "Master state", 0, kPdo),
    OdVar(0x2211, 0, T::kU8, A::kConst, OFF(status_count), "Telemetry status: entries", 7),
    OdVar(0x2211, 1, T::kU8, A::kRo, OFF(status_first_fault), "First latched fault", 0, kPdo),
    OdVar(0x2211, 2, T::kU8, A::kRo, OFF(status_active_faults), "Active faults", 0, kPdo),
    OdVar(0x2211, 3, T::kU16, A::kRo, OFF(status_refused), "Refused host commands", 0, kPdo),
    OdVar(0x2211, 4, T::kU8, A::kRo, OFF(status_last_reason), "Last refusal reason", 0, kPdo),
    OdVar(0x2211, 5, T::kU8, A::kRo, OFF(status_last_sequence), "Last command sequence", 0, kPdo),
    OdVar(0x2211, 6, T::kU8, A::kRo, OFF(status_last_result), "Last command result", 0, kPdo),
    OdVar(0x2211, 7, T::kU8, A::kRo, OFF(status_bad_frames), "Bad host frames", 0, kPdo),
    OdVar(0x2230, 0, T::kU8, A::kRo, OFF(emcy_history_count), "EMCY history: entries", 0),
    OdVar(0x2230, 1, T::kU32, A::kRo, OFF(emcy_history[0]), "EMCY history 1", 0),
    OdVar(0x2230, 2, T::kU32, A::kRo, OFF(emcy_history[1]), "EMCY history 2", 0),
    OdVar(0x2230, 3, T::kU32, A::kRo, OFF(emcy_history[2]), "EMCY history 3", 0),
    OdVar(0x2230, 4, T::kU32, A::kRo, OFF(emcy_history[3]), "EMCY history 4", 0),
    OdVar(0x2230, 5, T::kU32, A::kRo, OFF(emcy_history[4]), "EMCY history 5", 0),
    OdVar(0x2230, 6, T::kU32, A::kRo, OFF(emcy_history[5]), "EMCY history 6", 0),
    OdVar(0x2230, 7, T::kU32, A::kRo, OFF(emcy_history[6]), "EMCY history 7", 0),
    OdVar(0x2230, 8, T::kU32, A::kRo, OFF(emcy_history[7]), "EMCY history 8", 0),
};
#undef OFF

constexpr OdTable kTable{kEntries, sizeof(kEntries) / sizeof(kEntries[0]), sizeof(MasterObjects)};
static_assert(OdTableValid(kTable), "master OD: unsorted, misaligned or out-of-struct entry");
}  // namespace

const OdTable kMasterOd = kTable;

}  // namespace canopen
