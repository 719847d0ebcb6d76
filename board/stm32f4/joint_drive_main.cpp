// joint_drive_stm32f4: the ERM joint-drive node (canopen::DriveNode, CiA 402 CSP) on the
// STM32F405 joint-drive board: bxCAN1 at 1 Mbit/s (PB8/PB9), TIM1 H-bridge PWM (PA8/PB13,
// PA9/PB14, BKIN PB12), TIM3 encoder (PA6/PA7), brake PC0, gate-driver enable PC1.
//
// Time: SysTick at 10 kHz runs fw::Scheduler::Tick from its interrupt; the one task is
// canopen::DriveNodeTask (PollCan + Tick, one context as DriveNode requires); CAN frames are
// queued by the CAN1_RX0 interrupt.  The DWT cycle counter times the task against its budget;
// an overrun stops the scheduler (kLatchAndStop) and the safe-state hook cuts the bridge and
// engages the brake.  The IWDG (50 ms) is kicked from the main loop only while the scheduler
// is healthy, so a stopped scheduler or a dead tick resets the chip (reset state: PWM pins
// low, brake and enable lines pulled to their safe levels by the board's resistors).
//
// Node id: JOINT_DRIVE_NODE_ID (compile-time default 2) + the board-id straps PB0/PB1
// (node_common.hpp): no strap -> 2 (d1), PB0 to GND -> 3 (theta2), PB1 -> 4 (theta3).  Both
// straps (5, the wrist's id) is refused: the node stays off the bus with the bridge off and
// sets g_drive.id_invalid.
#include "board/stm32f4/board_pins.hpp"
#include "board/stm32f4/bxcan.hpp"
#include "board/stm32f4/can1_irq.hpp"
#include "board/stm32f4/clock_tree.hpp"
#include "board/stm32f4/dwt_counter.hpp"
#include "board/stm32f4/erm_node_config.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/hbridge_pwm.hpp"
#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/node_common.hpp"
#include "board/stm32f4/systick_tick.hpp"
#include "board/stm32f4/timer_encoder.hpp"
#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/canopen/drive_node.hpp"
#include "firmware/core/scheduler.hpp"

#ifndef JOINT_DRIVE_NODE_ID
#define JOINT_DRIVE_NODE_ID 2
#endif

namespace {

constexpr uint8_t kDefaultNodeId = JOINT_DRIVE_NODE_ID;
static_assert(kDefaultNodeId >= 2 && kDefaultNodeId <= 4, "ERM drives are nodes 2 (d1), 3 (theta2), 4 (theta3)");
constexpr uint32_t kTickHz = board::kErmNodeTickHz;
// Drive step budget: PollCan with a SYNC + RPDO1 + TPDO1 and the joint tick together measure
// about 1,600 instructions on the emulated M4F (bench drive_can_poll + drive_tick); 8,400
// cycles is half the 100 us tick at 168 MHz, room for flash wait states and the CAN driver.
constexpr uint32_t kStepBudgetCycles = 8400;
constexpr uint32_t kWatchdogMs = 50;

// The gate-driver enable follows the bridge: Enable(true) raises PC1 then sets MOE,
// Enable(false) clears MOE then drops PC1.
class GatedBridge final : public hal::PwmChannel {
 public:
  GatedBridge(board::HBridgePwm* pwm, board::GpioOutput* enable) : pwm_(pwm), enable_(enable) {}
  void SetDuty(float d) override { pwm_->SetDuty(d); }
  void Enable(bool on) override {
    if (on) {
      enable_->Set(true);
      pwm_->Enable(true);
    } else {
      pwm_->Enable(false);
      enable_->Set(false);
    }
  }
  bool Enabled() const override { return pwm_->Enabled(); }
  bool DriverFault() const override { return pwm_->DriverFault(); }

 private:
  board::HBridgePwm* pwm_;
  board::GpioOutput* enable_;
};

}  // namespace

// For a debugger (`print g_drive`).
struct DriveImageState {
  volatile uint32_t clock_status;  // board::ClockStatus
  volatile uint32_t can_status;    // board::CanStatus
  volatile uint32_t iwdg_status;   // board::IwdgStatus
  volatile uint32_t node_id;
  volatile uint32_t id_invalid;
  volatile uint32_t pwm_ok;
  volatile uint32_t encoder_ok;
  volatile uint32_t kicks;
  volatile uint32_t step_max_cycles;
  volatile uint32_t overruns;
};
extern "C" {
DriveImageState g_drive = {};
}

namespace {

board::GpioOutput g_brake(board::GpioPort(board::kBrakePin.port), board::kBrakePin.pin, false);  // high = released
board::GpioOutput g_enable(board::GpioPort(board::kEnablePin.port), board::kEnablePin.pin, true);
board::HBridgePwm g_pwm;
GatedBridge g_bridge(&g_pwm, &g_enable);
board::TimerEncoder g_encoder;
board::BxCan g_can;
board::DwtCycleCounter g_cycles;
board::SysTickTimer g_tick;
board::Iwdg g_watchdog;
fw::FaultLatch g_sched_faults;
fw::Scheduler g_scheduler(&g_cycles, &g_sched_faults, kTickHz, fw::OverrunPolicy::kLatchAndStop);

void SafeState(void*) {
  g_bridge.Enable(false);
  g_brake.Set(true);
}

void OnTick(void*) { g_scheduler.Tick(); }

[[noreturn]] void HoldSafe() {
  for (;;) {
    g_watchdog.Kick();  // a board that cannot run stays in its safe state, not in a reset loop
    __asm volatile("wfi");
  }
}

}  // namespace

int main() {
  // Safe levels before anything else: brake engaged, gate driver disabled.
  board::ClockTree clocks;
  const board::ClockTreeResult clk = clocks.Configure();
  g_drive.clock_status = static_cast<uint32_t>(clk.status);
  clocks.EnablePeripheralClocks();
  g_brake.Init(true);
  g_enable.Init(false);
  board::ConfigureJointDriveAfPins();
  board::FreezeIwdgInDebug();
  g_drive.iwdg_status = static_cast<uint32_t>(g_watchdog.Start(kWatchdogMs));

  const uint8_t id = static_cast<uint8_t>(kDefaultNodeId + board::ReadBoardIdStraps());
  g_drive.node_id = id;
  // A drive must not run on the wrong clock (the PWM and CAN timings assume 168 MHz).
  if (id > 4) g_drive.id_invalid = 1;
  if (id > 4 || clk.status != board::ClockStatus::kOk) HoldSafe();

  board::HBridgePwmConfig pc;
  pc.timer_hz = clk.freq.tim_apb2_hz;
  g_drive.pwm_ok = g_pwm.Init(pc) ? 1u : 0u;
  g_drive.encoder_ok = g_encoder.Init() ? 1u : 0u;
  board::BxCanConfig cc;
  cc.pclk1_hz = clk.freq.pclk1_hz;
  board::CanStatus cs = g_can.Init(cc);
  const board::CanFilterRule rules[] = {
      {canopen::kCobNmt, 0x7FF},
      {canopen::kCobSync, 0x7FF},
      {static_cast<uint16_t>(canopen::kCobRpdo1Base + id), 0x7FF},
      {static_cast<uint16_t>(canopen::kCobSdoRxBase + id), 0x7FF},
      {static_cast<uint16_t>(canopen::kCobHeartbeatBase + erm_master::kDefaultMasterId), 0x7FF},
  };
  if (cs == board::CanStatus::kOk) cs = g_can.SetFilters(rules, sizeof rules / sizeof rules[0]);
  g_drive.can_status = static_cast<uint32_t>(cs);
  if (cs != board::CanStatus::kOk || g_drive.pwm_ok == 0u || g_drive.encoder_ok == 0u) HoldSafe();
  board::InstallCan1Rx0Interrupt(&g_can);

  g_cycles.Start();
  static canopen::DriveNode node(board::ErmDriveNodeConfig(id), &g_can, &g_encoder, &g_bridge, &g_brake);
  static canopen::DriveNodeTask task{&node, &g_tick};
  g_scheduler.AddTask({"drive_step", 1, 0, kStepBudgetCycles, canopen::DriveNodeTask::Run, &task});
  g_scheduler.SetSafeStateHook(SafeState, nullptr);
  node.Boot(0);
  g_tick.Start(clk.freq.hclk_hz, kTickHz, OnTick, nullptr);

  board::WatchdogGate gate;
  for (;;) {
    __asm volatile("wfi");
    g_can.Poll();  // samples ESR for bus-off / error counts (the RX FIFO is drained by its interrupt)
    if (gate.Healthy(g_scheduler)) {
      g_watchdog.Kick();
      g_drive.kicks = g_drive.kicks + 1u;
    }
    g_drive.step_max_cycles = g_scheduler.Stats(0).max_cycles;
    g_drive.overruns = g_scheduler.Stats(0).overruns;
  }
}
