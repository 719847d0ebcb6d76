#pragma once
#include <cstdint>

namespace hal {

// An incremental encoder read through a wrapping hardware counter (e.g. a 16-bit timer in
// encoder mode).  The firmware unwraps the counts; the HAL never does arithmetic on them.
class Encoder {
 public:
  // Raw counter value, 0 .. 2^CounterBits()-1.
  virtual uint32_t RawCount() const = 0;
  virtual uint8_t CounterBits() const = 0;
  // Hardware-detected fault (signal loss, index error, line-driver alarm).
  virtual bool SignalFault() const = 0;

 protected:
  ~Encoder() = default;
};

}  // namespace hal
