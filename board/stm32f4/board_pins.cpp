#include "board/stm32f4/board_pins.hpp"

namespace board {

void ConfigureJointDriveAfPins(volatile uint32_t* const ports[5]) {
  for (const AfPin& p : kJointDriveAfPins) {
    GpioConfigureAlternate(ports[p.port - 'A'], p.pin, p.af, p.pull, false, p.speed);
  }
}

void ConfigureJointDriveAfPins() {
  volatile uint32_t* const ports[5] = {GpioPort('A'), GpioPort('B'), GpioPort('C'), GpioPort('D'),
                                       GpioPort('E')};
  ConfigureJointDriveAfPins(ports);
}

}  // namespace board
