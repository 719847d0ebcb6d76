#include "sim_board/joint_demo/joint_step_demo.hpp"

namespace sim {

DcMotorParams DefaultRotaryJointMotor() {
  DcMotorParams p;  // the defaults: RE 25 class motor, 111:1, 24 V, 2000 cpr
  p.load_inertia = 0.05;   // kg m^2 at the joint: a 0.5 m aluminium link with the wrist
  p.load_viscous = 0.5;    // Nm s/rad at the joint (gearbox and bearings)
  return p;
}

fw::JointControllerConfig DefaultRotaryJointConfig() {
  fw::JointControllerConfig c;
  c.encoder.counts_per_motor_rev = 2000;
  c.encoder.gear_ratio = 111.0F;
  c.encoder.units_per_output_rev = 6.2831853F;
  // 1120 rad/s no-load motor speed at 10 kHz is 36 counts per tick; 4x margin.
  c.encoder.max_delta_counts = 150;
  // Output speed per unit duty ~ 24 V / Ke / 111 = 10.1 rad/s; the position loop crosses
  // over near 60 rad/s, well below the motor's mechanical pole (~300 rad/s with this load).
  c.pid.kp = 8.0F;
  c.pid.ki = 40.0F;
  c.pid.kd = 0.06F;
  c.pid.kff = 0.099F;  // 1 / (10.1 rad/s per duty)
  c.pid.d_cutoff_hz = 300.0F;
  c.pid.output_limit = 1.0F;
  c.pid.integral_limit = 0.3F;
  c.min_position = -3.0F;
  c.max_position = 3.0F;
  c.max_following_error = 0.0F;  // a raw step is a deliberate huge following error
  c.loop_hz = 10000.0F;
  return c;
}

namespace {
void Noop(void*) {}
}  // namespace

JointStepExperiment::JointStepExperiment(const hal::CycleCounter* cycles, float step_units)
    : config_(DefaultRotaryJointConfig()),
      controller_(&config_, &faults_),
      hw_(DefaultRotaryJointMotor()),
      loop_(&controller_, &hw_.encoder, &hw_.pwm, &hw_.brake),
      scheduler_(cycles, &faults_, kLoopHz),
      step_(step_units) {
  // Budget: 400 instructions would be the target figure; on the host the counter is wall
  // time, so the experiment only records and never stops on overrun.
  scheduler_.AddTask({"joint_pid_tick", 1, 0, 0xFFFFFFFFu, fw::JointLoop::TaskEntry, &loop_});
  (void)Noop;
  loop_.Tick();  // first read initialises the encoder reference
  controller_.Enable();
  controller_.SetTarget(step_, 0.0F);  // period 0: a true step, no ramp
}

void JointStepExperiment::Run(uint32_t ticks) {
  const double dt = 1.0 / kLoopHz;
  for (uint32_t i = 0; i < ticks; ++i) {
    scheduler_.Tick();
    hw_.StepPlant(dt);
    const float y = controller_.state().position;
    if (y > peak_) peak_ = y;
    if (ticks_ % kTraceDecimation == 0 && trace_size_ < kTraceCapacity) trace_[trace_size_++] = y;
    ++ticks_;
  }
}

}  // namespace sim
