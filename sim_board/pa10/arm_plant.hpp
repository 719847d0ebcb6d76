#pragma once
// Virtual PA10-7C for the host simulation: seven velocity servos (the arm's own controller
// closes the joint loop, paper section 4.1), each a first-order lag on the velocity setpoint
// with speed and position limits; a wrist force/torque sensor model; a simulated surgeon's
// hand (spring-damper pulling the tool towards a moving hand target).
#include <Eigen/Core>
#include <cstdint>

#include "firmware/pa10/kinematics.hpp"

namespace sim {

using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;
using Joints = pa10::JointVec<double>;

struct ArmPlantParams {
  double tau_s = 0.015;  // velocity servo time constant
  double substep_s = 0.0005;
  Joints speed_limit = Joints::Zero();  // rad/s (defaults: pa10::SpeedLimit)
  Joints pos_limit = Joints::Zero();    // rad (defaults: pa10::JointLimit)
};

class ArmPlant {
 public:
  explicit ArmPlant(const ArmPlantParams& p = ArmPlantParams());
  void Reset(const Joints& q0);
  void SetVelocityCommand(const Joints& qdot_cmd) { cmd_ = qdot_cmd; }
  void Step(double dt);
  const Joints& q() const { return q_; }
  const Joints& qdot() const { return qd_; }
  uint32_t limit_hits() const { return limit_hits_; }

 private:
  ArmPlantParams p_;
  Joints q_ = Joints::Zero();
  Joints qd_ = Joints::Zero();
  Joints cmd_ = Joints::Zero();
  uint32_t limit_hits_ = 0;
};

// Wrist F/T sensor: the true wrench in the sensor (flange) frame, plus bias, deterministic
// noise, quantisation and saturation at the range; fault injection (NaN, forced saturation).
struct ForceSensorParams {
  Vec3d force_range = Vec3d(80, 80, 240);  // N (Mini40-like)
  Vec3d torque_range = Vec3d(4, 4, 4);     // N m
  double force_noise = 0.05;               // N (uniform half-width)
  double torque_noise = 0.002;             // N m
  double force_lsb = 1.0 / 50.0;           // N
  double torque_lsb = 1.0 / 2000.0;        // N m
  Vec3d force_bias = Vec3d(0.1, -0.05, 0.15);
};

struct SensedWrench {
  Vec3d force = Vec3d::Zero();
  Vec3d torque = Vec3d::Zero();
};

class ForceSensor {
 public:
  explicit ForceSensor(const ForceSensorParams& p = ForceSensorParams()) : p_(p) {}
  SensedWrench Read(const Vec3d& force_sensor_frame, const Vec3d& torque_sensor_frame);
  void InjectNan(bool on) { nan_ = on; }
  void InjectSaturation(bool on) { saturate_ = on; }

 private:
  double Noise(double half_width);
  ForceSensorParams p_;
  uint64_t rng_ = 0x9E3779B97F4A7C15ULL;
  bool nan_ = false;
  bool saturate_ = false;
};

// The surgeon's hand: a spring-damper between a hand target pose and the tool (flange),
// giving the wrench the hand applies to the tool (base frame, about the flange origin).
struct HandParams {
  double k_lin = 300.0;  // N/m
  double d_lin = 10.0;   // N s/m
  double k_rot = 3.0;    // N m/rad
  double d_rot = 0.1;    // N m s/rad
  double f_max = 60.0;   // N: a hand does not pull harder than this
};

void HandWrench(const HandParams& h, const Vec3d& p_hand, const Mat3d& R_hand, const Vec3d& p_tool,
                const Mat3d& R_tool, const Vec3d& v_tool, const Vec3d& w_tool, Vec3d* force, Vec3d* torque);

}  // namespace sim
