// RPDO1/TPDO1 decoding and the wire position conversion.
#include <cstring>

#include "firmware/canopen/pdo.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  const uint8_t node = static_cast<uint8_t>(r.U8() & 0x7F);
  while (!r.Empty()) {
    const hal::CanFrame f = fuzz::ReadFrame(&r, r.U8() & 1 ? static_cast<uint16_t>(0x200 + node) : 0xFFFF);
    canopen::Rpdo1 p;
    if (canopen::DecodeRpdo1(f, node, &p) == canopen::PdoDecode::kOk) {
      FUZZ_REQUIRE(f.dlc >= 6 && f.dlc <= 8 && !f.rtr);  // padded RPDOs carry the mapped 6 bytes
      const hal::CanFrame back = canopen::EncodeRpdo1(node, p);
      FUZZ_REQUIRE(std::memcmp(back.data, f.data, 6) == 0);
      // Round trip through float joint units stays within one wire unit while the float's
      // resolution is below 1 u-unit: |x| < 4 rad (ulp 0.48 urad), i.e. the joint range.
      const float x = canopen::FromWirePosition(p.target_position);
      const int32_t w = canopen::ToWirePosition(x);
      if (p.target_position > -4000000 && p.target_position < 4000000) {
        FUZZ_REQUIRE(w - p.target_position <= 1 && p.target_position - w <= 1);
      }
    }
    canopen::Tpdo1 t;
    if (canopen::DecodeTpdo1(f, node, &t) == canopen::PdoDecode::kOk) FUZZ_REQUIRE(f.dlc == 6);
    // Arbitrary float bit patterns (NaN, inf, huge) never reach undefined behaviour.
    float any;
    const uint32_t bits = r.U32();
    std::memcpy(&any, &bits, 4);
    (void)canopen::ToWirePosition(any);
  }
  return 0;
}
