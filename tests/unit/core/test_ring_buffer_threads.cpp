// fw::RingBuffer between two threads: the producer plays the bxCAN RX interrupt, the consumer
// the main loop.  Counted, not timed: every item pushed arrives exactly once and in order, or
// is refused and counted as dropped by both sides; a slot is never read before it is written
// (each item carries a check word derived from its sequence number).  Under ThreadSanitizer
// (preset host-tsan, label tsan) a missing release/acquire pair is reported as a data race on
// the slot: with the former volatile indices it was.
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "CppUTest/TestHarness.h"
#include "firmware/core/ring_buffer.hpp"

namespace {

// Wider than one word, so a torn or not-yet-written slot shows in the check words.
struct Item {
  uint32_t seq = 0;
  uint32_t check = 0;  // ~seq
  uint64_t wide = 0;   // seq * kOdd
};
constexpr uint64_t kOdd = 0x9E3779B97F4A7C15ull;
constexpr size_t kCapacity = 8;
constexpr uint32_t kItems = 100000;
// Pushed while the consumer is held: a burst longer than the queue, so some drops are certain
// whatever the scheduling.
constexpr uint32_t kBurst = static_cast<uint32_t>(kCapacity) + 5;

Item MakeItem(uint32_t seq) { return Item{seq, ~seq, seq * kOdd}; }

}  // namespace

TEST_GROUP(RingBufferThreads){};

TEST(RingBufferThreads, EveryItemArrivesOnceInOrderOrIsCountedDropped) {
  fw::RingBuffer<Item, kCapacity> q;
  std::atomic<bool> hold_request{false};  // producer -> consumer: stop popping
  std::atomic<bool> holding{false};       // consumer -> producer: stopped
  std::atomic<bool> release{false};       // producer -> consumer: go on
  std::atomic<bool> producer_done{false};

  // Written by the producer only, read after join.
  std::vector<uint8_t> dropped(kItems + 1, 0);
  uint32_t producer_drops = 0;

  std::thread producer([&] {
    for (uint32_t seq = 1; seq <= kItems; ++seq) {
      if (seq == kItems / 2) {
        // Hold the consumer, then overfill the queue.
        hold_request.store(true, std::memory_order_release);
        while (!holding.load(std::memory_order_acquire)) std::this_thread::yield();
        for (uint32_t k = 0; k < kBurst && seq <= kItems; ++k, ++seq) {
          if (!q.Push(MakeItem(seq))) {
            dropped[seq] = 1;
            ++producer_drops;
          }
        }
        release.store(true, std::memory_order_release);
        if (seq > kItems) break;
      }
      if (!q.Push(MakeItem(seq))) {
        dropped[seq] = 1;
        ++producer_drops;
      }
    }
    producer_done.store(true, std::memory_order_release);
  });

  // Consumer (this thread): counts only, asserts after the join.
  std::vector<uint8_t> received(kItems + 1, 0);
  uint32_t received_count = 0;
  uint32_t duplicates = 0;
  uint32_t out_of_order = 0;
  uint32_t bad_payload = 0;
  uint32_t last_seq = 0;
  bool held = false;
  for (;;) {
    if (!held && hold_request.load(std::memory_order_acquire)) {
      held = true;
      holding.store(true, std::memory_order_release);
      while (!release.load(std::memory_order_acquire)) std::this_thread::yield();
    }
    // Read the flag before popping: once it is set, whatever is still queued is the rest.
    const bool done = producer_done.load(std::memory_order_acquire);
    Item item;
    if (q.Pop(&item)) {
      if (item.check != ~item.seq || item.wide != item.seq * kOdd || item.seq == 0 || item.seq > kItems) {
        ++bad_payload;
        continue;
      }
      if (item.seq <= last_seq) ++out_of_order;
      last_seq = item.seq;
      if (received[item.seq]) ++duplicates;
      received[item.seq] = 1;
      ++received_count;
    } else if (done) {
      break;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();

  LONGS_EQUAL(0, bad_payload);
  LONGS_EQUAL(0, out_of_order);
  LONGS_EQUAL(0, duplicates);
  // Exactly once: each sequence number was received or dropped, never both, never neither.
  uint32_t both = 0;
  uint32_t neither = 0;
  for (uint32_t seq = 1; seq <= kItems; ++seq) {
    if (received[seq] && dropped[seq]) ++both;
    if (!received[seq] && !dropped[seq]) ++neither;
  }
  LONGS_EQUAL(0, both);
  LONGS_EQUAL(0, neither);
  LONGS_EQUAL(kItems, received_count + producer_drops);
  // The queue's own count agrees with what the producer saw refused.
  LONGS_EQUAL(producer_drops, q.Dropped());
  // The held burst overfilled the queue: at least kBurst - kCapacity refusals.
  CHECK_TRUE(producer_drops >= kBurst - kCapacity);
  CHECK_TRUE(held);
  CHECK_TRUE(q.Empty());
}
