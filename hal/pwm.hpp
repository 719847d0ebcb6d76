#pragma once

namespace hal {

// One H-bridge driven by PWM.  Duty is signed: -1 full reverse, +1 full forward.
class PwmChannel {
 public:
  virtual void SetDuty(float duty) = 0;
  virtual void Enable(bool on) = 0;
  virtual bool Enabled() const = 0;
  // The gate driver's fault output (over-current, under-voltage, over-temperature).
  virtual bool DriverFault() const = 0;

 protected:
  ~PwmChannel() = default;
};

}  // namespace hal
