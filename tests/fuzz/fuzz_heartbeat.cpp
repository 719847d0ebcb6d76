// Heartbeat / boot-up decoding and the heartbeat consumer's timeout logic.
#include "firmware/canopen/nmt.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  canopen::HeartbeatConsumer c;
  c.Configure(r.U32());
  uint64_t now = 0;
  int timeouts_since_heartbeat = 0;
  while (!r.Empty()) {
    now += r.U16() * 10u;
    const hal::CanFrame f = fuzz::ReadFrame(&r, r.U8() & 1 ? static_cast<uint16_t>(0x700 + c.node_id()) : 0xFFFF);
    canopen::Heartbeat hb;
    if (canopen::DecodeHeartbeat(f, &hb) == canopen::HeartbeatDecode::kOk) {
      FUZZ_REQUIRE(f.dlc == 1 && !f.rtr && hb.node_id >= 1 && hb.node_id <= 127);
      if (c.OnHeartbeat(hb, now)) timeouts_since_heartbeat = 0;
    }
    if (c.TimedOut(now)) ++timeouts_since_heartbeat;
    FUZZ_REQUIRE(timeouts_since_heartbeat <= 1);  // reported once per silence
  }
  return 0;
}
