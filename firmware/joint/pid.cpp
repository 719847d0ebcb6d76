#include "firmware/joint/pid.hpp"

namespace fw {

namespace {
float Clamp(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
constexpr float kTwoPi = 6.2831853F;
}  // namespace

void PidReset(PidState* s) { *s = PidState{}; }

float PidStep(const PidConfig& c, PidState* s, float reference, float reference_velocity,
              float measurement, float dt) {
  if (!s->initialised) {
    s->initialised = true;
    s->last_measurement = measurement;
    s->d_filtered = 0.0F;
  }
  const float e = reference - measurement;
  // First-order low-pass of the measured rate, discretised exactly for a constant input over
  // the step: alpha = dt / (dt + 1/(2*pi*fc)).
  const float raw_rate = (measurement - s->last_measurement) / dt;
  const float rc = 1.0F / (kTwoPi * c.d_cutoff_hz);
  const float alpha = dt / (dt + rc);
  s->d_filtered += alpha * (raw_rate - s->d_filtered);
  s->last_measurement = measurement;

  const float unsat_no_i = c.kp * e - c.kd * s->d_filtered + c.kff * reference_velocity;
  // Conditional integration: integrate unless the output is already saturated and the error
  // would drive it further into saturation.
  const float candidate = Clamp(s->integral + c.ki * e * dt, -c.integral_limit, c.integral_limit);
  const float u_try = unsat_no_i + candidate;
  const bool pushing_high = u_try > c.output_limit && e > 0.0F;
  const bool pushing_low = u_try < -c.output_limit && e < 0.0F;
  if (!pushing_high && !pushing_low) s->integral = candidate;

  const float u = unsat_no_i + s->integral;
  s->output = Clamp(u, -c.output_limit, c.output_limit);
  s->saturated = (u != s->output);
  s->error = e;
  return s->output;
}

}  // namespace fw
