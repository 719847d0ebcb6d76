#pragma once
#include <cstdint>

#include "hal/clock.hpp"

namespace board {

// hal::CycleCounter from SysTick on the mps2-an386 (QEMU has no DWT cycle counter).  SysTick
// runs from the 25 MHz processor clock as a 24-bit down-counter; its wrap interrupt extends
// it to 32 bits.  Under `qemu -icount shift=0` one instruction takes 1 ns of virtual time,
// so one SysTick count is kInstructionsPerCount = 40 instructions: Cycles() returns
// instructions at that granularity.
class SysTickCounter final : public hal::CycleCounter {
 public:
  static constexpr uint32_t kInstructionsPerCount = 40;
  void Start();
  uint32_t Cycles() const override;
  uint32_t CyclesPerSecond() const override { return 1000000000u; }  // instructions/s under icount
  static void OnWrap();
};

}  // namespace board
