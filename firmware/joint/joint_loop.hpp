#pragma once
#include "firmware/joint/joint_controller.hpp"
#include "hal/digital_io.hpp"
#include "hal/encoder.hpp"
#include "hal/pwm.hpp"

namespace fw {

// Binds a JointController to the hardware: reads the encoder and fault inputs, steps the
// controller, writes PWM, enable and brake.  Its Tick() is the joint PID task of a node's
// scheduler (10 kHz by default).
class JointLoop {
 public:
  JointLoop(JointController* controller, hal::Encoder* encoder, hal::PwmChannel* pwm,
            hal::DigitalOutput* brake)
      : controller_(controller), encoder_(encoder), pwm_(pwm), brake_(brake) {}

  void Tick();
  // Scheduler entry point: context is a JointLoop*.
  static void TaskEntry(void* context) { static_cast<JointLoop*>(context)->Tick(); }
  // Safe state without running the controller (used by the scheduler's stop hook).
  void ForceSafe();

  JointController& controller() { return *controller_; }

 private:
  JointController* controller_;
  hal::Encoder* encoder_;
  hal::PwmChannel* pwm_;
  hal::DigitalOutput* brake_;
};

}  // namespace fw
