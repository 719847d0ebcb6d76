#include "board/stm32f4/gpio.hpp"

namespace board {

using namespace rm0090;

namespace {
void SetField(volatile uint32_t* gpio, uint32_t reg, uint32_t pin, uint32_t width, uint32_t value) {
  const uint32_t shift = pin * width;
  const uint32_t mask = ((1u << width) - 1u) << shift;
  Reg(gpio, reg) = (Reg(gpio, reg) & ~mask) | ((value << shift) & mask);
}
}  // namespace

void GpioConfigureInput(volatile uint32_t* gpio, uint8_t pin, GpioPull pull) {
  SetField(gpio, GPIO_PUPDR, pin, 2, static_cast<uint32_t>(pull));
  SetField(gpio, GPIO_MODER, pin, 2, GPIO_MODER_INPUT);
}

void GpioConfigureOutput(volatile uint32_t* gpio, uint8_t pin, bool open_drain, uint8_t speed) {
  SetField(gpio, GPIO_OTYPER, pin, 1, open_drain ? 1u : 0u);
  SetField(gpio, GPIO_OSPEEDR, pin, 2, speed);
  SetField(gpio, GPIO_PUPDR, pin, 2, GPIO_PUPDR_NONE);
  SetField(gpio, GPIO_MODER, pin, 2, GPIO_MODER_OUTPUT);
}

void GpioConfigureAlternate(volatile uint32_t* gpio, uint8_t pin, uint8_t af, GpioPull pull,
                            bool open_drain, uint8_t speed) {
  // Function first, mode last: the pin never shows another function's signal.
  SetField(gpio, pin < 8u ? GPIO_AFRL : GPIO_AFRH, pin % 8u, 4, af);
  SetField(gpio, GPIO_OTYPER, pin, 1, open_drain ? 1u : 0u);
  SetField(gpio, GPIO_OSPEEDR, pin, 2, speed);
  SetField(gpio, GPIO_PUPDR, pin, 2, static_cast<uint32_t>(pull));
  SetField(gpio, GPIO_MODER, pin, 2, GPIO_MODER_AF);
}

void GpioOutput::Init(bool initial_active) {
  Set(initial_active);
  GpioConfigureOutput(gpio_, pin_, false, 0);
}

void GpioOutput::Set(bool active) {
  const bool high = active == active_high_;
  Reg(gpio_, GPIO_BSRR) = high ? (1u << pin_) : (1u << (pin_ + 16u));
  active_ = active;
}

bool GpioInput::Read() const {
  const bool high = (Reg(gpio_, GPIO_IDR) & (1u << pin_)) != 0u;
  return active_low_ ? !high : high;
}

}  // namespace board
