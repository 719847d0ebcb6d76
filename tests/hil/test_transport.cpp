// Transport-level HIL: two SocketCanPorts on one real vcan interface.  Proves the socket
// code and the vcan-run machinery before any node process is involved.
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>

#include "CppUTest/TestHarness.h"
#include "tests/hil/hil_support.hpp"

namespace {
constexpr int64_t kWaitUs = 1000000;  // generous: UML is slow, and no assertion is on time
}

TEST_GROUP(Transport) {
  sim::SocketCanPort a, b;
  void setup() override {
    std::string err;
    CHECK_TEXT(a.Open(hil::Interface(), &err), err.c_str());
    CHECK_TEXT(b.Open(hil::Interface(), &err), err.c_str());
  }
};

TEST(Transport, EveryLengthArrivesIntact) {
  for (uint8_t dlc = 0; dlc <= 8; ++dlc) {
    hal::CanFrame f;
    f.id = static_cast<uint16_t>(0x100 + dlc);
    f.dlc = dlc;
    for (uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0xA0 + dlc + i);
    CHECK(a.Send(f));
    hal::CanFrame r;
    CHECK(b.ReceiveWait(&r, kWaitUs));
    UNSIGNED_LONGS_EQUAL(f.id, r.id);
    UNSIGNED_LONGS_EQUAL(dlc, r.dlc);
    CHECK_FALSE(r.rtr);
    for (uint8_t i = 0; i < dlc; ++i) UNSIGNED_LONGS_EQUAL(f.data[i], r.data[i]);
    for (uint8_t i = dlc; i < 8; ++i) UNSIGNED_LONGS_EQUAL(0, r.data[i]);  // never stale bytes
  }
  UNSIGNED_LONGS_EQUAL(9, a.stats().sent);
  UNSIGNED_LONGS_EQUAL(9, b.stats().received);
}

TEST(Transport, OrderIsKeptAndTheSenderDoesNotHearItself) {
  for (uint16_t i = 0; i < 200; ++i) {
    CHECK(a.Send(hil::Frame(0x200, {static_cast<uint8_t>(i), static_cast<uint8_t>(i >> 8)})));
  }
  hal::CanFrame r;
  for (uint16_t i = 0; i < 200; ++i) {
    CHECK(b.ReceiveWait(&r, kWaitUs));
    UNSIGNED_LONGS_EQUAL(i, r.data[0] | (r.data[1] << 8));
  }
  CHECK_FALSE(a.Receive(&r));
  // With CAN_RAW_RECV_OWN_MSGS the sender does hear itself.
  CHECK(a.SetReceiveOwn(true));
  CHECK(a.Send(hil::Frame(0x201, {1})));
  CHECK(a.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x201, r.id);
}

TEST(Transport, RemoteFramesKeepTheirLengthAndCarryNoData) {
  hal::CanFrame f;
  f.id = 0x705;
  f.rtr = true;
  f.dlc = 1;
  f.data[0] = 0x55;  // must not travel
  CHECK(a.Send(f));
  hal::CanFrame r;
  CHECK(b.ReceiveWait(&r, kWaitUs));
  CHECK(r.rtr);
  UNSIGNED_LONGS_EQUAL(1, r.dlc);
  UNSIGNED_LONGS_EQUAL(0, r.data[0]);
}

TEST(Transport, FiltersSelectByIdAndMask) {
  const sim::CanFilter f[] = {{0x080, 0x7FF}, {0x700, 0x780}};
  CHECK(b.SetFilters(f, 2));
  CHECK(a.Send(hil::Frame(0x181, {1, 2})));
  CHECK(a.Send(hil::Frame(0x705, {5})));
  CHECK(a.Send(hil::Frame(0x080, {})));
  CHECK(a.Send(hil::Frame(0x77F, {0x7F})));
  hal::CanFrame r;
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x705, r.id);
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x080, r.id);
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x77F, r.id);
  // A marker through a third socket proves nothing else is queued behind.
  CHECK(b.SetFilters(nullptr, 0));
  CHECK(a.Send(hil::Frame(0x080, {})));
  CHECK_FALSE(b.ReceiveWait(&r, 100000));
  CHECK(b.AcceptAll());
  CHECK(a.Send(hil::Frame(0x181, {})));
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x181, r.id);
}

TEST(Transport, InvalidFramesAreRefusedBeforeTheWire) {
  hal::CanFrame f;
  f.id = 0x800;
  CHECK_FALSE(a.Send(f));
  f.id = 0x100;
  f.dlc = 9;
  CHECK_FALSE(a.Send(f));
  UNSIGNED_LONGS_EQUAL(2, a.stats().send_invalid);
  UNSIGNED_LONGS_EQUAL(0, a.stats().sent);
  hal::CanFrame r;
  CHECK_FALSE(b.ReceiveWait(&r, 100000));
}

TEST(Transport, ExtendedFramesAreDroppedAndCounted) {
  can_frame eff{};
  eff.can_id = 0x18FF0001u | CAN_EFF_FLAG;
  eff.len = 2;
  CHECK(a.SendRaw(eff));
  CHECK(a.Send(hil::Frame(0x123, {9})));  // the marker behind it
  hal::CanFrame r;
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x123, r.id);  // the 29-bit frame never surfaced as a (truncated) id
  UNSIGNED_LONGS_EQUAL(1, b.stats().rx_eff_dropped);
}

TEST(Transport, ErrorFramesReachBusState) {
  // vcan forwards error frames written by a raw socket, which stands in for a controller
  // reporting bus-off.
  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  e.len = CAN_ERR_DLC;
  CHECK(a.SendRaw(e));
  CHECK(a.Send(hil::Frame(0x124, {})));
  hal::CanFrame r;
  CHECK(b.ReceiveWait(&r, kWaitUs));
  UNSIGNED_LONGS_EQUAL(0x124, r.id);
  CHECK(b.BusState() == hal::CanBusState::kBusOff);
  UNSIGNED_LONGS_EQUAL(1, b.ErrorCounters().error_frames);
}

TEST(Transport, KernelQueueOverrunsAreCounted) {
  // A tiny receive buffer on b, a burst from a without b reading: the kernel drops and the
  // drop count comes back through SO_RXQ_OVFL as rx_overruns.
  int small = 1;  // the kernel rounds up to its minimum
  CHECK(setsockopt(b.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof(small)) == 0);
  uint32_t sent = 0;
  for (int i = 0; i < 2000; ++i) {
    if (a.Send(hil::Frame(0x300, {static_cast<uint8_t>(i)}))) ++sent;
  }
  CHECK(sent > 100);
  hal::CanFrame r;
  uint32_t received = 0;
  while (b.ReceiveWait(&r, 200000)) ++received;
  // The kernel stamps each queued frame with the drop total at queueing time: one more
  // frame into the now empty queue brings the final count.
  CHECK(a.Send(hil::Frame(0x301, {})));
  CHECK(hil::WaitFor(&b, 0x301, &r, kWaitUs));
  CHECK(b.ErrorCounters().rx_overruns > 0);
  CHECK(received + b.ErrorCounters().rx_overruns >= sent);
}

TEST(Transport, WaitTimesOutWhenNothingComes) {
  CHECK_FALSE(b.WaitReadable(20000));
  hal::CanFrame r;
  CHECK_FALSE(b.Receive(&r));
  sim::SocketCanPort closed;
  std::string err;
  CHECK_FALSE(closed.Open("novcan9", &err));
  CHECK(err.find("novcan9") != std::string::npos);
}
