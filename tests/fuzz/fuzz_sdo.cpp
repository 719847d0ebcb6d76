// The expedited SDO server over the drive's and the master's object dictionaries, and the
// master-side SDO client fed the same frames as answers.
#include <cstring>

#include "firmware/canopen/drive_od.hpp"
#include "firmware/canopen/master_od.hpp"
#include "firmware/canopen/sdo_client.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  constexpr uint8_t kNode = 2;
  canopen::DriveObjects drive{};
  canopen::MasterObjects master{};
  canopen::OdApplyDefaults(canopen::kDriveOd, &drive, kNode, false);
  canopen::OdApplyDefaults(canopen::kMasterOd, &master, kNode, false);
  canopen::SdoServer ds(&canopen::kDriveOd, &drive, nullptr);
  canopen::SdoServer ms(&canopen::kMasterOd, &master, nullptr);
  canopen::SdoClient client(1000);
  uint64_t now = 0;
  while (!r.Empty()) {
    const bool to_drive = (r.U8() & 1) != 0;
    const hal::CanFrame q = fuzz::ReadFrame(&r, r.U8() & 3 ? 0x602 : 0xFFFF);
    // The client: a request outstanding, any frame offered as its answer.
    hal::CanFrame req;
    if (!client.Busy()) (void)client.StartUpload(2, q.data[1], q.data[3], now, &req);
    hal::CanFrame as_answer = q;
    as_answer.id = static_cast<uint16_t>(0x580 | (q.id & 0x7F));
    if (client.OnFrame(as_answer)) FUZZ_REQUIRE(!client.Busy());
    (void)client.Poll(now += 100);
    hal::CanFrame resp;
    const canopen::SdoResult res = (to_drive ? ds : ms).Handle(q, kNode, &resp);
    if (res != canopen::SdoResult::kReplied) continue;
    FUZZ_REQUIRE(q.id == 0x602 && q.dlc == 8 && !q.rtr);
    FUZZ_REQUIRE(resp.id == 0x582 && resp.dlc == 8);
    const uint8_t c = resp.data[0];
    const uint8_t ccs = static_cast<uint8_t>(q.data[0] >> 5);
    const bool segment = ccs == 0 || ccs == 3;
    if (segment) {
      // Upload segment (scs 0) with the request's toggle, download segment ack, or abort.
      FUZZ_REQUIRE(c == 0x80 || (ccs == 3 && (c & 0xE0) == 0 && (c & 0x10) == (q.data[0] & 0x10)) ||
                    (ccs == 0 && c == (0x20 | (q.data[0] & 0x10))));
    } else {
      FUZZ_REQUIRE(c == 0x60 || c == 0x80 || c == 0x41 || c == 0x43 || c == 0x47 || c == 0x4B || c == 0x4F);
      FUZZ_REQUIRE(std::memcmp(&resp.data[1], &q.data[1], 3) == 0);  // echoes index/sub
    }
    const canopen::SdoReply rep = canopen::ParseSdoReply(resp, kNode);
    FUZZ_REQUIRE(rep.kind != canopen::SdoReply::kInvalid);
  }
  // Whatever was written, every REAL32 object is still finite and within its limits.
  for (size_t i = 0; i < canopen::kDriveOd.count; ++i) {
    const canopen::OdEntry& e = canopen::kDriveOd.entries[i];
    if (e.type != canopen::OdType::kReal32) continue;
    const uint32_t raw = canopen::OdReadRaw(e, &drive);
    FUZZ_REQUIRE(canopen::OdCheckValue(e, raw) == 0);
  }
  return 0;
}
