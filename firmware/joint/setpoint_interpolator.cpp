#include "firmware/joint/setpoint_interpolator.hpp"

namespace fw {

void InterpolatorHold(SetpointInterpolatorState* s, float position) {
  s->initialised = true;
  s->start = s->target = position;
  s->velocity = 0.0F;
  s->ramp_time = 0.0F;
  s->elapsed = 0.0F;
}

void InterpolatorNewTarget(SetpointInterpolatorState* s, float target, float period_s) {
  if (!s->initialised || period_s <= 0.0F) {
    InterpolatorHold(s, target);
    return;
  }
  // Continue from the present interpolated point, so a target that arrives a little early or
  // late never makes the setpoint jump.
  const float here = s->elapsed >= s->ramp_time
                         ? s->target
                         : s->start + s->velocity * s->elapsed;
  s->start = here;
  s->target = target;
  s->ramp_time = period_s;
  s->elapsed = 0.0F;
  s->velocity = (target - here) / period_s;
}

InterpolatedSetpoint InterpolatorStep(SetpointInterpolatorState* s, float dt) {
  const float before = s->elapsed;
  s->elapsed += dt;
  // Half a tick of tolerance: elapsed is a float sum of dt and would otherwise land a hair
  // short of (or past) the ramp end when the period is an exact multiple of dt.
  const float half_tick = 0.5F * dt;
  if (s->elapsed + half_tick >= s->ramp_time) {
    s->elapsed = s->ramp_time;
    // The tick that lands on the ramp end still moves at the ramp velocity; only ticks past
    // it (no new target arrived) hold still.  Keeps the feed-forward steady when targets
    // arrive exactly once per period.
    const bool crossing = before + half_tick < s->ramp_time;
    return {s->target, crossing ? s->velocity : 0.0F};
  }
  return {s->start + s->velocity * s->elapsed, s->velocity};
}

}  // namespace fw
