#pragma once
#include <cstdint>

#include "board/stm32f4/rm0090.hpp"
#include "hal/clock.hpp"

namespace board {

// hal::CycleCounter from the Cortex-M4 DWT cycle counter (CYCCNT), counting core clock
// cycles at 168 MHz.  Start() enables trace (DEMCR.TRCENA) and the counter (DWT_CTRL.CYCCNTENA).
class DwtCycleCounter final : public hal::CycleCounter {
 public:
  static constexpr uint32_t kCoreHz = 168000000u;
  explicit DwtCycleCounter(volatile uint32_t* dwt = rm0090::Periph(rm0090::DWT_BASE),
                           volatile uint32_t* core_debug = rm0090::Periph(rm0090::COREDEBUG_BASE),
                           uint32_t core_hz = kCoreHz)
      : dwt_(dwt), core_debug_(core_debug), core_hz_(core_hz) {}
  void Start();
  uint32_t Cycles() const override;
  uint32_t CyclesPerSecond() const override { return core_hz_; }

 private:
  volatile uint32_t* dwt_;
  volatile uint32_t* core_debug_;
  uint32_t core_hz_;
};

}  // namespace board
