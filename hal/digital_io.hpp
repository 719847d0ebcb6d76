#pragma once

namespace hal {

// One digital output: motor brake (true = engaged), drive enable.
class DigitalOutput {
 public:
  virtual void Set(bool active) = 0;
  virtual bool Get() const = 0;

 protected:
  ~DigitalOutput() = default;
};

// One digital input: e-stop chain (true = e-stop pressed / chain open).
class DigitalInput {
 public:
  virtual bool Read() const = 0;

 protected:
  ~DigitalInput() = default;
};

}  // namespace hal
