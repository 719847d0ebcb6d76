#include "CppUTest/TestHarness.h"
#include "firmware/core/static_vector.hpp"

namespace {
int g_live = 0;
struct Counted {
  explicit Counted(int v) : value(v) { ++g_live; }
  Counted(const Counted& o) : value(o.value) { ++g_live; }
  Counted& operator=(const Counted& o) = default;
  ~Counted() { --g_live; }
  int value;
};
}  // namespace

TEST_GROUP(StaticVector){};

TEST(StaticVector, PushUntilFullThenRefuses) {
  fw::StaticVector<int, 3> v;
  CHECK_TRUE(v.push_back(1));
  CHECK_TRUE(v.push_back(2));
  CHECK_TRUE(v.push_back(3));
  CHECK_TRUE(v.full());
  CHECK_FALSE(v.push_back(4));
  LONGS_EQUAL(3, v.size());
  LONGS_EQUAL(3, v[2]);
}

TEST(StaticVector, DestroysWhatItHolds) {
  {
    fw::StaticVector<Counted, 4> v;
    v.emplace_back(1);
    v.emplace_back(2);
    LONGS_EQUAL(2, g_live);
    v.pop_back();
    LONGS_EQUAL(1, g_live);
  }
  LONGS_EQUAL(0, g_live);
}

TEST(StaticVector, SwapRemoveMovesLastIntoHole) {
  fw::StaticVector<int, 4> v;
  for (int i = 0; i < 4; ++i) v.push_back(i * 10);
  v.swap_remove(1);
  LONGS_EQUAL(3, v.size());
  LONGS_EQUAL(30, v[1]);
  v.swap_remove(7);  // out of range: nothing
  LONGS_EQUAL(3, v.size());
}

TEST(StaticVector, CopyIsDeep) {
  fw::StaticVector<Counted, 4> a;
  a.emplace_back(5);
  fw::StaticVector<Counted, 4> b = a;
  b[0].value = 6;
  LONGS_EQUAL(5, a[0].value);
  LONGS_EQUAL(2, g_live);
}
