#include "firmware/joint/joint_controller.hpp"

#include <cmath>

namespace fw {

namespace {
JointOutputs SafeOutputs() { return JointOutputs{0.0F, false, true}; }
}  // namespace

void JointController::Trip(Fault f) {
  faults_->Raise(f);
  state_.enabled = false;
}

bool JointController::SetTarget(float target, float period_s) {
  if (!std::isfinite(target) || !std::isfinite(period_s) || period_s < 0.0F) {
    ++state_.rejected_setpoints;
    Trip(Fault::kSetpointNotFinite);
    return false;
  }
  if (target < config_->min_position || target > config_->max_position) {
    ++state_.rejected_setpoints;
    Trip(Fault::kSetpointOutOfRange);
    return false;
  }
  if (!state_.enabled) return false;
  InterpolatorNewTarget(&state_.interp, target, period_s);
  return true;
}

bool JointController::Enable() {
  if (faults_->Any() || !state_.encoder.initialised) return false;
  if (!state_.enabled) {
    PidReset(&state_.pid);
    InterpolatorHold(&state_.interp, state_.position);
    state_.following_over_ticks = 0;
    state_.enabled = true;
  }
  return true;
}

void JointController::Disable() { state_.enabled = false; }

void JointController::ResetFaults() {
  faults_->Reset();
  state_.enabled = false;
  PidReset(&state_.pid);
}

JointOutputs JointController::Step(const JointInputs& in) {
  const JointControllerConfig& c = *config_;
  const float dt = 1.0F / c.loop_hz;

  if (in.encoder_signal_fault) Trip(Fault::kEncoderSignal);
  if (in.pwm_driver_fault) Trip(Fault::kPwmDriverFault);

  if (UpdateEncoderPosition(c.encoder, &state_.encoder, in.encoder_raw, in.encoder_bits) ==
      EncoderUpdate::kJump) {
    ++state_.encoder_jumps;
    Trip(Fault::kEncoderJump);
  }
  state_.position = EncoderPositionUnits(c.encoder, state_.encoder);

  if (state_.position < c.min_position - c.hard_limit_margin ||
      state_.position > c.max_position + c.hard_limit_margin) {
    Trip(Fault::kJointLimitExceeded);
  }

  if (!state_.enabled || faults_->Any()) {
    state_.enabled = false;
    state_.duty = 0.0F;
    return SafeOutputs();
  }

  const InterpolatedSetpoint sp = InterpolatorStep(&state_.interp, dt);
  state_.setpoint = sp.position;
  state_.setpoint_velocity = sp.velocity;
  if (c.max_following_error > 0.0F &&
      std::fabs(sp.position - state_.position) > c.max_following_error) {
    if (++state_.following_over_ticks > c.following_error_ticks) {
      Trip(Fault::kFollowingError);
      state_.duty = 0.0F;
      return SafeOutputs();
    }
  } else {
    state_.following_over_ticks = 0;
  }

  state_.duty = PidStep(c.pid, &state_.pid, sp.position, sp.velocity, state_.position, dt);
  return JointOutputs{state_.duty, true, false};
}

}  // namespace fw
