// erm_master_stm32f4: the ERM master node (erm_master::ErmMasterNode: NMT master, SYNC
// producer at 500 Hz, the ERM Cartesian controller) on an STM32F405 board: bxCAN1 at 1 Mbit/s
// (PB8/PB9), the e-stop chain on PC2 (pull-up, high = pressed or wire cut).
//
// Time: SysTick at 10 kHz (the master's step rate: ErmMasterTask runs every 100 us tick and
// the SYNC period of 2 ms falls on every 20th) runs fw::Scheduler::Tick from its interrupt;
// CAN frames are queued by the CAN1_RX0 interrupt.  The DWT cycle counter times the step
// against kErmMasterStepBudgetCycles; an overrun stops the scheduler (kLatchAndStop): SYNC
// stops, so every drive's command watchdog faults it into its own safe state (PWM off, brake).
// The IWDG (50 ms) is kicked from the main loop only while the scheduler is healthy.
//
// Node id: erm_master::kDefaultMasterId (1), fixed at compile time (ERM_MASTER_NODE_ID):
// the drives consume the master's heartbeat at 0x701, so the master id is part of the bus
// design, not a per-board choice.
#include "board/stm32f4/board_pins.hpp"
#include "board/stm32f4/bxcan.hpp"
#include "board/stm32f4/can1_irq.hpp"
#include "board/stm32f4/clock_tree.hpp"
#include "board/stm32f4/dwt_counter.hpp"
#include "board/stm32f4/erm_node_config.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/node_common.hpp"
#include "board/stm32f4/systick_tick.hpp"
#include "firmware/apps/erm_master.hpp"
#include "firmware/core/scheduler.hpp"

#ifndef ERM_MASTER_NODE_ID
#define ERM_MASTER_NODE_ID 1
#endif

namespace {

constexpr uint32_t kTickHz = 10000;
constexpr uint32_t kWatchdogMs = 50;

// CAN1_RX/TX only (the master has no bridge or encoder): PB8 AF9 with pull-up, PB9 AF9.
void ConfigureCanPins() {
  for (const board::AfPin& p : board::kJointDriveAfPins) {
    if (p.af == 9) board::GpioConfigureAlternate(board::GpioPort(p.port), p.pin, p.af, p.pull, false, p.speed);
  }
}

}  // namespace

// For a debugger (`print g_master`).
struct MasterImageState {
  volatile uint32_t clock_status;  // board::ClockStatus
  volatile uint32_t can_status;    // board::CanStatus
  volatile uint32_t iwdg_status;   // board::IwdgStatus
  volatile uint32_t boot_ok;
  volatile uint32_t state;         // erm_master::MasterState
  volatile uint32_t first_fault;   // fw::Fault
  volatile uint32_t kicks;
  volatile uint32_t step_max_cycles;
  volatile uint32_t overruns;
};
extern "C" {
MasterImageState g_master = {};
}

namespace {

board::GpioInput g_estop(board::GpioPort(board::kEstopPin.port), board::kEstopPin.pin, false, board::GpioPull::kUp);
board::BxCan g_can;
board::DwtCycleCounter g_cycles;
board::SysTickTimer g_tick;
board::Iwdg g_watchdog;
fw::FaultLatch g_sched_faults;
fw::Scheduler g_scheduler(&g_cycles, &g_sched_faults, kTickHz, fw::OverrunPolicy::kLatchAndStop);
erm_master::ErmMasterConfig g_config;

void OnTick(void*) { g_scheduler.Tick(); }

// No SYNC, no heartbeat: the drives stay disabled.  The watchdog is not started yet.
[[noreturn]] void HoldOffBus() {
  for (;;) {
    __asm volatile("wfi");
  }
}

}  // namespace

int main() {
  board::ClockTree clocks;
  const board::ClockTreeResult clk = clocks.Configure();
  g_master.clock_status = static_cast<uint32_t>(clk.status);
  clocks.EnablePeripheralClocks();
  g_estop.Init();
  ConfigureCanPins();
  if (clk.status != board::ClockStatus::kOk) HoldOffBus();

  board::BxCanConfig cc;
  cc.pclk1_hz = clk.freq.pclk1_hz;
  board::CanStatus cs = g_can.Init(cc);
  // The master listens to every node of the ERM bus: accept all standard frames.
  if (cs == board::CanStatus::kOk) cs = g_can.SetFilters(nullptr, 0);
  g_master.can_status = static_cast<uint32_t>(cs);
  if (cs != board::CanStatus::kOk) HoldOffBus();
  board::InstallCan1Rx0Interrupt(&g_can);

  g_cycles.Start();
  g_config.node_id = ERM_MASTER_NODE_ID;
  board::AddErmDriveGains(&g_config);
  static erm_master::ErmMasterNode node(g_config, &g_can, &g_estop);
  static erm_master::ErmMasterTask task{&node, &g_tick};
  g_scheduler.AddTask({"erm_master_step", 1, 0, erm_master::kErmMasterStepBudgetCycles,
                       erm_master::ErmMasterTask::Run, &task});
  // Boot runs the controller's workspace sweep (unbounded by the 50 ms watchdog's measure):
  // the watchdog starts after it, just before the tick.
  g_master.boot_ok = node.Boot(0) ? 1u : 0u;
  board::FreezeIwdgInDebug();
  g_master.iwdg_status = static_cast<uint32_t>(g_watchdog.Start(kWatchdogMs));
  g_tick.Start(clk.freq.hclk_hz, kTickHz, OnTick, nullptr);

  board::WatchdogGate gate;
  for (;;) {
    __asm volatile("wfi");
    g_can.Poll();  // bus-off / error counters (the RX FIFO is drained by its interrupt)
    if (gate.Healthy(g_scheduler)) {
      g_watchdog.Kick();
      g_master.kicks = g_master.kicks + 1u;
    }
    g_master.state = static_cast<uint32_t>(node.state());
    g_master.first_fault = static_cast<uint32_t>(node.faults().First());
    g_master.step_max_cycles = g_scheduler.Stats(0).max_cycles;
    g_master.overruns = g_scheduler.Stats(0).overruns;
  }
}
