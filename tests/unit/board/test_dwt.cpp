#include "CppUTest/TestHarness.h"
#include "board/stm32f4/dwt_counter.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

TEST_GROUP(Dwt){};

TEST(Dwt, StartEnablesTraceAndTheCycleCounter) {
  FakeRegs<DWT_WORDS> dwt;
  FakeRegs<COREDEBUG_WORDS> dbg;
  dwt.at(DWT_CYCCNT) = 1234;
  board::DwtCycleCounter c(dwt.base(), dbg.base());
  c.Start();
  CHECK(dbg.at(COREDEBUG_DEMCR) & COREDEBUG_DEMCR_TRCENA);
  UNSIGNED_LONGS_EQUAL(DWT_LAR_UNLOCK, dwt.at(DWT_LAR));
  CHECK(dwt.at(DWT_CTRL) & DWT_CTRL_CYCCNTENA);
  UNSIGNED_LONGS_EQUAL(0u, c.Cycles());
  dwt.at(DWT_CYCCNT) = 0xFFFFFFF0u;
  UNSIGNED_LONGS_EQUAL(0xFFFFFFF0u, c.Cycles());
  UNSIGNED_LONGS_EQUAL(168000000u, c.CyclesPerSecond());
}
