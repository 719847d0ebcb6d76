#pragma once
#include <cstdint>

namespace hal {

// Monotonic time since boot.  On target: the tick timer; on the host: the lockstep clock,
// which advances only with the plant simulation.
class Clock {
 public:
  virtual uint64_t NowMicros() const = 0;

 protected:
  ~Clock() = default;
};

// Free-running cycle counter for execution-time measurement (DWT CYCCNT on STM32F4,
// SysTick-derived under QEMU).  Wraps at 2^32; differences of two reads are valid as long
// as less than one wrap elapses between them.
class CycleCounter {
 public:
  virtual uint32_t Cycles() const = 0;
  virtual uint32_t CyclesPerSecond() const = 0;

 protected:
  ~CycleCounter() = default;
};

}  // namespace hal
