#include <initializer_list>
#include "CppUTest/TestHarness.h"
#include "board/stm32f4/board_pins.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {
uint32_t Field(uint32_t reg, uint32_t pin, uint32_t width) { return (reg >> (pin * width)) & ((1u << width) - 1u); }
}  // namespace

TEST_GROUP(BoardPins) {
  FakeRegs<GPIO_WORDS> a, b, c, d, e;
};

TEST(BoardPins, AlternateFunctionsOfThePinMap) {
  volatile uint32_t* const ports[5] = {a.base(), b.base(), c.base(), d.base(), e.base()};
  board::ConfigureJointDriveAfPins(ports);
  // TIM1 on AF1, TIM3 on AF2, CAN1 on AF9; every listed pin in AF mode.
  LONGS_EQUAL(1, Field(a.at(GPIO_AFRH), 0, 4));   // PA8
  LONGS_EQUAL(1, Field(a.at(GPIO_AFRH), 1, 4));   // PA9
  LONGS_EQUAL(2, Field(a.at(GPIO_AFRL), 6, 4));   // PA6
  LONGS_EQUAL(2, Field(a.at(GPIO_AFRL), 7, 4));   // PA7
  LONGS_EQUAL(9, Field(b.at(GPIO_AFRH), 0, 4));   // PB8
  LONGS_EQUAL(9, Field(b.at(GPIO_AFRH), 1, 4));   // PB9
  LONGS_EQUAL(1, Field(b.at(GPIO_AFRH), 4, 4));   // PB12
  LONGS_EQUAL(1, Field(b.at(GPIO_AFRH), 5, 4));   // PB13
  LONGS_EQUAL(1, Field(b.at(GPIO_AFRH), 6, 4));   // PB14
  for (uint32_t pin : {6u, 7u, 8u, 9u}) LONGS_EQUAL(GPIO_MODER_AF, Field(a.at(GPIO_MODER), pin, 2));
  for (uint32_t pin : {8u, 9u, 12u, 13u, 14u}) LONGS_EQUAL(GPIO_MODER_AF, Field(b.at(GPIO_MODER), pin, 2));
  LONGS_EQUAL(GPIO_PUPDR_UP, Field(b.at(GPIO_PUPDR), 12, 2));  // BKIN pulled up: nFAULT is open drain
  // SWD (PA13/PA14) untouched; ports C..E untouched.
  LONGS_EQUAL(0, Field(a.at(GPIO_MODER), 13, 2));
  LONGS_EQUAL(0, Field(a.at(GPIO_MODER), 14, 2));
  CHECK_TRUE(c.AllZero() && d.AllZero() && e.AllZero());
}

TEST(BoardPins, NoPinIsAssignedTwice) {
  const size_t n = sizeof(board::kJointDriveAfPins) / sizeof(board::kJointDriveAfPins[0]);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      CHECK_FALSE(board::kJointDriveAfPins[i].port == board::kJointDriveAfPins[j].port &&
                  board::kJointDriveAfPins[i].pin == board::kJointDriveAfPins[j].pin);
    }
    const board::GpioPin gp[] = {board::kBrakePin, board::kEnablePin, board::kEstopPin};
    for (const auto& g : gp)
      CHECK_FALSE(g.port == board::kJointDriveAfPins[i].port && g.pin == board::kJointDriveAfPins[i].pin);
  }
}
