#pragma once

namespace fw {

// Position PID for a joint, output in PWM duty (-1..1).
//   u = kp*e + I + kd*D + kff*v_ref,   e = r - y
// D is the derivative of the *measurement* (not of the error), so a setpoint step does not
// kick the output, low-pass filtered at d_cutoff_hz because encoder quantisation makes the raw
// difference noisy.  Anti-windup: the integrator is clamped to +-integral_limit and frozen
// while the output is saturated in the direction the error would push it (conditional
// integration).
struct PidConfig {
  float kp = 0.0F;           // duty / unit
  float ki = 0.0F;           // duty / (unit*s)
  float kd = 0.0F;           // duty / (unit/s)
  float kff = 0.0F;          // duty / (unit/s) velocity feed-forward
  float d_cutoff_hz = 500.0F;
  float output_limit = 1.0F;     // |u| <= output_limit
  float integral_limit = 0.5F;   // |I| <= integral_limit (duty)
};

struct PidState {
  bool initialised = false;
  float integral = 0.0F;        // duty
  float d_filtered = 0.0F;      // unit/s, filtered measurement rate
  float last_measurement = 0.0F;
  float error = 0.0F;           // last error, for logging
  float output = 0.0F;
  bool saturated = false;
};

// One PID step; dt in seconds (> 0).
float PidStep(const PidConfig& c, PidState* s, float reference, float reference_velocity,
              float measurement, float dt);

void PidReset(PidState* s);

}  // namespace fw
