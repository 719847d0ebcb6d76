#include "CppUTest/TestHarness.h"
#include "board/stm32f4/systick_tick.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {
uint32_t g_calls = 0;
void CountTick(void* ctx) { ++*static_cast<uint32_t*>(ctx); }
}  // namespace

TEST_GROUP(SysTick) {
  FakeRegs<3> syst;
};

TEST(SysTick, ReloadForTenKilohertzAt168MHz) {
  board::SysTickTimer t(syst.base());
  g_calls = 0;
  CHECK_TRUE(t.Start(168000000u, 10000u, CountTick, &g_calls));
  UNSIGNED_LONGS_EQUAL(16799u, syst.at(SYST_RVR));  // 16800 cycles per tick
  UNSIGNED_LONGS_EQUAL(7u, syst.at(SYST_CSR));
  for (int i = 0; i < 25; ++i) board::SysTickTimer::OnInterrupt();  // counted, not timed
  LONGS_EQUAL(25, g_calls);
  UNSIGNED_LONGS_EQUAL(2500u, t.NowMicros());
}

TEST(SysTick, RejectsReloadsBeyond24BitsAndOddRates) {
  board::SysTickTimer t(syst.base());
  CHECK_FALSE(t.Start(168000000u, 1u, nullptr, nullptr));  // 168e6 cycles > 2^24
  CHECK_FALSE(t.Start(168000000u, 0u, nullptr, nullptr));
  CHECK_FALSE(t.Start(168000000u, 3000u, nullptr, nullptr));  // 333.3 us per tick
  CHECK_TRUE(syst.AllZero());
  CHECK_TRUE(t.Start(16000000u, 1000u, nullptr, nullptr));  // HSI fallback: 1 kHz
  UNSIGNED_LONGS_EQUAL(15999u, syst.at(SYST_RVR));
}
