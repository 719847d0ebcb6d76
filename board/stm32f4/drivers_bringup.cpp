// STM32F4 driver bring-up image: every driver of this folder on the joint-drive pin map,
// for a first power-up of a board.  CAN runs in loopback + silent mode (no bus needed) and
// checks that a frame comes back through the CAN1_RX0 interrupt; the H-bridge stays disabled (MOE = 0) with the brake
// engaged.  Results stay in g_bringup for a debugger: `arm-none-eabi-gdb -ex 'print g_bringup'`.
#include "board/stm32f4/board_pins.hpp"
#include "board/stm32f4/bxcan.hpp"
#include "board/stm32f4/can1_irq.hpp"
#include "board/stm32f4/clock_tree.hpp"
#include "board/stm32f4/dwt_counter.hpp"
#include "board/stm32f4/gpio.hpp"
#include "board/stm32f4/hbridge_pwm.hpp"
#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/systick_tick.hpp"
#include "board/stm32f4/timer_encoder.hpp"

struct BringUpResult {
  volatile uint32_t clock_status;   // board::ClockStatus
  volatile uint32_t sysclk_hz;
  volatile uint32_t can_status;     // board::CanStatus
  volatile uint32_t can_loopback_ok;
  volatile uint32_t pwm_ok;
  volatile uint32_t encoder_ok;
  volatile uint32_t iwdg_status;    // board::IwdgStatus
  volatile uint32_t encoder_raw;
  volatile uint32_t estop;
  volatile uint32_t driver_fault;
  volatile uint32_t ticks;
};
extern "C" {
BringUpResult g_bringup = {};
}

namespace {
volatile uint32_t g_ticks = 0;
void OnTick(void*) { g_ticks = g_ticks + 1u; }
}  // namespace

int main() {
  board::ClockTree clocks;
  const board::ClockTreeResult clk = clocks.Configure();
  g_bringup.clock_status = static_cast<uint32_t>(clk.status);
  g_bringup.sysclk_hz = clk.freq.sysclk_hz;
  clocks.EnablePeripheralClocks();

  static board::DwtCycleCounter cycles(rm0090::Periph(rm0090::DWT_BASE),
                                       rm0090::Periph(rm0090::COREDEBUG_BASE), clk.freq.sysclk_hz);
  cycles.Start();

  // Safe levels first, then the pins that could move the motor.
  static board::GpioOutput brake(board::GpioPort(board::kBrakePin.port), board::kBrakePin.pin, false);
  static board::GpioOutput enable(board::GpioPort(board::kEnablePin.port), board::kEnablePin.pin, true);
  static board::GpioInput estop(board::GpioPort(board::kEstopPin.port), board::kEstopPin.pin, false,
                                board::GpioPull::kUp);
  brake.Init(true);
  enable.Init(false);
  estop.Init();
  board::ConfigureJointDriveAfPins();

  static board::HBridgePwm pwm;
  board::HBridgePwmConfig pc;
  pc.timer_hz = clk.freq.tim_apb2_hz;
  g_bringup.pwm_ok = pwm.Init(pc) ? 1u : 0u;

  static board::TimerEncoder encoder;
  g_bringup.encoder_ok = encoder.Init() ? 1u : 0u;

  static board::BxCan can;
  board::BxCanConfig cc;
  cc.pclk1_hz = clk.freq.pclk1_hz;
  cc.loopback = true;
  cc.silent = true;
  board::CanStatus cs = can.Init(cc);
  if (cs == board::CanStatus::kOk) cs = can.SetFilters(nullptr, 0);
  g_bringup.can_status = static_cast<uint32_t>(cs);
  if (cs == board::CanStatus::kOk) {
    board::InstallCan1Rx0Interrupt(&can);  // the looped-back frame arrives through CAN1_RX0
    hal::CanFrame f;
    f.id = 0x123;
    f.dlc = 2;
    f.data[0] = 0xA5;
    f.data[1] = 0x5A;
    can.Send(f);
    hal::CanFrame back;
    for (uint32_t i = 0; i < 1000000u && g_bringup.can_loopback_ok == 0u; ++i) {
      if (can.Receive(&back) && back.id == 0x123 && back.data[0] == 0xA5) g_bringup.can_loopback_ok = 1;
    }
  }

  // A debugger halt freezes the watchdog too, so `print g_bringup` does not reset the chip.
  rm0090::Reg(rm0090::Periph(rm0090::DBGMCU_BASE), rm0090::DBGMCU_APB1_FZ) =
      rm0090::Reg(rm0090::Periph(rm0090::DBGMCU_BASE), rm0090::DBGMCU_APB1_FZ) |
      rm0090::DBGMCU_APB1_FZ_DBG_IWDG_STOP;
  static board::Iwdg watchdog;
  g_bringup.iwdg_status = static_cast<uint32_t>(watchdog.Start(100u));

  static board::SysTickTimer tick;
  tick.Start(clk.freq.hclk_hz, 1000u, OnTick, nullptr);
  for (;;) {
    __asm volatile("wfi");
    watchdog.Kick();
    g_bringup.ticks = g_ticks;
    g_bringup.encoder_raw = encoder.RawCount();
    g_bringup.estop = estop.Read() ? 1u : 0u;
    g_bringup.driver_fault = pwm.DriverFault() ? 1u : 0u;
  }
}
