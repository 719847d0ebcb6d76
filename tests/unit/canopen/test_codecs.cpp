#include <cmath>

#include "CppUTest/TestHarness.h"
#include "firmware/canopen/emcy.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/pdo.hpp"
#include "firmware/canopen/sync.hpp"
#include "tests/unit/canopen/fake_can.hpp"

using namespace canopen;

TEST_GROUP(Nmt){};

TEST(Nmt, DecodesEveryCommandForSelfAndBroadcast) {
  const uint8_t cmds[] = {0x01, 0x02, 0x80, 0x81, 0x82};
  for (uint8_t cs : cmds) {
    NmtRequest r;
    CHECK_TRUE(DecodeNmt(Frame(0x000, {cs, 5}), 5, &r) == NmtDecode::kOk);
    LONGS_EQUAL(cs, static_cast<uint8_t>(r.command));
    CHECK_TRUE(DecodeNmt(Frame(0x000, {cs, 0}), 5, &r) == NmtDecode::kOk);
    LONGS_EQUAL(0, r.node_id);
  }
}

TEST(Nmt, RejectsOtherNodeBadDlcBadCommand) {
  NmtRequest r;
  CHECK_TRUE(DecodeNmt(Frame(0x000, {0x01, 6}), 5, &r) == NmtDecode::kOtherNode);
  CHECK_TRUE(DecodeNmt(Frame(0x000, {0x01}), 5, &r) == NmtDecode::kBadDlc);
  CHECK_TRUE(DecodeNmt(Frame(0x000, {0x01, 5, 0}), 5, &r) == NmtDecode::kBadDlc);
  CHECK_TRUE(DecodeNmt(Frame(0x000, {0x03, 5}), 5, &r) == NmtDecode::kBadCommand);
  CHECK_TRUE(DecodeNmt(Frame(0x001, {0x01, 5}), 5, &r) == NmtDecode::kNotNmt);
  hal::CanFrame rtr = Frame(0x000, {0x01, 5});
  rtr.rtr = true;
  CHECK_TRUE(DecodeNmt(rtr, 5, &r) == NmtDecode::kBadDlc);
}

TEST(Nmt, EncodeRoundTripsAndStateTable) {
  NmtRequest r;
  CHECK_TRUE(DecodeNmt(EncodeNmt(NmtCommand::kResetNode, 9), 9, &r) == NmtDecode::kOk);
  CHECK_TRUE(r.command == NmtCommand::kResetNode);
  CHECK_TRUE(NmtNext(NmtState::kPreOperational, NmtCommand::kStart) == NmtState::kOperational);
  CHECK_TRUE(NmtNext(NmtState::kOperational, NmtCommand::kStop) == NmtState::kStopped);
  CHECK_TRUE(NmtNext(NmtState::kStopped, NmtCommand::kEnterPreOperational) == NmtState::kPreOperational);
  CHECK_TRUE(NmtNext(NmtState::kOperational, NmtCommand::kResetCommunication) == NmtState::kInitialising);
}

TEST(Nmt, BootupAndHeartbeatFrames) {
  const hal::CanFrame b = EncodeBootup(3);
  LONGS_EQUAL(0x703, b.id);
  LONGS_EQUAL(1, b.dlc);
  LONGS_EQUAL(0x00, b.data[0]);
  const hal::CanFrame h = EncodeHeartbeat(3, NmtState::kPreOperational);
  LONGS_EQUAL(0x7F, h.data[0]);
  Heartbeat hb;
  CHECK_TRUE(DecodeHeartbeat(h, &hb) == HeartbeatDecode::kOk);
  LONGS_EQUAL(3, hb.node_id);
  CHECK_TRUE(hb.state == NmtState::kPreOperational);
  CHECK_TRUE(DecodeHeartbeat(Frame(0x703, {0x05, 0}), &hb) == HeartbeatDecode::kBadDlc);
  CHECK_TRUE(DecodeHeartbeat(Frame(0x703, {0x33}), &hb) == HeartbeatDecode::kBadState);
  CHECK_TRUE(DecodeHeartbeat(Frame(0x700, {0x05}), &hb) == HeartbeatDecode::kNotHeartbeat);
}

TEST(Nmt, HeartbeatProducerKeepsPhase) {
  HeartbeatProducer p;
  p.Restart(0, 100);
  int sent = 0;
  // 1 s in 1 ms steps: exactly 10 heartbeats, at 100, 200, ... 1000 ms.
  for (uint64_t t = 0; t <= 1000000; t += 1000) sent += p.Due(t) ? 1 : 0;
  LONGS_EQUAL(10, sent);
  HeartbeatProducer off;
  off.Restart(0, 0);
  CHECK_FALSE(off.Due(5000000));
}

TEST(Nmt, HeartbeatConsumerStartsAtFirstHeartbeatAndTimesOutOnce) {
  HeartbeatConsumer c;
  c.Configure(0x000100C8);  // node 1, 200 ms
  CHECK_TRUE(c.Enabled());
  CHECK_FALSE(c.TimedOut(10000000));  // never heard: not lost
  Heartbeat hb;
  hb.node_id = 1;
  hb.state = NmtState::kOperational;
  CHECK_TRUE(c.OnHeartbeat(hb, 1000000));
  CHECK_FALSE(c.TimedOut(1200000));  // exactly 200 ms: still in time
  CHECK_TRUE(c.TimedOut(1200001));
  CHECK_FALSE(c.TimedOut(1300000));  // reported once
  hb.node_id = 2;
  CHECK_FALSE(c.OnHeartbeat(hb, 1300000));
  c.Configure(0x00010000);  // time 0: disabled
  CHECK_FALSE(c.Enabled());
}

TEST_GROUP(Sync){};

TEST(Sync, DecodesWithAndWithoutCounter) {
  Sync s;
  CHECK_TRUE(DecodeSync(Frame(0x080, {}), &s) == SyncDecode::kOk);
  CHECK_FALSE(s.has_counter);
  CHECK_TRUE(DecodeSync(Frame(0x080, {240}), &s) == SyncDecode::kOk);
  LONGS_EQUAL(240, s.counter);
  CHECK_TRUE(DecodeSync(Frame(0x080, {0}), &s) == SyncDecode::kBadCounter);
  CHECK_TRUE(DecodeSync(Frame(0x080, {241}), &s) == SyncDecode::kBadCounter);
  CHECK_TRUE(DecodeSync(Frame(0x080, {1, 2}), &s) == SyncDecode::kBadLength);
  CHECK_TRUE(DecodeSync(Frame(0x081, {}), &s) == SyncDecode::kNotSync);
}

TEST(Sync, ProducerPeriodAndCounterWrap) {
  SyncProducer p(2000, 3);
  p.Restart(0);
  hal::CanFrame f;
  int n = 0;
  uint8_t counters[8] = {};
  for (uint64_t t = 0; t <= 16000; t += 100) {
    if (p.Poll(t, &f)) {
      LONGS_EQUAL(0x080, f.id);
      LONGS_EQUAL(1, f.dlc);
      if (n < 8) counters[n] = f.data[0];
      ++n;
    }
  }
  LONGS_EQUAL(8, n);  // at 2, 4, ..., 16 ms
  const uint8_t expect[8] = {1, 2, 3, 1, 2, 3, 1, 2};
  MEMCMP_EQUAL(expect, counters, 8);
  SyncProducer plain(1000, 0);
  plain.Restart(0);
  CHECK_TRUE(plain.Poll(1000, &f));
  LONGS_EQUAL(0, f.dlc);
  // Fell 10 periods behind: one SYNC, not a burst of ten.
  CHECK_TRUE(plain.Poll(11500, &f));
  CHECK_FALSE(plain.Poll(11900, &f));
}

TEST_GROUP(Emcy){};

TEST(Emcy, EncodeLayoutAndDecode) {
  Emcy e;
  e.node_id = 2;
  e.code = 0x8611;
  e.error_register = 0x21;
  e.fault_number = 21;
  const hal::CanFrame f = EncodeEmcy(e);
  LONGS_EQUAL(0x082, f.id);
  LONGS_EQUAL(8, f.dlc);
  const uint8_t expect[8] = {0x11, 0x86, 0x21, 21, 0, 0, 0, 0};
  MEMCMP_EQUAL(expect, f.data, 8);
  Emcy d;
  CHECK_TRUE(DecodeEmcy(f, &d) == EmcyDecode::kOk);
  LONGS_EQUAL(0x8611, d.code);
  LONGS_EQUAL(21, d.fault_number);
  CHECK_TRUE(DecodeEmcy(Frame(0x082, {1, 2}), &d) == EmcyDecode::kBadDlc);
  CHECK_TRUE(DecodeEmcy(Frame(0x080, {}), &d) == EmcyDecode::kNotEmcy);
}

TEST(Emcy, CodesAndErrorRegister) {
  LONGS_EQUAL(0x8250, EmcyCodeFor(fw::Fault::kCommandTimeout));
  LONGS_EQUAL(0x8611, EmcyCodeFor(fw::Fault::kFollowingError));
  LONGS_EQUAL(0x7305, EmcyCodeFor(fw::Fault::kEncoderSignal));
  LONGS_EQUAL(0x5400, EmcyCodeFor(fw::Fault::kPwmDriverFault));
  LONGS_EQUAL(0x8130, EmcyCodeFor(fw::Fault::kMasterHeartbeatLost));
  LONGS_EQUAL(0x8210, EmcyCodeFor(fw::Fault::kPdoLength));
  fw::FaultLatch l;
  LONGS_EQUAL(0, ErrorRegisterFor(l));
  l.Raise(fw::Fault::kCommandTimeout);
  LONGS_EQUAL(0x11, ErrorRegisterFor(l));
  l.Raise(fw::Fault::kPwmDriverFault);
  LONGS_EQUAL(0x13, ErrorRegisterFor(l));
  l.Raise(fw::Fault::kGiruTorqueSaturated);  // second mask word, manufacturer bit
  LONGS_EQUAL(0x93, ErrorRegisterFor(l));
}

TEST_GROUP(Pdo){};

TEST(Pdo, Rpdo1LayoutMatchesMappingTable) {
  Rpdo1 p;
  p.controlword = 0x000F;
  p.target_position = -2;  // 0xFFFFFFFE
  const hal::CanFrame f = EncodeRpdo1(4, p);
  LONGS_EQUAL(0x204, f.id);
  LONGS_EQUAL(6, f.dlc);
  const uint8_t expect[6] = {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF};
  MEMCMP_EQUAL(expect, f.data, 6);
  Rpdo1 d;
  CHECK_TRUE(DecodeRpdo1(f, 4, &d) == PdoDecode::kOk);
  LONGS_EQUAL(-2, d.target_position);
  CHECK_TRUE(DecodeRpdo1(f, 3, &d) == PdoDecode::kNotThisPdo);
  CHECK_TRUE(DecodeRpdo1(Frame(0x204, {1, 2, 3, 4, 5}), 4, &d) == PdoDecode::kBadLength);
  // Padded to 7 or 8 bytes (CiA 301: the mapped bytes are used).
  CHECK_TRUE(DecodeRpdo1(Frame(0x204, {0x06, 0, 3, 0, 0, 0, 0xAA}), 4, &d) == PdoDecode::kOk);
  LONGS_EQUAL(6, d.controlword);
  LONGS_EQUAL(3, d.target_position);
  CHECK_TRUE(DecodeRpdo1(Frame(0x204, {0x0F, 0, 0xFE, 0xFF, 0xFF, 0xFF, 0x55, 0x55}), 4, &d) == PdoDecode::kOk);
  LONGS_EQUAL(-2, d.target_position);
  hal::CanFrame rtr = Frame(0x204, {1, 2, 3, 4, 5, 6});
  rtr.rtr = true;
  CHECK_TRUE(DecodeRpdo1(rtr, 4, &d) == PdoDecode::kBadLength);
}

TEST(Pdo, Tpdo1RoundTrip) {
  Tpdo1 t;
  t.statusword = 0x1237;
  t.position_actual = 123456789;
  Tpdo1 d;
  CHECK_TRUE(DecodeTpdo1(EncodeTpdo1(2, t), 2, &d) == PdoDecode::kOk);
  LONGS_EQUAL(0x1237, d.statusword);
  LONGS_EQUAL(123456789, d.position_actual);
  LONGS_EQUAL(0x182, EncodeTpdo1(2, t).id);
}

TEST(Pdo, WireUnitsAreMicroUnitsRoundedAndSaturated) {
  LONGS_EQUAL(1500000, ToWirePosition(1.5F));
  LONGS_EQUAL(-1500000, ToWirePosition(-1.5F));
  LONGS_EQUAL(3, ToWirePosition(2.6e-6F));
  LONGS_EQUAL(-3, ToWirePosition(-2.6e-6F));
  LONGS_EQUAL(INT32_MAX, ToWirePosition(1.0e9F));
  LONGS_EQUAL(INT32_MIN, ToWirePosition(-1.0e9F));
  LONGS_EQUAL(0, ToWirePosition(std::nanf("")));
  LONGS_EQUAL(INT32_MAX, ToWirePosition(HUGE_VALF));
  DOUBLES_EQUAL(0.785398, FromWirePosition(785398), 1e-6);
  // Round trip over the joint range to better than one wire unit.
  for (int32_t w = -3000000; w <= 3000000; w += 12345) {
    LONGS_EQUAL(w, ToWirePosition(FromWirePosition(w)));
  }
}
