#pragma once
#include "board/stm32f4/bxcan.hpp"

namespace board {

// Target only: routes the CAN1_RX0 interrupt (IRQ 20) to can->OnRx0Interrupt() through
// board/common/startup.cpp's g_device_irq_handlers table, enables FMPIE0 and the NVIC line.
void InstallCan1Rx0Interrupt(BxCan* can);

}  // namespace board
