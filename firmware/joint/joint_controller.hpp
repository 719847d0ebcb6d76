#pragma once
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/joint/encoder_position.hpp"
#include "firmware/joint/pid.hpp"
#include "firmware/joint/setpoint_interpolator.hpp"

namespace fw {

// One joint's servo: encoder -> position, interpolated setpoint -> PID -> PWM duty, with the
// protective checks every joint needs.  Pure: the caller passes the hardware readings in and
// applies the outputs (see JointLoop for the binding to hal/).
struct JointControllerConfig {
  EncoderPositionConfig encoder;
  PidConfig pid;
  float min_position = -3.0F;      // unit, soft limits: setpoints outside are rejected
  float max_position = 3.0F;       // unit
  float hard_limit_margin = 0.05F; // unit beyond the soft limits at which a *measured* position faults
  float max_following_error = 0.2F;  // unit; 0 disables the check
  // Consecutive ticks the error may stay beyond max_following_error before it faults
  // (CiA 402 0x6066 following error time out); 0 = the first tick beyond it.
  uint32_t following_error_ticks = 0;
  float loop_hz = 10000.0F;
};

struct JointControllerState {
  EncoderPositionState encoder;
  PidState pid;
  SetpointInterpolatorState interp;
  bool enabled = false;
  float position = 0.0F;         // unit, measured
  float setpoint = 0.0F;         // unit, interpolated, this tick
  float setpoint_velocity = 0.0F;
  float duty = 0.0F;
  uint32_t rejected_setpoints = 0;  // count of refused targets (NaN, inf, out of range)
  uint32_t encoder_jumps = 0;
  uint32_t following_over_ticks = 0;  // consecutive ticks beyond the following-error window
};

struct JointInputs {
  uint32_t encoder_raw = 0;
  uint8_t encoder_bits = 16;
  bool encoder_signal_fault = false;
  bool pwm_driver_fault = false;
};

struct JointOutputs {
  float duty = 0.0F;
  bool pwm_enable = false;
  bool brake_engaged = true;
};

class JointController {
 public:
  JointController(const JointControllerConfig* config, FaultLatch* faults)
      : config_(config), faults_(faults) {}

  // Validates and accepts a new target for the next command period.  A NaN/infinite target
  // or one outside [min_position, max_position] is refused: counted, a fault latched (which
  // puts the PWM to zero), and the previous motion is not continued.  Returns acceptance.
  bool SetTarget(float target, float period_s);

  // Enable: start servoing from the present measured position (no jump); refused while a
  // fault is latched.  Disable: PWM off, brake on.
  bool Enable();
  void Disable();

  // Clears the latched faults and leaves the joint disabled, holding nothing: the caller must
  // Enable() again.  An explicit act, never automatic.
  void ResetFaults();

  // One loop tick at config.loop_hz.
  JointOutputs Step(const JointInputs& in);

  const JointControllerState& state() const { return state_; }
  const JointControllerConfig& config() const { return *config_; }

 private:
  void Trip(Fault f);

  const JointControllerConfig* config_;
  FaultLatch* faults_;
  JointControllerState state_;
};

}  // namespace fw
