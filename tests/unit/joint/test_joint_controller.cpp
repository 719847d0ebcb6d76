#include <cmath>
#include <limits>

#include "CppUTest/TestHarness.h"
#include "firmware/joint/joint_controller.hpp"
#include "firmware/joint/joint_loop.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"
#include "sim_board/joint_demo/joint_step_demo.hpp"

// Bad input never moves the joint: each case below is rejected with a counted, latched fault
// and the PWM output at zero (bridge disabled, brake engaged).
TEST_GROUP(JointControllerSafety) {
  fw::JointControllerConfig cfg = sim::DefaultRotaryJointConfig();
  fw::FaultLatch faults;
  fw::JointController ctl{&cfg, &faults};
  sim::SimJointHardware hw{sim::DefaultRotaryJointMotor()};
  fw::JointLoop loop{&ctl, &hw.encoder, &hw.pwm, &hw.brake};

  void setup() override {
    loop.Tick();
    CHECK_TRUE(ctl.Enable());
    CHECK_TRUE(ctl.SetTarget(0.5F, 1e-3F));
    for (int i = 0; i < 20; ++i) Step();
    CHECK_TRUE(hw.pwm.Enabled());
    CHECK_TRUE(std::fabs(hw.pwm.duty()) > 0.0F);
  }
  void Step() {
    loop.Tick();
    hw.StepPlant(1e-4);
  }
  void CheckSafe() {
    Step();
    CHECK_FALSE(hw.pwm.Enabled());
    DOUBLES_EQUAL(0.0, hw.pwm.duty(), 0.0);
    CHECK_TRUE(hw.brake.Get());
  }
};

TEST(JointControllerSafety, NanSetpointRejected) {
  CHECK_FALSE(ctl.SetTarget(std::numeric_limits<float>::quiet_NaN(), 1e-3F));
  LONGS_EQUAL(1, ctl.state().rejected_setpoints);
  CHECK_TRUE(faults.Active(fw::Fault::kSetpointNotFinite));
  CheckSafe();
}

TEST(JointControllerSafety, InfiniteSetpointRejected) {
  CHECK_FALSE(ctl.SetTarget(std::numeric_limits<float>::infinity(), 1e-3F));
  CHECK_TRUE(faults.Active(fw::Fault::kSetpointNotFinite));
  CheckSafe();
}

TEST(JointControllerSafety, SetpointBeyondLimitRejected) {
  CHECK_FALSE(ctl.SetTarget(cfg.max_position + 0.01F, 1e-3F));
  LONGS_EQUAL(1, faults.Count(fw::Fault::kSetpointOutOfRange));
  CheckSafe();
}

TEST(JointControllerSafety, EncoderJumpRejected) {
  hw.encoder.InjectCountGlitch(static_cast<int32_t>(cfg.encoder.max_delta_counts) + 1);
  CheckSafe();
  CHECK_TRUE(faults.Active(fw::Fault::kEncoderJump));
  LONGS_EQUAL(1, ctl.state().encoder_jumps);
}

TEST(JointControllerSafety, EncoderSignalAndDriverFaultInputs) {
  hw.encoder.InjectSignalFault(true);
  CheckSafe();
  CHECK_TRUE(faults.Active(fw::Fault::kEncoderSignal));
  hw.encoder.InjectSignalFault(false);
  hw.pwm.InjectDriverFault(true);
  CheckSafe();
  CHECK_TRUE(faults.Active(fw::Fault::kPwmDriverFault));
}

TEST(JointControllerSafety, FaultLatchesUntilExplicitReset) {
  ctl.SetTarget(std::numeric_limits<float>::quiet_NaN(), 1e-3F);
  for (int i = 0; i < 100; ++i) CheckSafe();
  // Valid targets are not accepted and enabling is refused while latched.
  CHECK_FALSE(ctl.SetTarget(0.1F, 1e-3F));
  CHECK_FALSE(ctl.Enable());
  ctl.ResetFaults();
  CHECK_FALSE(faults.Any());
  CHECK_TRUE(ctl.Enable());
  CHECK_TRUE(ctl.SetTarget(0.1F, 1e-3F));
  Step();
  CHECK_TRUE(hw.pwm.Enabled());
}

TEST(JointControllerSafety, FollowingErrorTrips) {
  cfg.max_following_error = 0.01F;
  hw.brake.Set(true);  // a seized joint: the plant cannot follow
  ctl.SetTarget(1.0F, 1e-3F);
  for (int i = 0; i < 200; ++i) {
    loop.Tick();
    hw.motor.Step(hw.pwm.duty(), hw.pwm.Enabled(), true, 1e-4);
    hw.encoder.Latch();
  }
  CHECK_TRUE(faults.Active(fw::Fault::kFollowingError));
  CHECK_FALSE(hw.pwm.Enabled());
}

// CiA 402 0x6066: beyond the window for following_error_ticks ticks is tolerated, one more
// trips; coming back inside the window restarts the count.
TEST(JointControllerSafety, FollowingErrorTimeOutCountsConsecutiveTicks) {
  cfg.max_following_error = 0.01F;
  cfg.following_error_ticks = 50;
  ctl.SetTarget(1.0F, 1e-3F);
  int beyond = 0;
  int ticks = 0;
  while (!faults.Any() && ticks < 2000) {
    loop.Tick();
    hw.motor.Step(hw.pwm.duty(), hw.pwm.Enabled(), true, 1e-4);  // seized: cannot follow
    hw.encoder.Latch();
    ++ticks;
    if (std::fabs(ctl.state().setpoint - ctl.state().position) > cfg.max_following_error || faults.Any()) ++beyond;
  }
  CHECK_TRUE(faults.Active(fw::Fault::kFollowingError));
  LONGS_EQUAL(51, beyond);  // 50 tolerated, the 51st trips
  CHECK_FALSE(hw.pwm.Enabled());
}

TEST(JointControllerSafety, EnableStartsFromMeasuredPositionWithoutJump) {
  ctl.Disable();
  for (int i = 0; i < 10; ++i) Step();
  CHECK_TRUE(ctl.Enable());
  Step();
  DOUBLES_EQUAL(ctl.state().position, ctl.state().setpoint, 1e-3);
}
