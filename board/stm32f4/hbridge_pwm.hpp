#pragma once
#include <cstdint>

#include "board/stm32f4/rm0090.hpp"
#include "hal/pwm.hpp"

namespace board {

// Dead-time generator value (TIMx_BDTR.DTG) for at least dead_ns at the timer's dead-time
// clock (tDTS = 1 / timer_hz, CKD = 00), RM0090 17.4.18:
//   DTG = 0xxxxxxx: DT = DTG[7:0]        x tDTS        (0 .. 127 tDTS)
//   DTG = 10xxxxxx: DT = (64 + DTG[5:0]) x 2 tDTS     (128 .. 254)
//   DTG = 110xxxxx: DT = (32 + DTG[4:0]) x 8 tDTS     (256 .. 504)
//   DTG = 111xxxxx: DT = (32 + DTG[4:0]) x 16 tDTS    (512 .. 1008)
// Rounds up (never less dead time than asked).  False if beyond 1008 tDTS.
bool DeadTimeDtg(uint32_t timer_hz, uint32_t dead_ns, uint8_t* dtg);
// The dead time a DTG value gives, in tDTS periods.
uint32_t DtgTicks(uint8_t dtg);

// H-bridge wiring (two half-bridges, each a complementary pair with hardware dead time):
//   leg A: TIM1_CH1 -> high-side A, TIM1_CH1N -> low-side A
//   leg B: TIM1_CH2 -> high-side B, TIM1_CH2N -> low-side B
//   motor between A and B; TIM1_BKIN <- gate driver fault output.
// Signed duty, sign-magnitude: d > 0 PWMs leg A with CCR1 = d x ARR while leg B's low side
// stays on (CCR2 = 0); d < 0 mirrors it.  So the mean motor voltage is d x Vbus.
// Centre-aligned mode 1 counts 0 -> ARR -> 0, one PWM period = 2 x ARR timer clocks:
// ARR = timer_hz / (2 pwm_hz) = 4200 at 168 MHz / 20 kHz.  RCR = 1 loads new compare values
// once per period (at the underflow), so both halves of a pulse are equal.
struct HBridgePwmConfig {
  uint32_t timer_hz = 168000000u;  // TIM1 on APB2 84 MHz x 2
  uint32_t pwm_hz = 20000u;
  uint32_t dead_time_ns = 500u;
  bool break_active_high = false;  // most gate drivers pull nFAULT low
};

class HBridgePwm final : public hal::PwmChannel {
 public:
  explicit HBridgePwm(volatile uint32_t* tim = rm0090::Periph(rm0090::TIM1_BASE)) : tim_(tim) {}

  // Configures and starts the counter with both legs off (MOE = 0).  False (nothing written)
  // if ARR does not fit 16 bits or the dead time is beyond the DTG range.
  bool Init(const HBridgePwmConfig& config = HBridgePwmConfig{});

  // NaN/inf: counted rejection, duty 0.  Clamped to [-1, 1].
  void SetDuty(float duty) override;
  // On: clears a latched break (BIF) and sets MOE; hardware refuses MOE while BKIN is active.
  // Off: MOE = 0 (every gate low through OSSI/OIS = 0) and both compares to 0.
  void Enable(bool on) override;
  bool Enabled() const override;
  // Break seen (BIF, latched until Enable(true)) or MOE cleared by hardware while enabled.
  bool DriverFault() const override;

  uint32_t Arr() const { return arr_; }
  uint32_t RejectedDuties() const { return rejected_; }

 private:
  volatile uint32_t* tim_;
  uint32_t arr_ = 0;
  bool enabled_ = false;
  uint32_t rejected_ = 0;
};

}  // namespace board
