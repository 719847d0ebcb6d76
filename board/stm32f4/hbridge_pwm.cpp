#include "board/stm32f4/hbridge_pwm.hpp"

#include <cmath>

namespace board {

using namespace rm0090;

uint32_t DtgTicks(uint8_t dtg) {
  if ((dtg & 0x80u) == 0u) return dtg;
  if ((dtg & 0xC0u) == 0x80u) return (64u + (dtg & 0x3Fu)) * 2u;
  if ((dtg & 0xE0u) == 0xC0u) return (32u + (dtg & 0x1Fu)) * 8u;
  return (32u + (dtg & 0x1Fu)) * 16u;
}

bool DeadTimeDtg(uint32_t timer_hz, uint32_t dead_ns, uint8_t* dtg) {
  // ceil(dead_ns * timer_hz / 1e9) in integers.
  const uint64_t ticks = (static_cast<uint64_t>(dead_ns) * timer_hz + 999999999u) / 1000000000u;
  uint32_t v;
  if (ticks <= 127u) {
    v = static_cast<uint32_t>(ticks);
  } else if (ticks <= 254u) {
    v = 0x80u | static_cast<uint32_t>((ticks + 1u) / 2u - 64u);
  } else if (ticks <= 504u) {
    v = 0xC0u | static_cast<uint32_t>((ticks + 7u) / 8u - 32u);
  } else if (ticks <= 1008u) {
    v = 0xE0u | static_cast<uint32_t>((ticks + 15u) / 16u - 32u);
  } else {
    return false;
  }
  *dtg = static_cast<uint8_t>(v);
  return true;
}

bool HBridgePwm::Init(const HBridgePwmConfig& c) {
  if (c.pwm_hz == 0u) return false;
  const uint32_t arr = c.timer_hz / (2u * c.pwm_hz);
  if (arr < 2u || arr > 0xFFFFu) return false;
  uint8_t dtg = 0;
  if (!DeadTimeDtg(c.timer_hz, c.dead_time_ns, &dtg)) return false;
  arr_ = arr;
  enabled_ = false;

  Reg(tim_, TIM_CR1) = 0;  // stopped while configuring
  Reg(tim_, TIM_BDTR) = 0;  // MOE off first
  Reg(tim_, TIM_PSC) = 0;
  Reg(tim_, TIM_ARR) = arr;
  Reg(tim_, TIM_RCR) = 1;
  Reg(tim_, TIM_CCR1) = 0;
  Reg(tim_, TIM_CCR2) = 0;
  Reg(tim_, TIM_CCMR1) = (TIM_OCM_PWM1 << TIM_CCMR1_OC1M_Pos) | TIM_CCMR1_OC1PE |
                         (TIM_OCM_PWM1 << TIM_CCMR1_OC2M_Pos) | TIM_CCMR1_OC2PE;
  Reg(tim_, TIM_CR2) = 0;  // idle (MOE = 0) levels: every output low, every gate off
  Reg(tim_, TIM_CCER) = TIM_CCER_CC1E | TIM_CCER_CC1NE | TIM_CCER_CC2E | TIM_CCER_CC2NE;
  // Break enabled; OSSR/OSSI keep the outputs driven to their inactive/idle levels rather
  // than floating; LOCK level 1 freezes DTG, BKE, BKP and OIS until the next reset.
  Reg(tim_, TIM_BDTR) = dtg | TIM_BDTR_BKE | (c.break_active_high ? TIM_BDTR_BKP : 0u) |
                        TIM_BDTR_OSSR | TIM_BDTR_OSSI | (1u << TIM_BDTR_LOCK_Pos);
  Reg(tim_, TIM_EGR) = TIM_EGR_UG;  // load ARR/CCR preloads now
  Reg(tim_, TIM_SR) = 0;  // clear the flags the UG and any earlier break left
  Reg(tim_, TIM_CR1) = TIM_CR1_CMS_CENTER1 | TIM_CR1_ARPE | TIM_CR1_CEN;
  return true;
}

void HBridgePwm::SetDuty(float duty) {
  if (!std::isfinite(duty)) {
    ++rejected_;
    duty = 0.0F;
  }
  if (duty > 1.0F) duty = 1.0F;
  if (duty < -1.0F) duty = -1.0F;
  const float mag = duty < 0.0F ? -duty : duty;
  uint32_t ccr = static_cast<uint32_t>(mag * static_cast<float>(arr_) + 0.5F);
  if (ccr > arr_) ccr = arr_;
  Reg(tim_, TIM_CCR1) = duty > 0.0F ? ccr : 0u;
  Reg(tim_, TIM_CCR2) = duty < 0.0F ? ccr : 0u;
}

void HBridgePwm::Enable(bool on) {
  volatile uint32_t& bdtr = Reg(tim_, TIM_BDTR);
  if (on) {
    Reg(tim_, TIM_SR) = ~TIM_SR_BIF;  // rc_w0: clears only BIF
    bdtr = bdtr | TIM_BDTR_MOE;
  } else {
    bdtr = bdtr & ~TIM_BDTR_MOE;
    Reg(tim_, TIM_CCR1) = 0;
    Reg(tim_, TIM_CCR2) = 0;
  }
  enabled_ = on;
}

bool HBridgePwm::Enabled() const { return enabled_ && (Reg(tim_, TIM_BDTR) & TIM_BDTR_MOE) != 0u; }

bool HBridgePwm::DriverFault() const {
  if ((Reg(tim_, TIM_SR) & TIM_SR_BIF) != 0u) return true;
  return enabled_ && (Reg(tim_, TIM_BDTR) & TIM_BDTR_MOE) == 0u;
}

}  // namespace board
