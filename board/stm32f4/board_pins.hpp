#pragma once
#include <cstddef>
#include <cstdint>

#include "board/stm32f4/gpio.hpp"

namespace board {

// The joint-drive pin map (STM32F405RG/VG, LQFP64 or LQFP100; AF numbers from the data
// sheet DS8626 alternate-function table).  README.md in this folder has the same table.
struct AfPin {
  char port;
  uint8_t pin;
  uint8_t af;
  GpioPull pull;
  uint8_t speed;
  const char* signal;
};

constexpr AfPin kJointDriveAfPins[] = {
    {'A', 8, 1, GpioPull::kNone, 2, "TIM1_CH1 high-side A"},
    {'B', 13, 1, GpioPull::kNone, 2, "TIM1_CH1N low-side A"},
    {'A', 9, 1, GpioPull::kNone, 2, "TIM1_CH2 high-side B"},
    {'B', 14, 1, GpioPull::kNone, 2, "TIM1_CH2N low-side B"},
    {'B', 12, 1, GpioPull::kUp, 0, "TIM1_BKIN <- gate driver nFAULT (open drain)"},
    {'A', 6, 2, GpioPull::kUp, 0, "TIM3_CH1 encoder A"},
    {'A', 7, 2, GpioPull::kUp, 0, "TIM3_CH2 encoder B"},
    {'B', 8, 9, GpioPull::kUp, 1, "CAN1_RX"},
    {'B', 9, 9, GpioPull::kNone, 1, "CAN1_TX"},
};

struct GpioPin {
  char port;
  uint8_t pin;
};
constexpr GpioPin kBrakePin{'C', 0};   // output: high releases the brake (coil energised)
constexpr GpioPin kEnablePin{'C', 1};  // output: high enables the gate driver
constexpr GpioPin kEstopPin{'C', 2};   // input, pull-up: low = NC e-stop chain closed (normal)

// ports[0..4] = GPIOA..GPIOE (a test passes fakes).  Sets the alternate functions of
// kJointDriveAfPins; the brake/enable/e-stop pins are set up by their GpioOutput/GpioInput.
void ConfigureJointDriveAfPins(volatile uint32_t* const ports[5]);
// The real GPIOA..GPIOE.
void ConfigureJointDriveAfPins();

}  // namespace board
