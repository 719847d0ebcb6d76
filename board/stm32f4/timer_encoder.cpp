#include "board/stm32f4/timer_encoder.hpp"

namespace board {

using namespace rm0090;

bool TimerEncoder::Init(const TimerEncoderConfig& c) {
  if ((c.counter_bits != 16u && c.counter_bits != 32u) || c.input_filter > 15u) return false;
  bits_ = c.counter_bits;
  Reg(tim_, TIM_CR1) = 0;
  Reg(tim_, TIM_SMCR) = TIM_SMCR_SMS_ENCODER3;
  const uint32_t f = c.input_filter;
  Reg(tim_, TIM_CCMR1) = (1u << TIM_CCMR1_CC1S_Pos) | (f << TIM_CCMR1_IC1F_Pos) |
                         (1u << TIM_CCMR1_CC2S_Pos) | (f << TIM_CCMR1_IC2F_Pos);
  Reg(tim_, TIM_CCER) = c.reverse ? TIM_CCER_CC1P : 0u;
  Reg(tim_, TIM_PSC) = 0;
  // Full range, so the wrap is at 2^bits as the firmware's unwrapping assumes.
  Reg(tim_, TIM_ARR) = c.counter_bits == 32u ? 0xFFFFFFFFu : 0xFFFFu;
  Reg(tim_, TIM_CNT) = 0;
  Reg(tim_, TIM_EGR) = TIM_EGR_UG;
  Reg(tim_, TIM_CR1) = TIM_CR1_CEN;
  return true;
}

uint32_t TimerEncoder::RawCount() const {
  const uint32_t cnt = Reg(tim_, TIM_CNT);
  return bits_ == 32u ? cnt : (cnt & 0xFFFFu);
}

}  // namespace board
