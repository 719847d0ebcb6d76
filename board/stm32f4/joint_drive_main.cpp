// joint_drive_stm32f4: the ERM joint-drive node (canopen::DriveNode, CiA 402 CSP) on the
// STM32F405 joint-drive board: bxCAN1 at 1 Mbit/s (PB8/PB9), TIM1 H-bridge PWM (PA8/PB13,
// PA9/PB14, BKIN PB12), TIM3 encoder (PA6/PA7), brake PC0, gate-driver enable PC1, the
// e-stop chain on PC2 (pull-up, high = open: the drive cuts its own bridge in the same tick).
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
#include "board/stm32f4/erm_node_config.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/hbridge_pwm.hpp"
#include "board/stm32f4/node_common.hpp"
#include "board/stm32f4/timer_encoder.hpp"
#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/canopen/drive_node.hpp"

#ifndef JOINT_DRIVE_NODE_ID
#define JOINT_DRIVE_NODE_ID 2
#endif

namespace {

constexpr uint8_t kDefaultNodeId = JOINT_DRIVE_NODE_ID;
static_assert(kDefaultNodeId >= 2 && kDefaultNodeId <= 4, "ERM drives are nodes 2 (d1), 3 (theta2), 4 (theta3)");
// Drive step budget: PollCan with a SYNC + RPDO1 + TPDO1 and the joint tick together measure
// about 1,600 instructions on the emulated M4F (bench drive_can_poll + drive_tick); 8,400
// cycles is half the 100 us tick at 168 MHz, room for flash wait states and the CAN driver.
constexpr uint32_t kStepBudgetCycles = 8400;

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
  board::NodeImageRecord image;
  volatile uint32_t node_id;
  volatile uint32_t id_invalid;
  volatile uint32_t pwm_ok;
  volatile uint32_t encoder_ok;
};
extern "C" {
DriveImageState g_drive = {};
}

namespace {

board::GpioOutput g_brake(board::GpioPort(board::kBrakePin.port), board::kBrakePin.pin, false);  // high = released
board::GpioOutput g_enable(board::GpioPort(board::kEnablePin.port), board::kEnablePin.pin, true);
board::GpioInput g_estop(board::GpioPort(board::kEstopPin.port), board::kEstopPin.pin, false, board::GpioPull::kUp);
board::HBridgePwm g_pwm;
GatedBridge g_bridge(&g_pwm, &g_enable);
board::TimerEncoder g_encoder;
board::NodeImage g_image(&g_drive.image, board::kErmNodeTickHz);

void SafeState(void*) {
  g_bridge.Enable(false);
  g_brake.Set(true);
}

}  // namespace

int main() {
  const fw::ResetReason reset_reason = board::ReadAndClearResetReason();
  // Safe levels before anything else: brake engaged, gate driver disabled.
  const bool clock_ok = g_image.StartClocks();
  g_brake.Init(true);
  g_enable.Init(false);
  g_estop.Init();
  board::ConfigureJointDriveAfPins();
  g_image.StartWatchdog();

  const uint8_t id = static_cast<uint8_t>(kDefaultNodeId + board::ReadBoardIdStraps());
  g_drive.node_id = id;
  if (id > 4) g_drive.id_invalid = 1;
  if (id > 4 || !clock_ok) g_image.Hold();

  board::HBridgePwmConfig pc;
  pc.timer_hz = g_image.freq().tim_apb2_hz;
  g_drive.pwm_ok = g_pwm.Init(pc) ? 1u : 0u;
  g_drive.encoder_ok = g_encoder.Init() ? 1u : 0u;
  const board::CanFilterRule rules[] = {
      {canopen::kCobNmt, 0x7FF},
      {canopen::kCobSync, 0x7FF},
      {static_cast<uint16_t>(canopen::kCobRpdo1Base + id), 0x7FF},
      {static_cast<uint16_t>(canopen::kCobSdoRxBase + id), 0x7FF},
      {static_cast<uint16_t>(canopen::kCobHeartbeatBase + erm_master::kDefaultMasterId), 0x7FF},
  };
  if (!g_image.StartCan(rules, sizeof rules / sizeof rules[0]) || g_drive.pwm_ok == 0u || g_drive.encoder_ok == 0u) {
    g_image.Hold();
  }

  static canopen::DriveNode node(board::ErmDriveNodeConfig(id), g_image.can(), &g_encoder, &g_bridge, &g_brake,
                                 &g_estop);
  static canopen::DriveNodeTask task{&node, g_image.clock()};
  g_image.AddTask({"drive_step", 1, 0, kStepBudgetCycles, canopen::DriveNodeTask::Run, &task}, SafeState, nullptr);
  node.Boot(0, reset_reason);
  g_image.Run();
}
