// The plant is controllable by the existing joint layer: each ERM joint under fw::JointController
// at 10 kHz, with setpoints arriving every 10 ms (a CSP master), tracks a ramp at the speeds
// the ERM needs and holds the end point, d1 against gravity with the brake released.  The gain
// set here is the one verified against this plant; drives may start from it.
#include <cmath>
#include <cstdio>

#include "CppUTest/TestHarness.h"
#include "firmware/core/fault.hpp"
#include "firmware/joint/joint_controller.hpp"
#include "firmware/joint/joint_loop.hpp"
#include "sim_board/erm/erm_plant.hpp"

using sim::ErmJoint;
using sim::ErmPlant;
using sim::ErmPlantConfig;

namespace {

// Gains for the default ERM plant.  Output speed per unit duty is 24 V / Ke / reduction:
// 9.65 rad/s (theta) and 30.7 mm/s (d1), hence kff.  theta2/theta3 have slow mechanical poles
// (J R / (Kt Ke) = 0.14 s and 0.08 s): kd damps the loop (zeta ~ 0.7 at kp = 60).  d1's pole
// is 5 ms (the 6 kg is tiny through the 34,900 rad/m reduction): P+I alone is well damped,
// and the integrator carries gravity (0.0072 duty).
fw::JointControllerConfig ErmServoConfig(const ErmPlant& p, ErmJoint j) {
  fw::JointControllerConfig c;
  c.encoder.counts_per_motor_rev = 2000;
  c.encoder.gear_ratio = 111.0F;
  c.encoder.max_delta_counts = 150;  // 1060 rad/s at 10 kHz is 34 counts a tick
  c.encoder.offset_counts = -p.StartCounts(j);
  c.pid.output_limit = 1.0F;
  c.loop_hz = 10000.0F;
  c.max_following_error = 0.0F;
  if (j == ErmJoint::kD1) {
    c.encoder.units_per_output_rev = 20.0F;  // mm
    c.pid.kp = 3.0F;     // duty/mm
    c.pid.ki = 30.0F;    // duty/(mm s)
    c.pid.kd = 0.0F;
    c.pid.kff = 1.0F / 30.7F;
    c.pid.d_cutoff_hz = 300.0F;
    c.pid.integral_limit = 0.2F;
    c.min_position = 0.0F;
    c.max_position = 500.0F;
    c.hard_limit_margin = 5.0F;
  } else {
    c.encoder.units_per_output_rev = 6.2831853F;  // rad
    c.pid.kp = 60.0F;    // duty/rad
    c.pid.ki = 600.0F;   // duty/(rad s)
    c.pid.kd = 1.5F;     // duty/(rad/s)
    // The D term acts on the measured rate, so on a ramp it would brake by kd * v and the
    // integrator would wind up to cancel it (overshoot at the stop): kff carries kd too.
    c.pid.kff = 1.0F / 9.65F + c.pid.kd;
    c.pid.d_cutoff_hz = 100.0F;
    c.pid.integral_limit = 0.2F;
    c.min_position = -3.1F;
    c.max_position = 3.1F;
    c.hard_limit_margin = 0.05F;
  }
  return c;
}

struct ServoResult {
  double max_error = 0.0;    // unit, during the ramp and after
  double final_error = 0.0;  // unit, after the hold
  double resolution = 0.0;   // unit per count
  bool saturated = false;
  bool faulted = false;
};

// A ramp of `distance` at `speed` (unit/s), commanded every 10 ms, then a 1 s hold.
ServoResult RunRamp(ErmJoint j, double distance, double speed) {
  ErmPlant plant(ErmPlantConfig{});
  const fw::JointControllerConfig cfg = ErmServoConfig(plant, j);
  fw::FaultLatch faults;
  fw::JointController ctl(&cfg, &faults);
  sim::SimJointHardware& hw = plant.Joint(j);
  fw::JointLoop loop(&ctl, &hw.encoder, &hw.pwm, &hw.brake);
  loop.Tick();  // first read: the encoder reference
  CHECK_TRUE(ctl.Enable());
  const double x0 = plant.JointPosition(j);
  const double ramp_s = std::fabs(distance) / speed;
  const double dt = 1e-4;
  ServoResult r;
  r.resolution = plant.JointCountResolution(j);
  const int ticks = static_cast<int>((ramp_s + 1.0) / dt);
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    if (k % 100 == 0) {  // a new CSP setpoint every 10 ms, to be reached in 10 ms
      const double tn = t + 0.01;
      const double target = x0 + (tn < ramp_s ? std::copysign(speed, distance) * tn : distance);
      CHECK_TRUE(ctl.SetTarget(static_cast<float>(target), 0.01F));
    }
    loop.Tick();
    plant.Step(dt);
    // Against the ideal ramp delayed by the interpolator's one command period.
    const double td = t + dt - 0.01;
    const double ideal = x0 + (td <= 0.0 ? 0.0 : (td < ramp_s ? std::copysign(speed, distance) * td : distance));
    const double e = std::fabs(plant.JointPosition(j) - ideal);
    r.max_error = e > r.max_error ? e : r.max_error;
  }
  r.final_error = std::fabs(plant.JointPosition(j) - (x0 + distance));
  r.saturated = plant.Saturated();
  r.faulted = faults.Any();
  return r;
}

}  // namespace

TEST_GROUP(ErmJointServo){};

// theta2 and theta3 at 0.06 rad/s (30 mm/s of the wrist at 0.5 m, the ERM's v_max), d1 at
// 15 mm/s lifting and lowering (a velocity step: harsher than the planner's trajectories):
// bounded following error, final error within 2 counts, no saturation, no fault.
TEST(ErmJointServo, EachJointTracksARampAndHolds) {
  struct Case {
    ErmJoint j;
    double distance, speed;
  };
  const Case cases[] = {{ErmJoint::kTheta2, 0.05, 0.06}, {ErmJoint::kTheta2, -0.05, 0.06},
                        {ErmJoint::kTheta3, 0.05, 0.06}, {ErmJoint::kTheta3, -0.05, 0.06},
                        {ErmJoint::kD1, 20.0, 15.0},     {ErmJoint::kD1, -20.0, 15.0}};
  for (const Case& c : cases) {
    const ServoResult r = RunRamp(c.j, c.distance, c.speed);
    std::printf("\njoint %d ramp %+.3f at %.3f/s: max following error %.3g (%.1f counts), final %.3g (%.1f counts)%s",
                static_cast<int>(c.j), c.distance, c.speed, r.max_error, r.max_error / r.resolution, r.final_error,
                r.final_error / r.resolution, r.saturated ? " SATURATED" : "");
    CHECK_FALSE(r.faulted);
    CHECK_FALSE(r.saturated);
    CHECK_TRUE(r.final_error <= 2.0 * r.resolution);
    // 1 mrad is 0.5 mm at the wrist; d1's 0.3 mm is mostly the 5 ms lag of the start and stop.
    CHECK_TRUE(r.max_error <= (c.j == ErmJoint::kD1 ? 0.3 : 1e-3));
  }
  std::printf("\n");
}
