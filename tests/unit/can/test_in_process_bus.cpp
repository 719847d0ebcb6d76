#include "CppUTest/TestHarness.h"
#include "sim_board/can/buffered_port.hpp"
#include "sim_board/can/in_process_bus.hpp"
#include "sim_board/can/transmit_queue_port.hpp"

namespace {

hal::CanFrame Frame(uint16_t id, uint8_t dlc, uint8_t fill = 0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(fill + i);
  return f;
}

}  // namespace

TEST_GROUP(InProcessBus) {
  sim::InProcessCanBus bus;
  sim::InProcessCanPort<8> a, b, c;
  void setup() override {
    CHECK(bus.Attach(&a));
    CHECK(bus.Attach(&b));
    CHECK(bus.Attach(&c));
  }
};

TEST(InProcessBus, FrameReachesEveryOtherPortButNotTheSender) {
  CHECK(a.Send(Frame(0x181, 4, 0x10)));
  hal::CanFrame r;
  CHECK_FALSE(a.Receive(&r));
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x181, r.id);
  UNSIGNED_LONGS_EQUAL(4, r.dlc);
  UNSIGNED_LONGS_EQUAL(0x13, r.data[3]);
  CHECK(c.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x181, r.id);
  CHECK_FALSE(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(1, a.stats().sent);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(2, bus.stats().deliveries);
}

TEST(InProcessBus, OrderIsPreservedPerReceiver) {
  for (uint8_t i = 0; i < 5; ++i) CHECK(a.Send(Frame(static_cast<uint16_t>(0x100 + i), 1)));
  CHECK(c.Send(Frame(0x050, 0)));
  hal::CanFrame r;
  for (uint16_t i = 0; i < 5; ++i) {
    CHECK(b.Receive(&r));
    UNSIGNED_LONGS_EQUAL(0x100 + i, r.id);
  }
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x050, r.id);
  UNSIGNED_LONGS_EQUAL(6, b.stats().received);
}

TEST(InProcessBus, InvalidFramesAreRefusedAndCounted) {
  CHECK_FALSE(a.Send(Frame(0x800, 1)));
  CHECK_FALSE(a.Send(Frame(0x100, 9)));
  hal::CanFrame r;
  CHECK_FALSE(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(2, a.stats().send_rejected);
  UNSIGNED_LONGS_EQUAL(2, bus.stats().rejected);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().bits);
}

TEST(InProcessBus, DetachedPortCannotSend) {
  sim::InProcessCanPort<4> lone;
  CHECK_FALSE(lone.Send(Frame(0x100, 0)));
  UNSIGNED_LONGS_EQUAL(1, lone.stats().send_rejected);
}

TEST(InProcessBus, FullQueueDropsNewFramesAndCountsOverruns) {
  for (int i = 0; i < 11; ++i) CHECK(a.Send(Frame(static_cast<uint16_t>(0x200 + i), 0)));
  UNSIGNED_LONGS_EQUAL(3, b.ErrorCounters().rx_overruns);
  UNSIGNED_LONGS_EQUAL(6, bus.stats().overruns);  // b and c, 3 each
  hal::CanFrame r;
  // The oldest eight survive in order: an overrun never reorders.
  for (uint16_t i = 0; i < 8; ++i) {
    CHECK(b.Receive(&r));
    UNSIGNED_LONGS_EQUAL(0x200 + i, r.id);
  }
  CHECK_FALSE(b.Receive(&r));
}

TEST(InProcessBus, FiltersSelectByIdAndMask) {
  const sim::CanFilter f[] = {{0x080, 0x7FF}, {0x700, 0x780}};  // SYNC and heartbeats
  CHECK(b.SetFilters(f, 2));
  CHECK(a.Send(Frame(0x080, 0)));
  CHECK(a.Send(Frame(0x705, 1)));
  CHECK(a.Send(Frame(0x181, 8)));
  hal::CanFrame r;
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x080, r.id);
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x705, r.id);
  CHECK_FALSE(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(1, b.stats().filtered);
  UNSIGNED_LONGS_EQUAL(3, c.Pending());  // c has no filter: all three

  CHECK(b.SetFilters(nullptr, 0));  // nothing
  CHECK(a.Send(Frame(0x080, 0)));
  CHECK_FALSE(b.Receive(&r));
  b.AcceptAll();
  CHECK(a.Send(Frame(0x080, 0)));
  CHECK(b.Receive(&r));

  sim::CanFilter too_many[sim::InProcessCanPortBase::kMaxFilters + 1] = {};
  CHECK_FALSE(b.SetFilters(too_many, sim::InProcessCanPortBase::kMaxFilters + 1));
}

TEST(InProcessBus, CountsWorstCaseBitsForLoad) {
  for (int i = 0; i < 10; ++i) CHECK(a.Send(Frame(0x181, 8)));
  CHECK(a.Send(Frame(0x080, 0)));
  UNSIGNED_LONGS_EQUAL(11, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(10 * 135 + 55, bus.stats().bits);
  // 1405 bits in 2 ms at 1 Mbit/s.
  DOUBLES_EQUAL(0.7025, static_cast<double>(bus.Load(2000)), 1e-6);
  bus.ResetStats();
  UNSIGNED_LONGS_EQUAL(0, bus.stats().bits);
}

TEST(InProcessBus, InjectedDropsLoseFramesButOccupyTheWire) {
  bus.InjectDrop(2);
  for (int i = 0; i < 3; ++i) CHECK(a.Send(Frame(static_cast<uint16_t>(0x300 + i), 2)));
  hal::CanFrame r;
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x302, r.id);
  CHECK_FALSE(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(2, bus.stats().dropped);
  UNSIGNED_LONGS_EQUAL(3, bus.stats().frames);

  bus.InjectDropEvery(3);
  for (int i = 0; i < 6; ++i) CHECK(a.Send(Frame(0x400, 0)));
  UNSIGNED_LONGS_EQUAL(4, b.Pending());
  bus.InjectDropEvery(0);
}

TEST(InProcessBus, InjectedCorruptionAltersWhatReceiversSee) {
  bus.InjectCorrupt(1, 2, 0xFF, 3);
  CHECK(a.Send(Frame(0x201, 8, 0x00)));
  CHECK(a.Send(Frame(0x201, 8, 0x00)));
  hal::CanFrame r;
  CHECK(b.Receive(&r));
  UNSIGNED_LONGS_EQUAL(3, r.dlc);
  UNSIGNED_LONGS_EQUAL(0x02 ^ 0xFF, r.data[2]);
  CHECK(c.Receive(&r));
  UNSIGNED_LONGS_EQUAL(3, r.dlc);
  CHECK(b.Receive(&r));  // the second frame is intact
  UNSIGNED_LONGS_EQUAL(8, r.dlc);
  UNSIGNED_LONGS_EQUAL(0x02, r.data[2]);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().corrupted);
}

TEST(InProcessBus, BusOffPortNeitherSendsNorReceives) {
  b.InjectBusState(hal::CanBusState::kBusOff);
  CHECK(b.BusState() == hal::CanBusState::kBusOff);
  CHECK_FALSE(b.Send(Frame(0x100, 0)));
  CHECK(a.Send(Frame(0x100, 0)));
  UNSIGNED_LONGS_EQUAL(0, b.Pending());
  UNSIGNED_LONGS_EQUAL(1, c.Pending());
  b.InjectErrorFrames(5, 255, 12);
  UNSIGNED_LONGS_EQUAL(5, b.ErrorCounters().error_frames);
  UNSIGNED_LONGS_EQUAL(255, b.ErrorCounters().tec);
  b.InjectBusState(hal::CanBusState::kErrorActive);
  CHECK(b.Send(Frame(0x100, 0)));
}

TEST(InProcessBus, PortsDetachOnDestructionAndCapacityIsFixed) {
  {
    sim::InProcessCanPort<2> temp;
    CHECK(bus.Attach(&temp));
    UNSIGNED_LONGS_EQUAL(4, bus.PortCount());
    CHECK_FALSE(bus.Attach(&temp));  // already attached
  }
  UNSIGNED_LONGS_EQUAL(3, bus.PortCount());
  CHECK(a.Send(Frame(0x100, 0)));  // no dangling delivery
  sim::InProcessCanPort<1> extra[sim::InProcessCanBus::kMaxPorts];
  size_t attached = 0;
  for (auto& p : extra) attached += bus.Attach(&p) ? 1u : 0u;
  UNSIGNED_LONGS_EQUAL(sim::InProcessCanBus::kMaxPorts - 3, attached);
}

TEST(InProcessBus, BufferedPortTakesFramesInOneGoAndLosesNone) {
  sim::BufferedCanPort<4> buffered(&b);
  for (uint16_t i = 0; i < 6; ++i) CHECK(a.Send(Frame(static_cast<uint16_t>(0x100 + i), 1)));
  hal::CanFrame r;
  CHECK_FALSE(buffered.Receive(&r));          // nothing until a refill
  UNSIGNED_LONGS_EQUAL(4, buffered.Refill());  // its capacity
  UNSIGNED_LONGS_EQUAL(2, b.Pending());        // the rest waits in the inner port
  for (uint16_t i = 0; i < 4; ++i) {
    CHECK(buffered.Receive(&r));
    UNSIGNED_LONGS_EQUAL(0x100 + i, r.id);
  }
  UNSIGNED_LONGS_EQUAL(2, buffered.Refill());
  CHECK(buffered.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x104, r.id);
  CHECK(buffered.Send(Frame(0x300, 0)));  // sends go straight through
  CHECK(a.Receive(&r));
  UNSIGNED_LONGS_EQUAL(0x300, r.id);
  UNSIGNED_LONGS_EQUAL(0, b.ErrorCounters().rx_overruns);
}

// The transmit queue holds what its node sends until Flush(), then puts it on the bus in
// order; it refuses at Send what the port would refuse (invalid, bus-off) and a full queue.
TEST(InProcessBus, TransmitQueueHoldsFramesUntilFlushAndKeepsTheirOrder) {
  sim::TransmitQueuePort<3> tx(&a);
  for (uint16_t i = 0; i < 3; ++i) CHECK(tx.Send(Frame(static_cast<uint16_t>(0x180 + i), 2)));
  CHECK_FALSE(tx.Send(Frame(0x190, 2)));  // the queue is full
  UNSIGNED_LONGS_EQUAL(1, tx.queue_full());
  hal::CanFrame r;
  CHECK_FALSE(b.Receive(&r));  // nothing on the wire yet
  UNSIGNED_LONGS_EQUAL(0, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(3, tx.Flush());
  for (uint16_t i = 0; i < 3; ++i) {
    CHECK(b.Receive(&r));
    UNSIGNED_LONGS_EQUAL(0x180 + i, r.id);
  }
  UNSIGNED_LONGS_EQUAL(3, bus.stats().frames);
  UNSIGNED_LONGS_EQUAL(0, tx.Pending());
  while (c.Receive(&r)) {
  }

  hal::CanFrame bad = Frame(0x800, 2);  // an 11-bit id out of range: refused now, counted by the port
  CHECK_FALSE(tx.Send(bad));
  UNSIGNED_LONGS_EQUAL(1, a.stats().send_rejected);
  a.InjectBusState(hal::CanBusState::kBusOff);
  CHECK_FALSE(tx.Send(Frame(0x181, 1)));
  UNSIGNED_LONGS_EQUAL(0, tx.Pending());
  a.InjectBusState(hal::CanBusState::kErrorActive);

  // Bus-off between Send and Flush: the frame is lost at the flush and counted there.
  CHECK(tx.Send(Frame(0x182, 1)));
  a.InjectBusState(hal::CanBusState::kBusOff);
  UNSIGNED_LONGS_EQUAL(1, tx.Flush());
  UNSIGNED_LONGS_EQUAL(1, tx.flush_failed());
  CHECK_FALSE(c.Receive(&r));
  UNSIGNED_LONGS_EQUAL(3, bus.stats().frames);
}
