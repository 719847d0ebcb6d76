#pragma once
#include <cstdint>

namespace sim {

// Brushed DC motor behind a gearbox (and optionally a lead screw), driven by a PWM H-bridge
// and read by a quadrature encoder on the motor shaft.  Double precision: this is the world,
// not the firmware.
//
//   L di/dt = V - R i - Ke w                     (armature)
//   J dw/dt = Kt i - b w - Tc sgn(w) - T_load    (rotor + reflected load)
//
// The joint coordinate x (rad, or m for a lead-screw joint) is motor angle / n, with
// n = gear_ratio (rotary) or gear_ratio * 2*pi / lead (linear, motor rad per metre).
struct DcMotorParams {
  // Motor (defaults: a 20 W graphite-brush motor of the Maxon RE 25 class at 24 V)
  double resistance_ohm = 1.0;
  double inductance_h = 0.2e-3;
  double torque_constant = 0.0214;   // Nm/A
  double back_emf_constant = 0.0214; // V s/rad (= Kt in SI)
  double rotor_inertia = 1.08e-6;    // kg m^2
  double viscous_friction = 1.0e-6;  // Nm s/rad at the motor
  double coulomb_friction = 1.0e-3;  // Nm at the motor
  // Transmission
  double gear_ratio = 111.0;
  double lead_m_per_rev = 0.0;       // 0: rotary joint; else lead-screw lead (e.g. 0.020)
  // Load at the joint side
  double load_inertia = 2.0e-3;      // kg m^2 (rotary) or kg (linear)
  double load_viscous = 0.0;         // Nm s/rad or N s/m at the joint
  double load_force = 0.0;           // constant N or Nm at the joint (e.g. gravity m*g)
  // H-bridge
  double bus_voltage = 24.0;
  // Encoder on the motor shaft
  uint32_t encoder_counts_per_rev = 2000;  // after quadrature
  uint8_t encoder_bits = 16;
};

struct DcMotorState {
  double current_a = 0.0;
  double motor_speed = 0.0;  // rad/s at the motor
  double motor_angle = 0.0;  // rad at the motor
  double voltage = 0.0;      // applied, after saturation
};

class DcMotor {
 public:
  explicit DcMotor(const DcMotorParams& p);

  // Motor radians per joint unit.
  double Reduction() const { return n_; }

  // Sets the joint position (e.g. initial pose); the encoder keeps counting from its present
  // raw value's offset so raw counts stay consistent.
  void SetJointPosition(double x);
  double JointPosition() const { return s_.motor_angle / n_; }
  double JointVelocity() const { return s_.motor_speed / n_; }

  // Applies a duty for dt seconds (internally sub-stepped at <= 10 us).  |duty| is clamped to
  // 1: the bridge cannot give more than the bus voltage.  bridge_enabled=false leaves the
  // windings open (current 0); brake=true holds the motor shaft.
  void Step(double duty, bool bridge_enabled, bool brake, double dt);

  // What the encoder counter shows: floor(angle/2pi * cpr) modulo 2^bits, plus the
  // initial counter offset.
  uint32_t EncoderRaw() const;
  void SetEncoderOffset(uint32_t raw_at_zero) { encoder_offset_ = raw_at_zero; }

  // Largest no-load speed at full bus voltage, rad/s at the motor.
  double NoLoadSpeed() const { return p_.bus_voltage / p_.back_emf_constant; }

  const DcMotorState& state() const { return s_; }
  const DcMotorParams& params() const { return p_; }
  void SetLoadForce(double f) { p_.load_force = f; }

 private:
  void SubStep(double voltage, bool bridge_enabled, bool brake, double h);

  DcMotorParams p_;
  double n_;
  double inertia_;  // total at the motor
  DcMotorState s_;
  uint32_t encoder_offset_ = 0;
  // exp(-h R / L) for the last sub-step size: the same h recurs every tick, and the exp is a
  // third of a sub-step's cost.
  double decay_h_ = -1.0;
  double decay_ = 0.0;
};

}  // namespace sim
