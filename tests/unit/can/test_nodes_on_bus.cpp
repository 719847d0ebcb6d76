// Node applications on the in-process bus, in simulated (lockstep) time: the wrist encoder
// node's protocol, and the ERM's whole periodic traffic at 500 Hz with the bus load counted
// by the bus against the worst-case arithmetic.
#include "CppUTest/TestHarness.h"
#include "firmware/canopen/drive_node.hpp"
#include "firmware/canopen/wrist_encoder_node.hpp"
#include "sim_board/can/in_process_bus.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace {

hal::CanFrame F(uint16_t id, std::initializer_list<uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  for (uint8_t b : bytes) f.data[f.dlc++] = b;
  return f;
}

}  // namespace

TEST_GROUP(WristNodeOnBus) {
  sim::InProcessCanBus bus;
  sim::InProcessCanPort<64> master;
  sim::InProcessCanPort<64> node_port;
  canopen::WristEncoderNode* wrist = nullptr;
  void setup() override {
    bus.Attach(&master);
    bus.Attach(&node_port);
    wrist = new canopen::WristEncoderNode(5, &node_port);
    wrist->SetAngles(0.25F, -0.5F);
    wrist->Boot(0);
  }
  void teardown() override { delete wrist; }
  hal::CanFrame Next(uint16_t id) {
    hal::CanFrame f;
    while (master.Receive(&f)) {
      if (f.id == id) return f;
    }
    FAIL("expected frame not sent");
    return f;
  }
};

TEST(WristNodeOnBus, BootUpThenAnglesAtSyncWhenOperational) {
  hal::CanFrame f = Next(0x705);
  UNSIGNED_LONGS_EQUAL(1, f.dlc);
  UNSIGNED_LONGS_EQUAL(0, f.data[0]);
  CHECK(master.Send(F(0x080, {})));
  wrist->Step(1000);
  CHECK_FALSE(master.Receive(&f));  // pre-operational: no TPDO
  CHECK(master.Send(F(0x000, {0x01, 5})));
  CHECK(master.Send(F(0x080, {})));
  wrist->Step(2000);
  f = Next(0x185);
  UNSIGNED_LONGS_EQUAL(8, f.dlc);
  int32_t t4 = 0, t5 = 0;
  CHECK(canopen::DecodeWristTpdo(f, 5, &t4, &t5));
  LONGS_EQUAL(250000, t4);
  LONGS_EQUAL(-500000, t5);
  // Independent byte check: 250000 = 0x0003D090 little-endian.
  UNSIGNED_LONGS_EQUAL(0x90, f.data[0]);
  UNSIGNED_LONGS_EQUAL(0xD0, f.data[1]);
  UNSIGNED_LONGS_EQUAL(0x03, f.data[2]);
  UNSIGNED_LONGS_EQUAL(0x00, f.data[3]);
  UNSIGNED_LONGS_EQUAL(1, wrist->counters().tpdos);
}

TEST(WristNodeOnBus, BadFramesAreCountedAndIgnored) {
  CHECK(master.Send(F(0x000, {0x01, 4})));   // start node 4: not us
  CHECK(master.Send(F(0x000, {0x01})));      // short NMT
  CHECK(master.Send(F(0x080, {1, 2})));      // SYNC with DLC 2
  CHECK(master.Send(F(0x123, {})));          // nobody's
  wrist->Step(1000);
  CHECK(wrist->nmt_state() == canopen::NmtState::kPreOperational);
  UNSIGNED_LONGS_EQUAL(1, wrist->counters().nmt_other_node);
  UNSIGNED_LONGS_EQUAL(2, wrist->counters().bad_dlc);
  UNSIGNED_LONGS_EQUAL(1, wrist->counters().unknown_cob_id);
  UNSIGNED_LONGS_EQUAL(0, wrist->counters().syncs);
}

TEST(WristNodeOnBus, SdoReadsAnglesAndHeartbeatTimeTakesEffect) {
  hal::CanFrame f;
  while (master.Receive(&f)) {
  }
  CHECK(master.Send(F(0x605, {0x40, 0x00, 0x21, 0x02, 0, 0, 0, 0})));  // read 0x2100/2
  wrist->Step(1000);
  f = Next(0x585);
  UNSIGNED_LONGS_EQUAL(0x43, f.data[0]);  // 4 bytes, expedited, size indicated
  LONGS_EQUAL(-500000, canopen::GetI32(&f.data[4]));
  CHECK(master.Send(F(0x605, {0x40, 0x00, 0x60, 0x00, 0, 0, 0, 0})));  // no such object
  wrist->Step(2000);
  f = Next(0x585);
  UNSIGNED_LONGS_EQUAL(0x80, f.data[0]);
  UNSIGNED_LONGS_EQUAL(0x06020000u, canopen::GetLe(&f.data[4], 4));
  // 0x1017 = 20 ms: five heartbeats in the next 100 ms of simulated time.
  CHECK(master.Send(F(0x605, {0x2B, 0x17, 0x10, 0x00, 20, 0, 0, 0})));
  wrist->Step(3000);
  f = Next(0x585);
  UNSIGNED_LONGS_EQUAL(0x60, f.data[0]);
  int heartbeats = 0;
  for (uint64_t t = 3100; t <= 103000; t += 100) {
    wrist->Step(t);
    while (master.Receive(&f)) heartbeats += f.id == 0x705 ? 1 : 0;
  }
  LONGS_EQUAL(5, heartbeats);
}

// The ERM bus in lockstep: master port, drives 2..4, wrist 5; the master sends three RPDO1
// and a SYNC every 2 ms (500 Hz).  The bus counts worst-case stuffed bits of what actually
// went on the wire; that must equal the frame-set arithmetic exactly.
TEST_GROUP(ErmBusLoad){};

TEST(ErmBusLoad, CountedLoadAt500HzMatchesTheWorstCaseArithmetic) {
  sim::InProcessCanBus bus;
  sim::InProcessCanPort<256> master;
  bus.Attach(&master);
  sim::DcMotorParams p;
  sim::SimJointHardware hw2(p), hw3(p), hw4(p);
  sim::InProcessCanPort<64> port2, port3, port4, port5;
  bus.Attach(&port2);
  bus.Attach(&port3);
  bus.Attach(&port4);
  bus.Attach(&port5);
  canopen::DriveNodeConfig c2, c3, c4;
  c2.node_id = 2;
  c3.node_id = 3;
  c4.node_id = 4;
  canopen::DriveNode d2(c2, &port2, &hw2.encoder, &hw2.pwm, &hw2.brake);
  canopen::DriveNode d3(c3, &port3, &hw3.encoder, &hw3.pwm, &hw3.brake);
  canopen::DriveNode d4(c4, &port4, &hw4.encoder, &hw4.pwm, &hw4.brake);
  canopen::WristEncoderNode wrist(5, &port5);
  d2.Boot(0);
  d3.Boot(0);
  d4.Boot(0);
  wrist.Boot(0);
  master.Send(canopen::EncodeNmt(canopen::NmtCommand::kStart, 0));

  auto run = [&](uint64_t from_us, uint64_t to_us) {
    for (uint64_t t = from_us; t < to_us; t += 100) {
      if (t % 2000 == 0) {
        for (uint8_t n = 2; n <= 4; ++n) {
          canopen::Rpdo1 r;
          master.Send(canopen::EncodeRpdo1(n, r));
        }
        master.Send(canopen::MakeFrame(canopen::kCobSync, 0));
      }
      d2.Step(t);
      d3.Step(t);
      d4.Step(t);
      wrist.Step(t);
      hw2.StepPlant(1e-4);
      hw3.StepPlant(1e-4);
      hw4.StepPlant(1e-4);
      master.Flush();
    }
  };
  run(0, 50000);  // settle: everyone operational
  CHECK(wrist.nmt_state() == canopen::NmtState::kOperational);
  CHECK(d3.nmt_state() == canopen::NmtState::kOperational);
  bus.ResetStats();
  run(50000, 1050000);  // one simulated second

  // Per SYNC period: SYNC (0 bytes), 3 RPDO1 + 3 TPDO1 (6 bytes), wrist TPDO1 (8 bytes);
  // per second: 4 heartbeats (1 byte) every 100 ms.  Worst case 55 + 10 s bits per frame.
  const uint64_t per_period = 55 + 6 * (55 + 60) + (55 + 80);
  const uint64_t expected_bits = 500 * per_period + 40 * (55 + 10);
  UNSIGNED_LONGS_EQUAL(500 * 8 + 40, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(expected_bits, bus.stats().bits);
  const double load = static_cast<double>(bus.Load(1000000));
  DOUBLES_EQUAL(0.4426, load, 1e-6);
  CHECK(load <= 0.5);  // the README's bus budget: at most 50 % of 1 Mbit/s at the default 500 Hz
  const uint8_t dlcs[] = {0, 6, 6, 6, 6, 6, 6, 8};
  DOUBLES_EQUAL(500.0 * per_period / 1e6,
                static_cast<double>(sim::CanPeriodicLoad(dlcs, 8, 500.0F, 1000000)), 1e-6);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().overruns);
}
