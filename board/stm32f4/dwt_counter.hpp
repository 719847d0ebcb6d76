#pragma once
#include <cstdint>

#include "hal/clock.hpp"

namespace board {

// hal::CycleCounter from the Cortex-M4 DWT cycle counter (CYCCNT), counting core clock
// cycles at 168 MHz.  Start() enables trace (DEMCR.TRCENA) and the counter (DWT_CTRL.CYCCNTENA).
class DwtCycleCounter final : public hal::CycleCounter {
 public:
  static constexpr uint32_t kCoreHz = 168000000u;
  void Start();
  uint32_t Cycles() const override;
  uint32_t CyclesPerSecond() const override { return kCoreHz; }
};

}  // namespace board
