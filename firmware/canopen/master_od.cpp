#include "firmware/canopen/master_od.hpp"

#include <cstddef>

namespace canopen {

namespace {
using T = OdType;
using A = OdAccess;
constexpr uint8_t kLim = od_flags::kLimits;
#define OFF(field) offsetof(MasterObjects, field)

constexpr OdEntry kEntries[] = {
    OdVar(0x1000, 0, T::kU32, A::kRo, OFF(device_type), "Device type", 0x00000000),
    OdVar(0x1001, 0, T::kU8, A::kRo, OFF(error_register), "Error register", 0, od_flags::kPdoMappable),
    OdVar(0x1005, 0, T::kU32, A::kConst, OFF(cob_id_sync), "COB-ID SYNC", 0x40000080),
    OdVar(0x1006, 0, T::kU32, A::kRw, OFF(cycle_period_us), "Communication cycle period", 2000, kLim, 1000, 100000),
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
    OdVar(0x1F80, 0, T::kU32, A::kConst, OFF(nmt_startup), "NMT startup", 0x00000001),
};
#undef OFF

constexpr OdTable kTable{kEntries, sizeof(kEntries) / sizeof(kEntries[0]), sizeof(MasterObjects)};
static_assert(OdTableValid(kTable), "master OD: unsorted, misaligned or out-of-struct entry");
}  // namespace

const OdTable kMasterOd = kTable;

}  // namespace canopen
