#pragma once
#include <cstdint>

#include "board/stm32f4/rm0090.hpp"
#include "hal/digital_io.hpp"
#include "hal/encoder.hpp"

namespace board {

// Quadrature encoder on a general-purpose timer in encoder mode 3 (SMS = 011: the counter
// steps on every edge of TI1 and TI2, 4 counts per line).  TIM3/TIM4 are 16-bit, TIM2/TIM5
// 32-bit; the counter wraps freely and fw::WrappedDelta unwraps it.
struct TimerEncoderConfig {
  uint8_t counter_bits = 16;  // 16 (TIM3/TIM4) or 32 (TIM2/TIM5)
  // ICxF: 0011 = fCK_INT, N = 8 consecutive samples: at 84 MHz a 95 ns glitch is ignored,
  // far below the 3 us between edges of 2000 counts/rev at 10,000 rpm.
  uint8_t input_filter = 3;
  bool reverse = false;  // CC1P: counts the other way without rewiring A/B
};

class TimerEncoder final : public hal::Encoder {
 public:
  // alarm: optional line-driver alarm input (true = fault); none means SignalFault() false.
  explicit TimerEncoder(volatile uint32_t* tim = rm0090::Periph(rm0090::TIM3_BASE),
                        const hal::DigitalInput* alarm = nullptr)
      : tim_(tim), alarm_(alarm) {}

  // False (nothing written) for a width other than 16/32 or a filter beyond 4 bits.
  bool Init(const TimerEncoderConfig& config = TimerEncoderConfig{});

  uint32_t RawCount() const override;
  uint8_t CounterBits() const override { return bits_; }
  bool SignalFault() const override { return alarm_ != nullptr && alarm_->Read(); }

 private:
  volatile uint32_t* tim_;
  const hal::DigitalInput* alarm_;
  uint8_t bits_ = 16;
};

}  // namespace board
