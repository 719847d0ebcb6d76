#include <linux/can.h>
#include <linux/can/error.h>

#include "CppUTest/TestHarness.h"
#include "sim_board/can/socket_can_port.hpp"

// vcan never raises error frames, so the decoding of what a real controller reports is
// tested here on hand-built frames (linux/can/error.h layout).
TEST_GROUP(CanErrorFrame){};

TEST(CanErrorFrame, ControllerPassiveThenActive) {
  sim::CanErrorState s;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
  f.len = CAN_ERR_DLC;
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  f.data[6] = 130;
  f.data[7] = 7;
  sim::ApplyCanErrorFrame(f, &s);
  CHECK(s.state == hal::CanBusState::kErrorPassive);
  UNSIGNED_LONGS_EQUAL(130, s.tec);
  UNSIGNED_LONGS_EQUAL(7, s.rec);
  f.data[1] = CAN_ERR_CRTL_ACTIVE;
  f.data[6] = 90;
  sim::ApplyCanErrorFrame(f, &s);
  CHECK(s.state == hal::CanBusState::kErrorActive);
  UNSIGNED_LONGS_EQUAL(2, s.error_frames);
}

TEST(CanErrorFrame, BusOffLatchesUntilRestart) {
  sim::CanErrorState s;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  sim::ApplyCanErrorFrame(f, &s);
  CHECK(s.state == hal::CanBusState::kBusOff);
  f.can_id = CAN_ERR_FLAG | CAN_ERR_PROT;  // a protocol error does not end bus-off
  sim::ApplyCanErrorFrame(f, &s);
  CHECK(s.state == hal::CanBusState::kBusOff);
  f.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  sim::ApplyCanErrorFrame(f, &s);
  CHECK(s.state == hal::CanBusState::kErrorActive);
  UNSIGNED_LONGS_EQUAL(CAN_ERR_RESTARTED, s.last_error_class);
}

TEST(CanErrorFrame, CountersIgnoredWithoutCntFlag) {
  sim::CanErrorState s;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_WARNING;
  f.data[6] = 99;
  sim::ApplyCanErrorFrame(f, &s);
  UNSIGNED_LONGS_EQUAL(0, s.tec);
  CHECK(s.state == hal::CanBusState::kErrorActive);
}

TEST(CanErrorFrame, ClosedPortRefusesEverything) {
  sim::SocketCanPort p;
  hal::CanFrame fr;
  CHECK_FALSE(p.Send(fr));
  CHECK_FALSE(p.Receive(&fr));
  CHECK_FALSE(p.WaitReadable(0));
  std::string err;
  CHECK_FALSE(p.Open("no_such_if0", &err));
  CHECK(err.find("no_such_if0") != std::string::npos);
}
