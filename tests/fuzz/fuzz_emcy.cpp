// EMCY decoding, and the fault -> error code / error register maps for every byte value.
#include "firmware/canopen/emcy.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  fw::FaultLatch latch;
  while (!r.Empty()) {
    const hal::CanFrame f = fuzz::ReadFrame(&r);
    canopen::Emcy e;
    if (canopen::DecodeEmcy(f, &e) == canopen::EmcyDecode::kOk) {
      const hal::CanFrame back = canopen::EncodeEmcy(e);
      FUZZ_REQUIRE(back.id == f.id && back.dlc == 8);
      for (int i = 0; i < 4; ++i) FUZZ_REQUIRE(back.data[i] == f.data[i]);
      const auto fault = static_cast<fw::Fault>(e.fault_number);
      (void)canopen::EmcyCodeFor(fault);
      const uint8_t bits = canopen::ErrorRegisterBitsFor(fault);
      FUZZ_REQUIRE(e.fault_number == 0 || (bits & 0x01) != 0);
      latch.Raise(fault);
      FUZZ_REQUIRE(!latch.Any() || (canopen::ErrorRegisterFor(latch) & 0x01) != 0);
    }
  }
  return 0;
}
