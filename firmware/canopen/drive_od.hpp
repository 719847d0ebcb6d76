#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/canopen/od.hpp"

// Object dictionary of the joint-drive node.  eds/drive.eds describes exactly this table
// (tests/unit/canopen/test_eds.cpp checks index, sub-index, type, access, default, limits).
//
//  index  sub  name                               type  access  default            notes
//  1000   0    device type                        U32   ro      0x00020192         CiA 402 servo
//  1001   0    error register                     U8    ro      0                  from faults
//  1005   0    COB-ID SYNC                        U32   const   0x80
//  1006   0    communication cycle period (us)    U32   rw      0                  0: measured
//  1014   0    COB-ID EMCY                        U32   const   $NODEID+0x80
//  1016   0/1  consumer heartbeat (master)        U32   rw      0x000100C8         node 1, 200 ms
//  1017   0    producer heartbeat time (ms)       U16   rw      100
//  1008   0    manufacturer device name           VIS_STRING const               segmented upload
//  1009   0    manufacturer hardware version      VIS_STRING const
//  100A   0    manufacturer software version      VIS_STRING const
//  1018   0-4  identity                           U32   ro
//  1029   0-1  error behaviour: communication     U8    rw      0                  0 pre-op, 1 none, 2 stopped
//  1400   0-2  RPDO1 communication                      const   0x200+id, type 1
//  1600   0-2  RPDO1 mapping                            const   6040/16, 607A/32
//  1800   0-2  TPDO1 communication                      const   0x40000180+id (no RTR), type 1
//  1A00   0-2  TPDO1 mapping                            const   6041/16, 6064/32
//  2000   1-4  PID kp, ki, kd, kff                REAL32 rw     duty/unit, duty/(unit s), duty/(unit/s)
//  2001   0    PWM output limit                   REAL32 rw     1.0                (0..1 duty)
//  2002   0    command watchdog time (us)         U32   rw      10000              1000..10000
//  2003   0    first latched fault (fw::Fault)    U8    ro
//  2004   0    clear diagnostic counters          U32   wo                         write 1
//  2010   1-16 diagnostic counters                U32   ro                         see DriveCounter
//  2020   0    reason of the last reset           U8    ro                         fw::ResetReason
//  6007   0    abort connection option code       I16   const   1                  -> fault
//  6040   0    controlword                        U16   rw
//  603F   0    error code                         U16   ro                         EMCY code of the first fault
//  6041   0    statusword                         U16   ro
//  605A   0    quick stop option code             I16   rw      6                  0, 2 or 6 (see DriveNode)
//  605B   0    shutdown option code               I16   rw      0                  0 only: disable drive function
//  605C   0    disable operation option code      I16   rw      0                  0 only
//  605E   0    fault reaction option code         I16   rw      0                  0 only
//  6060   0    modes of operation                 I8    rw      8                  0 or 8 only
//  6061   0    modes of operation display         I8    ro
//  6064   0    position actual value (u-units)    I32   ro
//  6065   0    following error window (u-units)   U32   rw      200000             1..
//  6066   0    following error time out (ms)      U16   rw      0                  0: at once
//  607A   0    target position (u-units)          I32   rw
//  607D   1-2  software position limit min/max    I32   rw      -3000000/3000000
//  60C2   1-2  interpolation time period          U8/I8 rw      0 / -3             value x 10^index s; 0: unset
//  60F4   0    following error actual value       I32   ro
//  6502   0    supported drive modes              U32   ro      0x00000080         CSP only
// Safety objects (kDriveSafetyObjects below): written only outside Operation enabled / Quick
// stop active, and only within the range that keeps the joint safe.
// "u-units": micro-radians (rotary joint) or micrometres (linear joint), see pdo.hpp.
namespace canopen {

// Diagnostic counters, object 0x2010 sub-index = value + 1.  They count, never reset by
// themselves (0x2004 clears them), and survive NMT resets.
enum DriveCounter : uint8_t {
  kCntFramesReceived = 0,
  kCntBadDlc,            // NMT, SYNC, heartbeat or SDO frame with the wrong DLC, or RTR
  kCntUnknownCobId,      // frames this node does not consume
  kCntNmtOtherNode,      // well-formed NMT for another node (ignored)
  kCntNmtBadCommand,     // NMT with an unknown command specifier
  kCntSdoAborts,         // SDO aborts sent
  kCntPdoLength,         // RPDO with the wrong length (EMCY 0x8210 sent)
  kCntPdoNotOperational, // PDO received while not NMT operational (ignored)
  kCntControlwordRefused,// state-skipping or impossible controlword (state unchanged)
  kCntSetpointsRejected, // targets refused by the joint controller (out of limits)
  kCntCommandTimeouts,   // command watchdog trips
  kCntHeartbeatLosses,   // master heartbeat timeouts
  kCntTxFailed,          // frames the CAN port refused to queue
  kCntSyncReceived,
  kCntRpdoReceived,
  kCntEmcySent,
  kCntEmcyDeferred,      // EMCY held back by the inhibit time (0x1015), sent later
  kCntEmcyDropped,       // EMCY not sent: the same report already waiting, queue full, or
                         // NMT stopped before it was due
  kDriveCounterCount
};

struct DriveObjects {
  // communication profile
  uint32_t device_type;
  uint32_t cob_id_sync;
  uint32_t cycle_period_us;
  uint32_t cob_id_emcy;
  uint32_t hb_consumer;
  uint32_t vendor_id;
  uint32_t product_code;
  uint32_t revision;
  uint32_t serial;
  uint32_t rpdo1_cob_id;
  uint32_t rpdo1_map[2];
  uint32_t tpdo1_cob_id;
  uint32_t tpdo1_map[2];
  uint16_t hb_producer_ms;
  uint16_t emcy_inhibit_100us;  // 0x1015, multiples of 100 us
  uint8_t error_register;
  uint8_t hb_consumer_count;
  uint8_t identity_count;
  uint8_t rpdo1_comm_count;
  uint8_t rpdo1_type;
  uint8_t rpdo1_map_count;
  uint8_t tpdo1_comm_count;
  uint8_t tpdo1_type;
  uint8_t tpdo1_map_count;
  // manufacturer
  uint8_t gains_count;
  float kp;
  float ki;
  float kd;
  float kff;
  float output_limit;
  uint32_t watchdog_us;
  uint32_t clear_counters;
  uint32_t counters[kDriveCounterCount];
  uint8_t fault_number;
  uint8_t counters_count;
  // device profile (CiA 402)
  int16_t abort_connection_option;
  uint16_t controlword;
  uint16_t statusword;
  int8_t mode;
  int8_t mode_display;
  uint8_t limits_count;
  int32_t position_actual;
  uint32_t following_error_window;
  int32_t target_position;
  int32_t limit_min;
  int32_t limit_max;
  int32_t following_error_actual;
  uint32_t supported_modes;
  // What CiA 402 / CiA 301 masters read or write besides the above (0x1029, 0x603F, 0x605A..
  // 0x605E, 0x60C2; the strings 0x1008..0x100A are constants in the table).
  uint8_t error_behaviour_count;
  uint8_t error_behaviour_comm;      // 0x1029/1
  uint16_t error_code;               // 0x603F
  int16_t quick_stop_option;         // 0x605A
  int16_t shutdown_option;           // 0x605B
  int16_t disable_operation_option;  // 0x605C
  int16_t fault_reaction_option;     // 0x605E
  uint8_t interpolation_count;
  uint8_t interpolation_value;       // 0x60C2/1
  int8_t interpolation_index;        // 0x60C2/2
  uint16_t following_error_timeout_ms;  // 0x6066
  uint8_t reset_reason;                 // 0x2020, fw::ResetReason
};

// 0x1029 sub 1 (CiA 301 7.5.2.32): the NMT state a communication error (master heartbeat
// lost, bus-off) puts the node in.
enum ErrorBehaviour : uint8_t { kErrorPreOperational = 0, kErrorNoChange = 1, kErrorStopped = 2 };
// 0x605A quick stop option codes this drive implements (CiA 402 6.3.2).
enum QuickStopOption : int16_t {
  kQuickStopDisable = 0,  // disable drive function: PWM off, brake on, Switch on disabled
  kQuickStopThenDisable = 2,  // stop (setpoint frozen), hold, then Switch on disabled
  kQuickStopHold = 6,     // stop and stay in Quick stop active, holding position
};

extern const OdTable kDriveOd;

// The drive's safety objects, in one table: the objects that decide whether a fault is seen
// (following error window and time, software limits, the master-heartbeat consumer, the
// heartbeat producer, the command watchdog, the error behaviour) or how hard the bridge
// drives (PID gains, output limit).  DriveNode refuses an SDO write to any of them with
// 0x08000022 while the power stage is on (Operation enabled, Quick stop active), and outside
// it refuses a value outside [min, max] with 0x06090032 (too low) / 0x06090031 (too high).
// Entries for objects the dictionary lacks are inert (0x1029 when it is not there).
enum class SafetyRange : uint8_t {
  kInteger,            // min <= value <= max (signed for I-types)
  kReal,               // fmin <= value <= fmax, finite
  kHeartbeatConsumer,  // 0x1016 entry: node id 1..127 in bits 16..23, time min..max ms
  kTravel,             // 0x607D: within the hardware's travel (DriveHardwareConfig)
};
struct SafetyObject {
  uint16_t index;
  uint8_t sub;
  SafetyRange range;
  int64_t min;
  int64_t max;
  float fmin;
  float fmax;
  const char* why;  // one line for the document (firmware/canopen/README.md)
};
extern const SafetyObject kDriveSafetyObjects[];
extern const int kDriveSafetyObjectCount;
// nullptr if (index, sub) is not a safety object.
const SafetyObject* FindDriveSafetyObject(uint16_t index, uint8_t sub);
// 0 or the SDO abort code for writing `raw` (the object's wire bits, of type `type`) to `s`;
// travel_* are the hardware's travel in wire units (kTravel only).
uint32_t SafetyValueCheck(const SafetyObject& s, OdType type, uint32_t raw, int32_t travel_min,
                          int32_t travel_max);

// Identity of the drive firmware (0x1018).  Vendor 0: not a CiA-registered vendor id.
constexpr uint32_t kDriveVendorId = 0x00000000;
constexpr uint32_t kDriveProductCode = 0x00000402;
constexpr uint32_t kDriveRevision = 0x00010000;  // major.minor in the upper/lower 16 bits
// 0x1008..0x100A (0x100A names the revision above).
constexpr const char* kDriveDeviceName = "ERM joint drive";
constexpr const char* kDriveHardwareVersion = "STM32F4 joint board A";
constexpr const char* kDriveSoftwareVersion = "joint drive 1.0";

}  // namespace canopen
