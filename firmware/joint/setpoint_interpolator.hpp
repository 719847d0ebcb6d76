#pragma once
#include <cstdint>

namespace fw {

// Setpoints arrive at the command rate (e.g. one per SYNC at 1 kHz) while the joint loop runs
// at 10 kHz.  Each new target is reached by a straight ramp over one command period, starting
// from where the previous ramp ended: the loop sees a continuous position and a piecewise-
// constant velocity (used as feed-forward), at the price of one command period of delay —
// the standard interpolation of CiA 402 cyclic synchronous position mode.
struct SetpointInterpolatorState {
  bool initialised = false;
  float start = 0.0F;      // ramp start (unit)
  float target = 0.0F;     // ramp end (unit)
  float velocity = 0.0F;   // unit/s along the ramp
  float ramp_time = 0.0F;  // s, length of this ramp
  float elapsed = 0.0F;    // s into this ramp
};

// Starts holding `position` (no motion).
void InterpolatorHold(SetpointInterpolatorState* s, float position);

// A new target that should be reached in `period_s` (the command period).
void InterpolatorNewTarget(SetpointInterpolatorState* s, float target, float period_s);

struct InterpolatedSetpoint {
  float position;
  float velocity;
};

// Advances by dt and returns the setpoint for this loop tick.  Past the ramp end it holds the
// target with zero velocity (a missing command is caught by the command watchdog, not here).
InterpolatedSetpoint InterpolatorStep(SetpointInterpolatorState* s, float dt);

}  // namespace fw
