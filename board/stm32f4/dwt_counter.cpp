#include "board/stm32f4/dwt_counter.hpp"

namespace board {

namespace {
// ARMv7-M architecture registers (ARM DDI 0403, C1.8 and C1.6.5).
volatile uint32_t* const kDemcr = reinterpret_cast<volatile uint32_t*>(0xE000EDFCu);
volatile uint32_t* const kDwtCtrl = reinterpret_cast<volatile uint32_t*>(0xE0001000u);
volatile uint32_t* const kDwtCyccnt = reinterpret_cast<volatile uint32_t*>(0xE0001004u);
volatile uint32_t* const kDwtLar = reinterpret_cast<volatile uint32_t*>(0xE0001FB0u);
constexpr uint32_t kDemcrTrcena = 1u << 24;
constexpr uint32_t kDwtCtrlCyccntena = 1u << 0;
constexpr uint32_t kLarUnlock = 0xC5ACCE55u;
}  // namespace

void DwtCycleCounter::Start() {
  *kDemcr |= kDemcrTrcena;
  *kDwtLar = kLarUnlock;  // needed on parts with the lock implemented (harmless elsewhere)
  *kDwtCyccnt = 0;
  *kDwtCtrl |= kDwtCtrlCyccntena;
}

uint32_t DwtCycleCounter::Cycles() const { return *kDwtCyccnt; }

}  // namespace board
