#include <set>
#include <utility>

#include "CppUTest/TestHarness.h"
#include "firmware/canopen/cia402.hpp"

using namespace canopen;
using S = Cia402State;

TEST_GROUP(Cia402){};

// The command coding of CiA 402 Table 28 as mask/value pairs — an independent statement of
// the decode (the code uses a bit-by-bit priority chain).
TEST(Cia402, DecodeAgreesWithMaskValueTable) {
  for (uint32_t cw = 0; cw <= 0xFFFF; ++cw) {
    const auto w = static_cast<uint16_t>(cw);
    const Cia402Command c = DecodeControlword(w);
    if (w & 0x80) {
      CHECK_TRUE(c == Cia402Command::kFaultReset);
    } else if ((w & 0x82) == 0x00) {
      CHECK_TRUE(c == Cia402Command::kDisableVoltage);
    } else if ((w & 0x86) == 0x02) {
      CHECK_TRUE(c == Cia402Command::kQuickStop);
    } else if ((w & 0x87) == 0x06) {
      CHECK_TRUE(c == Cia402Command::kShutdown);
    } else if ((w & 0x8F) == 0x07) {
      CHECK_TRUE(c == Cia402Command::kSwitchOn);
    } else {
      CHECK_EQUAL(0x0F, w & 0x8F);
      CHECK_TRUE(c == Cia402Command::kEnableOperation);
    }
  }
}

TEST(Cia402, StatuswordPatternsMatchTable30) {
  // (state, mask, value) from CiA 402 Table 30.
  struct Row { S s; uint16_t mask; uint16_t value; };
  const Row rows[] = {
      {S::kNotReadyToSwitchOn, 0x4F, 0x00}, {S::kSwitchOnDisabled, 0x4F, 0x40},
      {S::kReadyToSwitchOn, 0x6F, 0x21},    {S::kSwitchedOn, 0x6F, 0x23},
      {S::kOperationEnabled, 0x6F, 0x27},   {S::kQuickStopActive, 0x6F, 0x07},
      {S::kFaultReactionActive, 0x4F, 0x0F}, {S::kFault, 0x4F, 0x08},
  };
  for (const Row& r : rows) {
    const uint16_t sw = Cia402StateBits(r.s);
    LONGS_EQUAL(r.value, sw & r.mask);
    // Extra bits (remote, CSP following) do not change the decoded state.
    CHECK_TRUE(Cia402FromStatusword(static_cast<uint16_t>(sw | 0x3200)) == r.s);
  }
}

TEST(Cia402, TheEnableSequenceAndBack) {
  S s = S::kSwitchOnDisabled;
  uint16_t prev = 0;
  auto go = [&](uint16_t cw, S expect, int transition) {
    const Cia402Step st = Cia402Apply(s, cw, prev);
    CHECK_FALSE(st.refused);
    CHECK_TRUE(st.next == expect);
    LONGS_EQUAL(transition, st.transition);
    s = st.next;
    prev = cw;
  };
  go(0x06, S::kReadyToSwitchOn, 2);
  go(0x07, S::kSwitchedOn, 3);
  go(0x0F, S::kOperationEnabled, 4);
  go(0x0F, S::kOperationEnabled, 0);  // held: every RPDO repeats it
  go(0x07, S::kSwitchedOn, 5);
  go(0x06, S::kReadyToSwitchOn, 6);
  go(0x07, S::kSwitchedOn, 3);
  go(0x0F, S::kOperationEnabled, 4);
  go(0x06, S::kReadyToSwitchOn, 8);
  go(0x00, S::kSwitchOnDisabled, 7);
  go(0x06, S::kReadyToSwitchOn, 2);
  go(0x07, S::kSwitchedOn, 3);
  go(0x02, S::kSwitchOnDisabled, 10);
  go(0x06, S::kReadyToSwitchOn, 2);
  go(0x07, S::kSwitchedOn, 3);
  go(0x0F, S::kOperationEnabled, 4);
  go(0x00, S::kSwitchOnDisabled, 9);
  go(0x06, S::kReadyToSwitchOn, 2);
  go(0x07, S::kSwitchedOn, 3);
  go(0x0F, S::kOperationEnabled, 4);
  go(0x0B, S::kQuickStopActive, 11);  // quick stop: bit 2 low
  go(0x0F, S::kOperationEnabled, 16);
  go(0x02, S::kQuickStopActive, 11);
  go(0x00, S::kSwitchOnDisabled, 12);
}

TEST(Cia402, SkippingStatesIsRefused) {
  struct Row { S s; uint16_t cw; };
  const Row refused[] = {
      {S::kSwitchOnDisabled, 0x07}, {S::kSwitchOnDisabled, 0x0F},
      {S::kQuickStopActive, 0x06},  {S::kQuickStopActive, 0x07},
  };
  for (const Row& r : refused) {
    const Cia402Step st = Cia402Apply(r.s, r.cw, 0);
    CHECK_TRUE(st.refused);
    CHECK_TRUE(st.next == r.s);
  }
}

// Masters that send 0x06 then 0x0F: Enable operation in Ready to switch on is 3 + 4.
TEST(Cia402, EnableFromReadyToSwitchOnIsTransitions3And4) {
  const Cia402Step st = Cia402Apply(S::kReadyToSwitchOn, 0x0F, 0x06);
  CHECK_FALSE(st.refused);
  CHECK_TRUE(st.next == S::kOperationEnabled);
  LONGS_EQUAL(kTransition3And4, st.transition);
  CHECK_TRUE(Cia402Apply(S::kReadyToSwitchOn, 0x1F, 0x06).next == S::kOperationEnabled);  // bit 4: mode-specific
}

TEST(Cia402, FaultResetOnlyOnRisingEdge) {
  CHECK_TRUE(Cia402Apply(S::kFault, 0x80, 0x00).next == S::kSwitchOnDisabled);
  LONGS_EQUAL(15, Cia402Apply(S::kFault, 0x80, 0x00).transition);
  CHECK_TRUE(Cia402Apply(S::kFault, 0x80, 0x80).next == S::kFault);  // held high: no edge
  CHECK_TRUE(Cia402Apply(S::kFault, 0x0F, 0x00).next == S::kFault);
  CHECK_FALSE(Cia402Apply(S::kFault, 0x0F, 0x00).refused);  // ignored in Fault, not counted
  // Bit 7 outside Fault does nothing.
  CHECK_TRUE(Cia402Apply(S::kOperationEnabled, 0x8F, 0x0F).next == S::kOperationEnabled);
}

// Every (state, controlword) pair: the next state is the present one or a neighbour along
// the CiA 402 diagram — never a skip.
TEST(Cia402, ExhaustiveOnlyDiagramEdges) {
  const std::set<std::pair<S, S>> edges = {
      {S::kSwitchOnDisabled, S::kReadyToSwitchOn}, {S::kReadyToSwitchOn, S::kSwitchedOn},
      {S::kSwitchedOn, S::kOperationEnabled},      {S::kOperationEnabled, S::kSwitchedOn},
      {S::kSwitchedOn, S::kReadyToSwitchOn},       {S::kReadyToSwitchOn, S::kSwitchOnDisabled},
      {S::kOperationEnabled, S::kReadyToSwitchOn}, {S::kOperationEnabled, S::kSwitchOnDisabled},
      {S::kSwitchedOn, S::kSwitchOnDisabled},      {S::kOperationEnabled, S::kQuickStopActive},
      {S::kQuickStopActive, S::kSwitchOnDisabled}, {S::kFault, S::kSwitchOnDisabled},
      {S::kQuickStopActive, S::kOperationEnabled},
      {S::kReadyToSwitchOn, S::kOperationEnabled},  // 3 + 4 (CiA 402 allows it in one step)
  };
  for (int si = 0; si <= 7; ++si) {
    const auto s = static_cast<S>(si);
    for (uint32_t cw = 0; cw <= 0xFFFF; ++cw) {
      for (uint16_t prev : {uint16_t{0}, uint16_t{0x80}}) {
        const Cia402Step st = Cia402Apply(s, static_cast<uint16_t>(cw), prev);
        if (st.next == s) continue;
        CHECK_FALSE(st.refused);
        CHECK_TRUE(edges.count({s, st.next}) == 1);
      }
    }
  }
}
