#include "CppUTest/TestHarness.h"
#include "firmware/canopen/canopen.hpp"
#include "sim_board/can/scripted_port.hpp"

using canopen::MakeFrame;

TEST_GROUP(ScriptedCanPort){};

// What the node sends is recorded in order, up to the capacity; sending never fails.
TEST(ScriptedCanPort, RecordsSentFramesUpToItsCapacity) {
  sim::ScriptedCanPort<3, 4> p;
  CHECK(p.Send(MakeFrame(0x181, 6)));
  CHECK(p.Send(MakeFrame(0x080, 0)));
  LONGS_EQUAL(2, p.sent_count());
  CHECK_FALSE(p.SentFull());
  UNSIGNED_LONGS_EQUAL(0x181, p.sent(0).id);
  UNSIGNED_LONGS_EQUAL(0x080, p.sent(1).id);
  CHECK(p.Send(MakeFrame(0x182, 6)));
  CHECK(p.Send(MakeFrame(0x183, 6)));  // beyond the record: accepted, not kept
  LONGS_EQUAL(3, p.sent_count());
  CHECK(p.SentFull());
  UNSIGNED_LONGS_EQUAL(0x182, p.sent(2).id);
  p.ClearSent();
  LONGS_EQUAL(0, p.sent_count());
  CHECK(p.BusState() == hal::CanBusState::kErrorActive);
}

// Pushed frames are received in order; the queue starts over once drained; a push into a full
// queue is dropped and counted.
TEST(ScriptedCanPort, ReceivesPushedFramesInOrderAndCountsDrops) {
  sim::ScriptedCanPort<1, 2> p;
  hal::CanFrame r;
  CHECK_FALSE(p.Receive(&r));
  p.Push(MakeFrame(0x701, 1));
  p.Push(MakeFrame(0x702, 1));
  p.Push(MakeFrame(0x703, 1));  // full
  UNSIGNED_LONGS_EQUAL(1, p.rx_dropped());
  LONGS_EQUAL(2, p.rx_pending());
  CHECK(p.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x701, r.id);
  p.Push(MakeFrame(0x704, 1));  // not drained yet: still full
  UNSIGNED_LONGS_EQUAL(2, p.rx_dropped());
  CHECK(p.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x702, r.id);
  CHECK_FALSE(p.Receive(&r));
  p.Push(MakeFrame(0x705, 1));  // drained: starts over
  LONGS_EQUAL(1, p.rx_pending());
  CHECK(p.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x705, r.id);
}
