#include "CppUTest/TestHarness.h"
#include "board/stm32f4/gpio.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

TEST_GROUP(Gpio) {
  FakeRegs<GPIO_WORDS> port;
};

TEST(Gpio, EnableOutputActiveHigh) {
  port.at(GPIO_MODER) = 0xFFFFFFF3u;  // other pins' modes must survive
  board::GpioOutput enable(port.base(), 1, true);
  enable.Init(false);
  UNSIGNED_LONGS_EQUAL(1u << (1 + 16), port.at(GPIO_BSRR));  // driven low before it is an output
  UNSIGNED_LONGS_EQUAL(0xFFFFFFF7u, port.at(GPIO_MODER));    // MODER1 = 01
  CHECK_FALSE(enable.Get());
  enable.Set(true);
  UNSIGNED_LONGS_EQUAL(1u << 1, port.at(GPIO_BSRR));
  CHECK_TRUE(enable.Get());
}

TEST(Gpio, BrakeOutputEngagedIsLow) {
  board::GpioOutput brake(port.base(), 0, false);
  brake.Init(true);  // engaged at start
  UNSIGNED_LONGS_EQUAL(1u << 16, port.at(GPIO_BSRR));
  UNSIGNED_LONGS_EQUAL(0x1u, port.at(GPIO_MODER));
  brake.Set(false);  // release: energise the coil
  UNSIGNED_LONGS_EQUAL(1u << 0, port.at(GPIO_BSRR));
  CHECK_FALSE(brake.Get());
}

TEST(Gpio, EstopInputWithPullUp) {
  port.at(GPIO_MODER) = 0xFFFFFFFFu;
  board::GpioInput estop(port.base(), 2, false, board::GpioPull::kUp);
  estop.Init();
  UNSIGNED_LONGS_EQUAL(0xFFFFFFCFu, port.at(GPIO_MODER));  // MODER2 = 00 input
  UNSIGNED_LONGS_EQUAL(0x1u << 4, port.at(GPIO_PUPDR));   // PUPDR2 = 01 pull-up
  port.at(GPIO_IDR) = 0;  // NC chain closed to ground: normal
  CHECK_FALSE(estop.Read());
  port.at(GPIO_IDR) = 1u << 2;  // chain open (pressed or cut): the pull-up wins
  CHECK_TRUE(estop.Read());
}

TEST(Gpio, ActiveLowInputOption) {
  board::GpioInput button(port.base(), 15, true, board::GpioPull::kUp);
  button.Init();
  UNSIGNED_LONGS_EQUAL(0x1u << 30, port.at(GPIO_PUPDR));
  port.at(GPIO_IDR) = 0;
  CHECK_TRUE(button.Read());
  port.at(GPIO_IDR) = 1u << 15;
  CHECK_FALSE(button.Read());
}

TEST(Gpio, AlternateFunctionFields) {
  board::GpioConfigureAlternate(port.base(), 9, 9, board::GpioPull::kNone, false, 3);  // PB9 CAN1_TX
  UNSIGNED_LONGS_EQUAL(0x9u << 4, port.at(GPIO_AFRH));
  UNSIGNED_LONGS_EQUAL(0x2u << 18, port.at(GPIO_MODER));
  UNSIGNED_LONGS_EQUAL(0x3u << 18, port.at(GPIO_OSPEEDR));
  board::GpioConfigureAlternate(port.base(), 6, 2, board::GpioPull::kUp, false, 1);  // PA6 TIM3_CH1
  UNSIGNED_LONGS_EQUAL(0x2u << 24, port.at(GPIO_AFRL));
  UNSIGNED_LONGS_EQUAL(0x1u << 12, port.at(GPIO_PUPDR));
  board::GpioConfigureAlternate(port.base(), 7, 1, board::GpioPull::kNone, true, 0);
  UNSIGNED_LONGS_EQUAL(1u << 7, port.at(GPIO_OTYPER));
}
