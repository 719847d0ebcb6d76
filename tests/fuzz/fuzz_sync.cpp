// SYNC decoding and the SYNC producer's counter and phase.
#include "firmware/canopen/sync.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  const uint32_t period = r.U16();
  const uint8_t overflow = r.U8();
  canopen::SyncProducer p(period, overflow);
  p.Restart(r.U16());
  uint64_t now = 0;
  while (!r.Empty()) {
    const hal::CanFrame f = fuzz::ReadFrame(&r, r.U8() & 1 ? 0x080 : 0xFFFF);
    canopen::Sync s;
    if (canopen::DecodeSync(f, &s) == canopen::SyncDecode::kOk) {
      FUZZ_REQUIRE(f.id == 0x080 && f.dlc <= 1);
      FUZZ_REQUIRE(!s.has_counter || (s.counter >= 1 && s.counter <= 240));
    }
    now += r.U16();
    hal::CanFrame out;
    if (p.Poll(now, &out)) {
      FUZZ_REQUIRE(out.id == 0x080 && out.dlc <= 1);
      canopen::Sync back;
      FUZZ_REQUIRE(canopen::DecodeSync(out, &back) == canopen::SyncDecode::kOk);
      if (out.dlc == 1) FUZZ_REQUIRE(back.counter >= 1 && back.counter <= overflow);
    }
  }
  return 0;
}
