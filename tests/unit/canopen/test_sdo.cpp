#include <cstring>
#include <limits>

#include "CppUTest/TestHarness.h"
#include "firmware/canopen/drive_od.hpp"
#include "firmware/canopen/master_od.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "tests/unit/canopen/fake_can.hpp"

using namespace canopen;

namespace {
constexpr uint8_t kNode = 3;

struct Fixture {
  Fixture() : server(&kDriveOd, &objects, nullptr) {
    OdApplyDefaults(kDriveOd, &objects, kNode, false);
  }
  SdoReply Ask(const hal::CanFrame& q) {
    hal::CanFrame r;
    last = server.Handle(q, kNode, &r);
    if (last != SdoResult::kReplied) return SdoReply{};
    LONGS_EQUAL(0x583, r.id);
    LONGS_EQUAL(8, r.dlc);
    raw = r;
    return ParseSdoReply(r, kNode);
  }
  DriveObjects objects{};
  SdoServer server;
  SdoResult last = SdoResult::kNotForUs;
  hal::CanFrame raw;
};

hal::CanFrame Req(uint8_t cmd, uint16_t index, uint8_t sub, uint32_t v = 0) {
  hal::CanFrame f = Frame(0x603, {cmd, static_cast<uint8_t>(index & 0xFF), static_cast<uint8_t>(index >> 8),
                                  sub, 0, 0, 0, 0});
  PutLe(&f.data[4], v, 4);
  return f;
}
}  // namespace

TEST_GROUP(Sdo){};

TEST(Sdo, TableIsSortedAndFitsItsStruct) {
  CHECK_TRUE(OdTableValid(kDriveOd));
  CHECK_TRUE(OdTableValid(kMasterOd));
}

TEST(Sdo, UploadExpeditedWithSize) {
  Fixture fx;
  SdoReply r = fx.Ask(SdoUploadRequest(kNode, 0x1000, 0));
  CHECK_TRUE(r.kind == SdoReply::kUploadOk);
  LONGS_EQUAL(0x43, fx.raw.data[0]);  // 4 bytes, e=1, s=1
  LONGS_EQUAL(0x00020192, r.value);
  r = fx.Ask(SdoUploadRequest(kNode, 0x1017, 0));
  LONGS_EQUAL(0x4B, fx.raw.data[0]);  // 2 bytes
  LONGS_EQUAL(100, r.value);
  r = fx.Ask(SdoUploadRequest(kNode, 0x6060, 0));
  LONGS_EQUAL(0x4F, fx.raw.data[0]);  // 1 byte
  LONGS_EQUAL(8, r.value);
  // Node-id-relative default.
  r = fx.Ask(SdoUploadRequest(kNode, 0x1014, 0));
  LONGS_EQUAL(0x83, r.value);
  r = fx.Ask(SdoUploadRequest(kNode, 0x1800, 1));
  LONGS_EQUAL(0x183, r.value);
}

TEST(Sdo, DownloadExpeditedStoresAndConfirms) {
  Fixture fx;
  SdoReply r = fx.Ask(SdoDownloadRequest(kNode, 0x1017, 0, 250, 2));
  CHECK_TRUE(r.kind == SdoReply::kDownloadOk);
  LONGS_EQUAL(0x60, fx.raw.data[0]);
  LONGS_EQUAL(0x1017, r.index);
  LONGS_EQUAL(250, fx.objects.hb_producer_ms);
  // Size not indicated (0x22): the object's own size is taken.
  r = fx.Ask(Req(0x22, 0x1017, 0, 300));
  CHECK_TRUE(r.kind == SdoReply::kDownloadOk);
  LONGS_EQUAL(300, fx.objects.hb_producer_ms);
  // A REAL32 gain.
  float kp = 12.5F;
  uint32_t bits;
  std::memcpy(&bits, &kp, 4);
  r = fx.Ask(SdoDownloadRequest(kNode, 0x2000, 1, bits, 4));
  CHECK_TRUE(r.kind == SdoReply::kDownloadOk);
  DOUBLES_EQUAL(12.5, fx.objects.kp, 0.0);
}

TEST(Sdo, AbortCodes) {
  Fixture fx;
  struct Case { hal::CanFrame q; uint32_t code; };
  float nan = std::numeric_limits<float>::quiet_NaN();
  uint32_t nan_bits;
  std::memcpy(&nan_bits, &nan, 4);
  float two = 2.0F;
  uint32_t two_bits;
  std::memcpy(&two_bits, &two, 4);
  const Case cases[] = {
      {SdoUploadRequest(kNode, 0x1234, 0), 0x06020000},             // no object
      {SdoUploadRequest(kNode, 0x1018, 9), 0x06090011},             // no sub-index
      {SdoUploadRequest(kNode, 0x6041, 1), 0x06090011},
      {SdoDownloadRequest(kNode, 0x1000, 0, 1, 4), 0x06010002},     // read-only
      {SdoDownloadRequest(kNode, 0x1005, 0, 0x80, 4), 0x06010002},  // const
      {SdoUploadRequest(kNode, 0x2004, 0), 0x06010001},             // write-only
      {SdoDownloadRequest(kNode, 0x1017, 0, 100, 4), 0x06070010},   // U16 sent as 4 bytes
      {SdoDownloadRequest(kNode, 0x6040, 0, 6, 1), 0x06070010},
      {SdoDownloadRequest(kNode, 0x2002, 0, 20000, 4), 0x06090030}, // watchdog > 10 ms
      {SdoDownloadRequest(kNode, 0x2002, 0, 500, 4), 0x06090030},
      {SdoDownloadRequest(kNode, 0x2001, 0, two_bits, 4), 0x06090030},
      {SdoDownloadRequest(kNode, 0x2000, 1, nan_bits, 4), 0x06090030},
      {SdoDownloadRequest(kNode, 0x6060, 0, 0xFF, 1), 0x06090030},  // mode -1
      {Req(0x60, 0x1017, 0), 0x05040001},                           // upload segment: no transfer
      {Req(0x00, 0x1017, 0), 0x05040001},                           // download segment
      {Req(0xC0, 0x1017, 0), 0x05040001},                           // block download
      {Req(0xA0, 0x1017, 0), 0x05040001},                           // block upload
      {Req(0xE0, 0x1017, 0), 0x05040001},                           // ccs 7
      {Req(0x21, 0x1017, 0, 2), 0x05040001},                        // segmented initiate
  };
  uint32_t aborts = 0;
  for (const Case& c : cases) {
    const DriveObjects before = fx.objects;
    const SdoReply r = fx.Ask(c.q);
    CHECK_TRUE(r.kind == SdoReply::kAbort);
    LONGS_EQUAL(c.code, r.value);
    LONGS_EQUAL(0x80, fx.raw.data[0]);
    // The abort echoes index and sub-index.
    LONGS_EQUAL(GetU16(&c.q.data[1]), r.index);
    LONGS_EQUAL(c.q.data[3], r.sub);
    LONGS_EQUAL(++aborts, fx.server.counters().aborts_sent);
    MEMCMP_EQUAL(&before, &fx.objects, sizeof before);  // nothing stored
  }
}

TEST(Sdo, NotForUsAndMalformedGetNoReply) {
  Fixture fx;
  hal::CanFrame r;
  CHECK_TRUE(fx.server.Handle(SdoUploadRequest(4, 0x1000, 0), kNode, &r) == SdoResult::kNotForUs);
  hal::CanFrame shortq = SdoUploadRequest(kNode, 0x1000, 0);
  shortq.dlc = 4;
  CHECK_TRUE(fx.server.Handle(shortq, kNode, &r) == SdoResult::kIgnored);
  LONGS_EQUAL(1, fx.server.counters().bad_dlc);
  hal::CanFrame rtr = SdoUploadRequest(kNode, 0x1000, 0);
  rtr.rtr = true;
  CHECK_TRUE(fx.server.Handle(rtr, kNode, &r) == SdoResult::kIgnored);
  // A client abort is not answered.
  CHECK_TRUE(fx.server.Handle(Req(0x80, 0x1000, 0), kNode, &r) == SdoResult::kIgnored);
  LONGS_EQUAL(0, fx.server.counters().aborts_sent);
}

TEST(Sdo, LookupDistinguishesMissingIndexFromMissingSub) {
  // Brute force over every index/sub against a linear scan of the table.
  for (uint32_t index = 0x0FF0; index <= 0x6510; ++index) {
    for (uint32_t sub = 0; sub < 20; ++sub) {
      int expect = 1;
      for (size_t i = 0; i < kDriveOd.count; ++i) {
        if (kDriveOd.entries[i].index != index) continue;
        if (expect == 1) expect = 2;
        if (kDriveOd.entries[i].sub == sub) expect = 0;
      }
      const OdLookup l = OdFind(kDriveOd, static_cast<uint16_t>(index), static_cast<uint8_t>(sub));
      LONGS_EQUAL(expect, l.kind);
      if (expect == 0) {
        LONGS_EQUAL(index, l.entry->index);
        LONGS_EQUAL(sub, l.entry->sub);
      }
    }
  }
}
