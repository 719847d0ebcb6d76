#pragma once
// What the two STM32F4 node images (erm_master_main.cpp, joint_drive_main.cpp) share: the
// node id read at boot, the watchdog rule, and the run-time record a debugger reads.
#include <cstdint>

#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/rm0090.hpp"
#include "firmware/core/scheduler.hpp"

namespace board {

// Board-id straps: PB0 (bit 0) and PB1 (bit 1), inputs with pull-ups; a strap (0 ohm or
// jumper) to GND sets the bit.  No strap fitted reads 0, so a board without straps takes the
// image's compile-time default id.  PB0/PB1 are free on the joint-drive pin map.
constexpr GpioPin kBoardIdPins[2] = {{'B', 0}, {'B', 1}};

// The 2-bit strap value (0..3).  GPIOB's clock must be on (ClockTree::EnablePeripheralClocks).
inline uint8_t ReadBoardIdStraps() {
  uint8_t v = 0;
  for (uint8_t b = 0; b < 2; ++b) {
    GpioInput in(GpioPort(kBoardIdPins[b].port), kBoardIdPins[b].pin, /*active_low=*/true, GpioPull::kUp);
    in.Init();
    // The pull-up needs a moment to charge the pin (tens of ns on a bare pin): a few reads.
    bool set = false;
    for (int i = 0; i < 16; ++i) set = in.Read();
    if (set) v = static_cast<uint8_t>(v | (1u << b));
  }
  return v;
}

// The watchdog is kicked from the main loop only while the scheduler is healthy: not stopped
// by an overrun, and its tick advanced since the previous kick (a dead SysTick, or an
// interrupt stuck in a task, stops the kicks and the IWDG resets the chip into its safe
// reset state).
class WatchdogGate {
 public:
  bool Healthy(const fw::Scheduler& s) {
    const uint64_t t = s.TickCount();
    const bool ok = !s.Stopped() && t != last_tick_;
    last_tick_ = t;
    return ok;
  }

 private:
  uint64_t last_tick_ = ~0ull;
};

// Freezes the IWDG while a debugger halts the core (DBGMCU_APB1_FZ), so a halted node does
// not reset under the debugger; no effect without a debugger.
inline void FreezeIwdgInDebug() {
  volatile uint32_t* dbg = rm0090::Periph(rm0090::DBGMCU_BASE);
  rm0090::Reg(dbg, rm0090::DBGMCU_APB1_FZ) =
      rm0090::Reg(dbg, rm0090::DBGMCU_APB1_FZ) | rm0090::DBGMCU_APB1_FZ_DBG_IWDG_STOP;
}

}  // namespace board
