#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"

// Static PDO mapping of the joint-drive node.  The same table is in eds/drive.eds (objects
// 0x1400/0x1600 and 0x1800/0x1A00, all const) and in drive_od.cpp; mapping is not
// reconfigurable, so a drive and a master built from this tree always agree.
//
//   PDO    COB-ID      DLC  trans. type             bytes  object                       type
//   RPDO1  0x200+id    6-8  1 (applied at next SYNC) 0..1  0x6040 controlword           UNSIGNED16
//                                                    2..5  0x607A target position      INTEGER32
//   TPDO1  0x180+id    6    1 (sent on every SYNC)   0..1  0x6041 statusword            UNSIGNED16
//                                                    2..5  0x6064 position actual value INTEGER32
//
// RPDO1 frames of 7 or 8 bytes (padded by the master) are accepted and their mapped bytes
// used; fewer than 6 bytes is a length error.  TPDO1's COB-ID has bit 30 set: no RTR.
//
// Position units on the wire: INTEGER32 in micro-units of the joint's SI unit — micro-radians
// for a rotary joint, micrometres for a linear (lead-screw) joint.  +-2147 rad / +-2147 m of
// range, 1 urad / 1 um resolution (finer than the encoders: 2000 cpr x 111 gives 28 urad).
// Measured on the joint side of the gearbox, after homing offset.
namespace canopen {

constexpr uint8_t kRpdo1Length = 6;
constexpr uint8_t kTpdo1Length = 6;
constexpr float kWireUnitsPerJointUnit = 1.0e6F;  // wire increments per rad (or per m)

struct Rpdo1 {
  uint16_t controlword = 0;
  int32_t target_position = 0;  // micro-units
};
struct Tpdo1 {
  uint16_t statusword = 0;
  int32_t position_actual = 0;  // micro-units
};

enum class PdoDecode : uint8_t { kOk = 0, kNotThisPdo, kBadLength };

PdoDecode DecodeRpdo1(const hal::CanFrame& f, uint8_t node_id, Rpdo1* out);
hal::CanFrame EncodeRpdo1(uint8_t node_id, const Rpdo1& p);
PdoDecode DecodeTpdo1(const hal::CanFrame& f, uint8_t node_id, Tpdo1* out);
hal::CanFrame EncodeTpdo1(uint8_t node_id, const Tpdo1& p);

// Joint units (rad or m, float) <-> wire micro-units, rounded to nearest and saturated to the
// INTEGER32 range (a float beyond it, or NaN, never becomes undefined behaviour; NaN -> 0).
int32_t ToWirePosition(float joint_units);
float FromWirePosition(int32_t wire);

}  // namespace canopen
