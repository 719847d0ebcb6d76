#pragma once
// What the two STM32F4 node images (erm_master_main.cpp, joint_drive_main.cpp) share: the
// node id read at boot, the watchdog rule, and the bring-up and main loop (NodeImage) with
// the part of the run-time record a debugger reads that both have.
#include <cstddef>
#include <cstdint>

#include "board/stm32f4/bxcan.hpp"
#include "board/stm32f4/can1_irq.hpp"
#include "board/stm32f4/clock_tree.hpp"
#include "board/stm32f4/dwt_counter.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/rm0090.hpp"
#include "board/stm32f4/systick_tick.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/core/reset_reason.hpp"
#include "firmware/core/scheduler.hpp"

namespace board {

// Board-id straps: PB0 (bit 0) and PB1 (bit 1), inputs with pull-ups; a strap (0 ohm or
// jumper) to GND sets the bit.  No strap fitted reads 0, so a board without straps takes the
// image's compile-time default id.  PB0/PB1 are free on the joint-drive pin map.
constexpr GpioPin kBoardIdPins[2] = {{'B', 0}, {'B', 1}};

// The 2-bit strap value (0..3).  GPIOB's clock must be on (ClockTree::EnablePeripheralClocks).
// Why the chip reset, from RCC_CSR (RM0090 7.3.21), then the flags cleared (RMVF) so that the
// next reset reports its own.  A watchdog or software reset also pulses NRST (PINRSTF is set
// with them) and a power-on sets PORRSTF and PINRSTF: the specific flags are tested first.
inline fw::ResetReason ReadAndClearResetReason(volatile uint32_t* rcc = rm0090::Periph(rm0090::RCC_BASE)) {
  using namespace rm0090;
  const uint32_t csr = Reg(rcc, RCC_CSR);
  Reg(rcc, RCC_CSR) = csr | RCC_CSR_RMVF;
  if ((csr & (RCC_CSR_IWDGRSTF | RCC_CSR_WWDGRSTF)) != 0) return fw::ResetReason::kWatchdog;
  if ((csr & (RCC_CSR_PORRSTF | RCC_CSR_BORRSTF)) != 0) return fw::ResetReason::kPowerOn;
  if ((csr & RCC_CSR_SFTRSTF) != 0) return fw::ResetReason::kSoftware;
  if ((csr & RCC_CSR_PINRSTF) != 0) return fw::ResetReason::kResetPin;
  return fw::ResetReason::kUnknown;
}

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

// The first words of each image's record for a debugger (`print g_master`, `print g_drive`).
struct NodeImageRecord {
  volatile uint32_t clock_status;  // board::ClockStatus
  volatile uint32_t can_status;    // board::CanStatus
  volatile uint32_t iwdg_status;   // board::IwdgStatus
  volatile uint32_t kicks;
  volatile uint32_t step_max_cycles;
  volatile uint32_t overruns;
};

// The bring-up and main loop both node images share: the clock tree at 168 MHz, bxCAN1 at
// 1 Mbit/s received through the CAN1_RX0 interrupt, the DWT cycle counter timing one
// scheduler task run on every SysTick tick with kLatchAndStop, the IWDG (kWatchdogMs) frozen
// under a debugger and kicked only while the scheduler is healthy (WatchdogGate).  What comes
// in between (pins, the node's own peripherals, the node and its task) is the image's.
// One static instance per image: the SysTick and CAN interrupts refer to its members.
class NodeImage {
 public:
  static constexpr uint32_t kWatchdogMs = 50;

  NodeImage(NodeImageRecord* record, uint32_t tick_hz)
      : record_(record), scheduler_(&cycles_, &sched_faults_, tick_hz, fw::OverrunPolicy::kLatchAndStop) {}

  // Clock tree and peripheral clocks.  False on the HSI fallback: an image must not run on
  // the wrong clock (the CAN, PWM and tick timings assume 168 MHz).
  bool StartClocks() {
    ClockTree clocks;
    clk_ = clocks.Configure();
    record_->clock_status = static_cast<uint32_t>(clk_.status);
    clocks.EnablePeripheralClocks();
    return clk_.status == ClockStatus::kOk;
  }
  const ClockFrequencies& freq() const { return clk_.freq; }

  // From here on the chip resets unless the main loop (or Hold) kicks it.
  void StartWatchdog() {
    FreezeIwdgInDebug();
    record_->iwdg_status = static_cast<uint32_t>(watchdog_.Start(kWatchdogMs));
    watchdog_started_ = true;
  }

  // bxCAN1 on the APB1 clock with these acceptance rules (none: every standard frame), then
  // the CAN1_RX0 interrupt.  False: the node must stay off the bus.
  bool StartCan(const CanFilterRule* rules, size_t count) {
    BxCanConfig cc;
    cc.pclk1_hz = clk_.freq.pclk1_hz;
    CanStatus cs = can_.Init(cc);
    if (cs == CanStatus::kOk) cs = can_.SetFilters(rules, count);
    record_->can_status = static_cast<uint32_t>(cs);
    if (cs != CanStatus::kOk) return false;
    InstallCan1Rx0Interrupt(&can_);
    return true;
  }
  // constexpr: the addresses are link-time constants, so a node built on them at namespace or
  // function scope is initialised statically (no guard, no start-up code).
  constexpr BxCan* can() { return &can_; }
  constexpr const hal::Clock* clock() const { return &tick_; }

  // The node's one task, on every tick; an overrun stops the scheduler and calls safe_state.
  void AddTask(const fw::TaskSpec& task, fw::TaskFn safe_state = nullptr, void* context = nullptr) {
    scheduler_.AddTask(task);
    if (safe_state != nullptr) scheduler_.SetSafeStateHook(safe_state, context);
  }

  // Starts the cycle counter and the tick, then for ever: sleep until an interrupt, sample the
  // CAN error state (the RX FIFO is drained by its interrupt), kick the watchdog while the
  // scheduler is healthy, update the record, then `each(context)` for the image's own fields.
  [[noreturn]] void Run(void (*each)(void*) = nullptr, void* context = nullptr) {
    cycles_.Start();
    tick_.Start(clk_.freq.hclk_hz, scheduler_.TickHz(), OnTick, &scheduler_);
    WatchdogGate gate;
    for (;;) {
      __asm volatile("wfi");
      can_.Poll();
      if (gate.Healthy(scheduler_)) {
        watchdog_.Kick();
        record_->kicks = record_->kicks + 1u;
      }
      record_->step_max_cycles = scheduler_.Stats(0).max_cycles;
      record_->overruns = scheduler_.Stats(0).overruns;
      if (each != nullptr) each(context);
    }
  }

  // An image that cannot run waits in its safe state; a started watchdog is kept quiet, so the
  // board stays there rather than in a reset loop.  Not inlined: every refusal shares one loop.
  [[noreturn, gnu::noinline]] void Hold() {
    for (;;) {
      if (watchdog_started_) watchdog_.Kick();
      __asm volatile("wfi");
    }
  }

 private:
  static void OnTick(void* scheduler) { static_cast<fw::Scheduler*>(scheduler)->Tick(); }

  NodeImageRecord* record_;
  ClockTreeResult clk_;
  BxCan can_;
  DwtCycleCounter cycles_;
  SysTickTimer tick_;
  Iwdg watchdog_;
  bool watchdog_started_ = false;
  fw::FaultLatch sched_faults_;
  fw::Scheduler scheduler_;
};

}  // namespace board
