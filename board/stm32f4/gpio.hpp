#pragma once
#include <cstdint>

#include "board/stm32f4/rm0090.hpp"
#include "hal/digital_io.hpp"

namespace board {

enum class GpioPull : uint8_t { kNone = 0, kUp = 1, kDown = 2 };

inline volatile uint32_t* GpioPort(char port) {
  return rm0090::Periph(rm0090::GPIOA_BASE + rm0090::GPIO_PORT_STRIDE * static_cast<uintptr_t>(port - 'A'));
}

// Pin set-up: MODER, OTYPER, OSPEEDR, PUPDR (and AFRL/AFRH) fields of one pin; the other
// pins' bits are kept.  speed 0 (2 MHz) .. 3 (100 MHz).
void GpioConfigureInput(volatile uint32_t* gpio, uint8_t pin, GpioPull pull);
void GpioConfigureOutput(volatile uint32_t* gpio, uint8_t pin, bool open_drain, uint8_t speed);
void GpioConfigureAlternate(volatile uint32_t* gpio, uint8_t pin, uint8_t af, GpioPull pull,
                            bool open_drain, uint8_t speed);

// A push-pull output: brake (active = brake engaged) or drive enable.  active_high says
// which pin level means "active".  Writes go through BSRR (atomic against interrupts).
class GpioOutput final : public hal::DigitalOutput {
 public:
  GpioOutput(volatile uint32_t* gpio, uint8_t pin, bool active_high)
      : gpio_(gpio), pin_(pin), active_high_(active_high) {}
  // Drives the initial level first, then turns the pin into an output: no glitch.
  void Init(bool initial_active);
  void Set(bool active) override;
  bool Get() const override { return active_; }

 private:
  volatile uint32_t* gpio_;
  uint8_t pin_;
  bool active_high_;
  bool active_ = false;
};

// An input: e-stop chain.  active_low: the pin reads 0 when the signal is active.
class GpioInput final : public hal::DigitalInput {
 public:
  GpioInput(volatile uint32_t* gpio, uint8_t pin, bool active_low, GpioPull pull)
      : gpio_(gpio), pin_(pin), active_low_(active_low), pull_(pull) {}
  void Init() { GpioConfigureInput(gpio_, pin_, pull_); }
  bool Read() const override;

 private:
  volatile uint32_t* gpio_;
  uint8_t pin_;
  bool active_low_;
  GpioPull pull_;
};

}  // namespace board
