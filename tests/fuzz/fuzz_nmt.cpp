// NMT and heartbeat-state decoding.
#include "firmware/canopen/nmt.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  const uint8_t self = static_cast<uint8_t>(r.U8() & 0x7F);
  canopen::NmtState state = canopen::NmtState::kPreOperational;
  while (!r.Empty()) {
    const hal::CanFrame f = fuzz::ReadFrame(&r, r.U8() & 1 ? 0x000 : 0xFFFF);
    canopen::NmtRequest req;
    const canopen::NmtDecode d = canopen::DecodeNmt(f, self, &req);
    if (d == canopen::NmtDecode::kOk) {
      FUZZ_REQUIRE(f.id == 0 && f.dlc == 2 && !f.rtr);
      FUZZ_REQUIRE(req.node_id == 0 || req.node_id == self);
      const hal::CanFrame back = canopen::EncodeNmt(req.command, req.node_id);
      FUZZ_REQUIRE(back.data[0] == f.data[0] && back.data[1] == f.data[1]);
      state = canopen::NmtNext(state, req.command);
    }
    const auto s = static_cast<uint8_t>(state);
    FUZZ_REQUIRE(s == 0x00 || s == 0x04 || s == 0x05 || s == 0x7F);
  }
  return 0;
}
