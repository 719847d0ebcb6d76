#include "firmware/canopen/pdo.hpp"

namespace canopen {

PdoDecode DecodeRpdo1(const hal::CanFrame& f, uint8_t node_id, Rpdo1* out) {
  if (f.id != kCobRpdo1Base + node_id) return PdoDecode::kNotThisPdo;
  // CiA 301 7.2.2: a PDO longer than its mapping is used (the mapped bytes, padding ignored:
  // masters pad to 8); only a shorter one is an error (EMCY 0x8210).
  if (f.rtr || f.dlc < kRpdo1Length || f.dlc > 8) return PdoDecode::kBadLength;
  out->controlword = GetU16(&f.data[0]);
  out->target_position = GetI32(&f.data[2]);
  return PdoDecode::kOk;
}

hal::CanFrame EncodeRpdo1(uint8_t node_id, const Rpdo1& p) {
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobRpdo1Base + node_id), kRpdo1Length);
  PutLe(&f.data[0], p.controlword, 2);
  PutLe(&f.data[2], static_cast<uint32_t>(p.target_position), 4);
  return f;
}

PdoDecode DecodeTpdo1(const hal::CanFrame& f, uint8_t node_id, Tpdo1* out) {
  if (f.id != kCobTpdo1Base + node_id) return PdoDecode::kNotThisPdo;
  if (f.rtr || f.dlc != kTpdo1Length) return PdoDecode::kBadLength;
  out->statusword = GetU16(&f.data[0]);
  out->position_actual = GetI32(&f.data[2]);
  return PdoDecode::kOk;
}

hal::CanFrame EncodeTpdo1(uint8_t node_id, const Tpdo1& p) {
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobTpdo1Base + node_id), kTpdo1Length);
  PutLe(&f.data[0], p.statusword, 2);
  PutLe(&f.data[2], static_cast<uint32_t>(p.position_actual), 4);
  return f;
}

int32_t ToWirePosition(float joint_units) {
  const float w = joint_units * kWireUnitsPerJointUnit;
  if (!(w == w)) return 0;  // NaN
  // 2^31 is exactly representable; anything at or beyond it saturates.
  if (w >= 2147483648.0F) return INT32_MAX;
  if (w <= -2147483648.0F) return INT32_MIN;
  return static_cast<int32_t>(w >= 0.0F ? w + 0.5F : w - 0.5F);
}

float FromWirePosition(int32_t wire) {
  return static_cast<float>(wire) / kWireUnitsPerJointUnit;
}

}  // namespace canopen
