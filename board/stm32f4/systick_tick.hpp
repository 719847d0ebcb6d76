#pragma once
#include <cstdint>

#include "hal/clock.hpp"

namespace board {

// The scheduler's base tick from SysTick: an interrupt every core_hz / tick_hz cycles calls
// the registered function (the node's Scheduler::Tick) and advances the monotonic clock.
class SysTickTimer final : public hal::Clock {
 public:
  using TickFn = void (*)(void* context);
  // Returns false if the reload does not fit SysTick's 24 bits.
  bool Start(uint32_t core_hz, uint32_t tick_hz, TickFn fn, void* context);
  uint64_t NowMicros() const override;
  static void OnInterrupt();
};

}  // namespace board
