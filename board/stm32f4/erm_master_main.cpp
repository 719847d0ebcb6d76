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
#include "board/stm32f4/erm_node_config.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/node_common.hpp"
#include "firmware/apps/erm_master.hpp"

#ifndef ERM_MASTER_NODE_ID
#define ERM_MASTER_NODE_ID 1
#endif

namespace {

// CAN1_RX/TX only (the master has no bridge or encoder): PB8 AF9 with pull-up, PB9 AF9.
void ConfigureCanPins() {
  for (const board::AfPin& p : board::kJointDriveAfPins) {
    if (p.af == 9) board::GpioConfigureAlternate(board::GpioPort(p.port), p.pin, p.af, p.pull, false, p.speed);
  }
}

}  // namespace

// For a debugger (`print g_master`).
struct MasterImageState {
  board::NodeImageRecord image;
  volatile uint32_t boot_ok;
  volatile uint32_t state;         // erm_master::MasterState
  volatile uint32_t first_fault;   // fw::Fault
};
extern "C" {
MasterImageState g_master = {};
}

namespace {

board::GpioInput g_estop(board::GpioPort(board::kEstopPin.port), board::kEstopPin.pin, false, board::GpioPull::kUp);
board::NodeImage g_image(&g_master.image, board::kErmNodeTickHz);
erm_master::ErmMasterConfig g_config;
// Kept across watchdog and software resets (not cleared at start-up): the master's latched
// faults, boot count and EMCY history.  Boot() starts it afresh after a power-on.
__attribute__((section(".noinit"))) erm_master::MasterRetained g_retained;

void RecordNode(void* node) {
  const auto* n = static_cast<const erm_master::ErmMasterNode*>(node);
  g_master.state = static_cast<uint32_t>(n->state());
  g_master.first_fault = static_cast<uint32_t>(n->faults().First());
}

}  // namespace

int main() {
  const fw::ResetReason reset_reason = board::ReadAndClearResetReason();
  const bool clock_ok = g_image.StartClocks();
  g_estop.Init();
  ConfigureCanPins();
  // No SYNC, no heartbeat: the drives stay disabled.  The watchdog is not started yet.
  if (!clock_ok) g_image.Hold();
  // The master listens to every node of the ERM bus: accept all standard frames.
  if (!g_image.StartCan(nullptr, 0)) g_image.Hold();

  g_config.node_id = ERM_MASTER_NODE_ID;
  board::AddErmDriveGains(&g_config);
  static erm_master::ErmMasterNode node(g_config, g_image.can(), &g_estop);
  static erm_master::ErmMasterTask task{&node, g_image.clock()};
  g_image.AddTask({"erm_master_step", 1, 0, erm_master::kErmMasterStepBudgetCycles, erm_master::ErmMasterTask::Run,
                   &task});
  // Boot runs the controller's workspace sweep (unbounded by the 50 ms watchdog's measure):
  // the watchdog starts after it, just before the tick.
  node.AttachRetained(&g_retained);
  g_master.boot_ok = node.Boot(0, reset_reason) ? 1u : 0u;
  g_image.StartWatchdog();
  g_image.Run(RecordNode, &node);
}
