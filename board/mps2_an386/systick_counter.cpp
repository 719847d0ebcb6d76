#include "board/mps2_an386/systick_counter.hpp"

namespace board {

namespace {
volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);
constexpr uint32_t kReload = 0x00FFFFFFu;
volatile uint32_t g_wraps = 0;
uint32_t g_last_counts = 0;  // the last count returned (thread context only)
}  // namespace

void SysTickCounter::OnWrap() { g_wraps = g_wraps + 1u; }

void SysTickCounter::Start() {
  *kSystRvr = kReload;
  *kSystCvr = 0;
  *kSystCsr = 0x7u;  // ENABLE | TICKINT | CLKSOURCE=processor
  // Writing CVR clears it to 0; it takes the reload value on the next count.  Wait for that,
  // or the first reads would see 0 (= a full period elapsed) and then a backwards step.
  while (*kSystCvr == 0u) {
  }
}

uint32_t SysTickCounter::Cycles() const {
  // Read wraps, counter, wraps again: if a wrap happened in between, read the counter again.
  uint32_t w1, v, w2;
  do {
    w1 = g_wraps;
    v = *kSystCvr;
    w2 = g_wraps;
  } while (w1 != w2);
  uint32_t counts = w1 * (kReload + 1u) + (kReload - v);
  // Under -icount QEMU can show the reloaded CVR before the wrap interrupt has run (timers
  // are processed at translation-block boundaries): the count then steps back by one reload.
  // Count that wrap here; once the interrupt runs the plain sum agrees again.
  if (counts < g_last_counts && g_last_counts - counts <= kReload + 1u) counts += kReload + 1u;
  g_last_counts = counts;
  return counts * kInstructionsPerCount;
}

}  // namespace board

extern "C" void SysTick_Handler() { board::SysTickCounter::OnWrap(); }
