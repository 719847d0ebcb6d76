#include "CppUTest/TestHarness.h"
#include "firmware/core/ring_buffer.hpp"

TEST_GROUP(RingBuffer){};

TEST(RingBuffer, FifoOrderAcrossWrap) {
  fw::RingBuffer<int, 3> q;
  int out = 0;
  for (int round = 0; round < 5; ++round) {
    CHECK_TRUE(q.Push(round * 2));
    CHECK_TRUE(q.Push(round * 2 + 1));
    CHECK_TRUE(q.Pop(&out));
    LONGS_EQUAL(round * 2, out);
    CHECK_TRUE(q.Pop(&out));
    LONGS_EQUAL(round * 2 + 1, out);
  }
  CHECK_TRUE(q.Empty());
  CHECK_FALSE(q.Pop(&out));
}

TEST(RingBuffer, FullRefusesAndCountsWithoutOverwriting) {
  fw::RingBuffer<int, 2> q;
  CHECK_TRUE(q.Push(1));
  CHECK_TRUE(q.Push(2));
  CHECK_TRUE(q.Full());
  CHECK_FALSE(q.Push(3));
  LONGS_EQUAL(1, q.Dropped());
  LONGS_EQUAL(2, q.Size());
  int out = 0;
  q.Pop(&out);
  LONGS_EQUAL(1, out);  // oldest survives
}
