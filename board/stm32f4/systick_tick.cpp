#include "board/stm32f4/systick_tick.hpp"

namespace board {

using namespace rm0090;

namespace {
SysTickTimer::TickFn g_fn = nullptr;
void* g_ctx = nullptr;
volatile uint64_t g_ticks = 0;
uint32_t g_us_per_tick = 0;
}  // namespace

bool SysTickTimer::Start(uint32_t core_hz, uint32_t tick_hz, TickFn fn, void* context) {
  if (tick_hz == 0u || tick_hz > core_hz || 1000000u % tick_hz != 0u) return false;
  const uint32_t reload = core_hz / tick_hz - 1u;
  if (reload == 0u || reload > 0x00FFFFFFu) return false;
  g_fn = fn;
  g_ctx = context;
  g_ticks = 0;
  g_us_per_tick = 1000000u / tick_hz;
  Reg(syst_, SYST_RVR) = reload;
  Reg(syst_, SYST_CVR) = 0;
  Reg(syst_, SYST_CSR) = 0x7u;  // ENABLE | TICKINT | CLKSOURCE = core clock
  return true;
}

uint64_t SysTickTimer::NowMicros() const {
  uint64_t a, b;
  do {  // 64-bit read that may be torn by the interrupt: read until stable
    a = g_ticks;
    b = g_ticks;
  } while (a != b);
  return a * g_us_per_tick;
}

void SysTickTimer::OnInterrupt() {
  g_ticks = g_ticks + 1u;
  if (g_fn != nullptr) g_fn(g_ctx);
}

}  // namespace board

#ifdef __arm__
extern "C" void SysTick_Handler() { board::SysTickTimer::OnInterrupt(); }
#endif
