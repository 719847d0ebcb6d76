// Target-only glue between the vector table and the bxCAN driver (kept out of bxcan.cpp so
// the driver compiles and is tested on the host).
#include "board/stm32f4/can1_irq.hpp"

extern "C" void (*g_device_irq_handlers[])();

namespace board {

namespace {
BxCan* g_can1 = nullptr;
void Can1Rx0Handler() {
  if (g_can1 != nullptr) g_can1->OnRx0Interrupt();
}
}  // namespace

void InstallCan1Rx0Interrupt(BxCan* can) {
  g_can1 = can;
  g_device_irq_handlers[rm0090::CAN1_RX0_IRQn] = &Can1Rx0Handler;
  can->EnableRxInterrupt();
  volatile uint32_t* nvic = rm0090::Periph(rm0090::NVIC_BASE);
  rm0090::Reg(nvic, rm0090::NVIC_ISER0 + 4u * (rm0090::CAN1_RX0_IRQn / 32u)) =
      1u << (rm0090::CAN1_RX0_IRQn % 32u);
}

}  // namespace board
