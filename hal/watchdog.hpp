#pragma once

namespace hal {

// Hardware watchdog (IWDG on STM32F4).  Started by the board; the firmware only kicks it.
class Watchdog {
 public:
  virtual void Kick() = 0;

 protected:
  ~Watchdog() = default;
};

}  // namespace hal
