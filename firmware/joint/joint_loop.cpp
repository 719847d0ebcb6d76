#include "firmware/joint/joint_loop.hpp"

namespace fw {

void JointLoop::Tick() {
  JointInputs in;
  in.encoder_raw = encoder_->RawCount();
  in.encoder_bits = encoder_->CounterBits();
  in.encoder_signal_fault = encoder_->SignalFault();
  in.pwm_driver_fault = pwm_->DriverFault();
  const JointOutputs out = controller_->Step(in);
  // Order matters for safety: zero the duty before disabling, engage the brake last; on the
  // way up release the brake only once the bridge is driven.
  if (out.pwm_enable) {
    pwm_->SetDuty(out.duty);
    if (!pwm_->Enabled()) pwm_->Enable(true);
    brake_->Set(out.brake_engaged);
  } else {
    pwm_->SetDuty(0.0F);
    if (pwm_->Enabled()) pwm_->Enable(false);
    brake_->Set(true);
  }
}

void JointLoop::ForceSafe() {
  pwm_->SetDuty(0.0F);
  pwm_->Enable(false);
  brake_->Set(true);
}

}  // namespace fw
