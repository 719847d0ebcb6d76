#pragma once
#include <cstdint>

#include "board/stm32f4/rm0090.hpp"
#include "hal/clock.hpp"

namespace board {

// The scheduler's base tick from SysTick: an interrupt every core_hz / tick_hz cycles calls
// the registered function (the node's Scheduler::Tick) and advances the monotonic clock.
// One SysTick per core, so the tick state is static; the register base is injectable for tests.
class SysTickTimer final : public hal::Clock {
 public:
  using TickFn = void (*)(void* context);
  explicit SysTickTimer(volatile uint32_t* syst = rm0090::Periph(rm0090::SYSTICK_BASE)) : syst_(syst) {}
  // Returns false (nothing written) if the reload does not fit SysTick's 24 bits or tick_hz
  // does not divide into whole microseconds.
  bool Start(uint32_t core_hz, uint32_t tick_hz, TickFn fn, void* context);
  uint64_t NowMicros() const override;
  static void OnInterrupt();

 private:
  volatile uint32_t* syst_;
};

}  // namespace board
