#include "board/stm32f4/dwt_counter.hpp"

namespace board {

using namespace rm0090;

void DwtCycleCounter::Start() {
  Reg(core_debug_, COREDEBUG_DEMCR) = Reg(core_debug_, COREDEBUG_DEMCR) | COREDEBUG_DEMCR_TRCENA;
  Reg(dwt_, DWT_LAR) = DWT_LAR_UNLOCK;  // needed on parts with the lock implemented (harmless elsewhere)
  Reg(dwt_, DWT_CYCCNT) = 0;
  Reg(dwt_, DWT_CTRL) = Reg(dwt_, DWT_CTRL) | DWT_CTRL_CYCCNTENA;
}

uint32_t DwtCycleCounter::Cycles() const { return Reg(dwt_, DWT_CYCCNT); }

}  // namespace board
