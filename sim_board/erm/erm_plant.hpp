#pragma once
// The ERM robot and the patient, simulated: three motor-driven joints (d1 lead screw, theta2,
// theta3), the passive wrist that follows the optic through the trocar, and a fulcrum that
// breathes and can be bumped.  Double precision, plain C++ (no OS headers, no heap): this is
// the world the firmware controls, not firmware.
//
// Conventions are those of firmware/erm (see sim_board/erm/erm_geometry.hpp): mm, rad, s.
//
// What the controller may see: the three SimJointHardware (motor encoder, PWM, brake) and the
// two wrist encoders' raw counts.  Everything "True..." is ground truth for metrics and tests.
#include <cstddef>
#include <cstdint>

#include "sim_board/erm/erm_geometry.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"
#include "sim_board/plant/dc_motor.hpp"

namespace sim {

enum class ErmJoint : uint8_t { kD1 = 0, kTheta2 = 1, kTheta3 = 2 };
constexpr size_t kErmJointCount = 3;
enum class ErmWristJoint : uint8_t { kTheta4 = 0, kTheta5 = 1 };

// Breathing moves the fulcrum by amplitude * sin(2 pi t / period + phase) along direction.
struct ErmBreathing {
  double amplitude_mm = 0.0;          // peak (a "+-5 mm" breath is 5)
  double period_s = 4.0;              // 0.25 Hz
  ErmVec3 direction{0.0, 0.0, 1.0};   // normalised by the plant; mostly vertical in practice
  double phase_rad = 0.0;
};

// A surgeon's bump: the fulcrum is displaced by displacement_mm from time_s on (a step, or a
// linear ramp over rise_time_s).  Bumps add up and stay.
struct ErmBump {
  double time_s = 0.0;
  ErmVec3 displacement_mm;
  double rise_time_s = 0.0;
};
constexpr size_t kErmMaxBumps = 8;

// The motor on every ERM joint: 24 V bus, a 20 W graphite-brush motor of the Maxon RE 25
// class with the speed constant picked so that full duty gives the robot description's
// motor speed limit (1060 rad/s, erm_robot.hpp) under each joint's own friction and load.
DcMotorParams ErmDefaultMotor();

struct ErmPlantConfig {
  // Geometry, as firmware/erm/erm_robot.hpp.
  double l2_mm = 484.0;
  double l3_mm = 484.0;
  double optic_length_mm = 400.0;        // wrist centre to optic tip
  double gear_ratio = 111.0;             // k, every motor
  double lead_mm_per_rev = 20.0;         // p, d1 lead screw
  double motor_speed_limit_rad_s = 1060.0;  // the stated limit speed fractions refer to

  // Motor, bridge and motor encoder (the plant sets gear, lead and load per joint).
  DcMotorParams motor = ErmDefaultMotor();

  // d1: vertical lead screw carrying the whole arm, wrist and optic.
  double d1_moving_mass_kg = 6.0;
  double d1_coulomb_n = 5.0;             // nut and guides, joint side
  double d1_viscous_n_s_per_m = 20.0;
  double gravity_m_s2 = 9.81;
  // theta2, theta3: horizontal links (no gravity torque on vertical axes).
  double link2_mass_kg = 1.2;            // uniform rod, shoulder to elbow
  double link3_mass_kg = 0.8;            // uniform rod, elbow to wrist
  double payload_mass_kg = 0.6;          // wrist, optic and camera head, at W
  double arm_coulomb_nm = 0.2;           // per joint, joint side (bearings)
  double arm_viscous_nm_s_per_rad = 0.02;

  // Patient and initial pose: the arm starts with the optic through the fulcrum at
  // (alpha0, beta0, rho0), joints from the PRR inverse kinematics with this elbow sign.
  ErmVec3 fulcrum_mm{600.0, 0.0, 150.0};  // true fulcrum at t = 0 without breathing
  double alpha0_rad = 0.0;
  double beta0_rad = -48.1 * kErmPi / 180.0;
  double rho0_mm = 200.0;
  double elbow_sign = 1.0;
  ErmBreathing breathing;
  ErmBump bumps[kErmMaxBumps];
  size_t bump_count = 0;

  // Wrist encoders: single-turn absolute, raw in [0, cpr).
  uint32_t wrist_counts_per_rev = 16384;  // 14 bit: 0.022 deg per count
  // Motor encoders read 0 at the initial pose (an incremental counter after power-up);
  // StartCounts() gives the count of that pose from the joint zero (the homing result).
  bool zero_motor_encoders_at_start = true;

  // Joint ranges of the robot description (eq. 18 and the d1 stroke): leaving them is
  // reported (JointRangeLeft), not prevented; the arm has no modelled end stops.
  double d1_min_mm = 0.0;
  double d1_max_mm = 500.0;
  double theta2_abs_max_rad = 90.0 * kErmPi / 180.0;
  double theta3_abs_min_rad = 5.0 * kErmPi / 180.0;
  double theta3_abs_max_rad = 170.0 * kErmPi / 180.0;

  // Saturation: |duty| >= 1 with the bridge on for longer than saturation_time_s, or
  // |motor speed| >= saturation_speed_fraction * the limit.
  double saturation_time_s = 0.005;
  double saturation_speed_fraction = 0.98;
};

// Joint-side inertia of theta2 (about the shoulder, theta3 held) and theta3 (about the elbow),
// kg m^2, for the given theta3.  The plant evaluates them once at the initial pose (see .cpp).
struct ErmArmInertia {
  double theta2_kg_m2 = 0.0;
  double theta3_kg_m2 = 0.0;
};
ErmArmInertia ErmArmInertiaAt(const ErmPlantConfig& c, double theta3_rad);

// The DcMotorParams the plant gives a joint (gear, lead, reflected load, friction, gravity).
DcMotorParams ErmJointMotorParams(const ErmPlantConfig& c, ErmJoint j, double theta3_rad);

enum class ErmPlantStatus : uint8_t {
  kOk = 0,
  kBadConfig = 1,     // non-finite or non-positive lengths, counts, period...
  kOutOfReach = 2,    // the initial wrist centre cannot be reached by the arm
};

class ErmPlant {
 public:
  explicit ErmPlant(const ErmPlantConfig& config);
  ErmPlant(const ErmPlant&) = delete;
  ErmPlant& operator=(const ErmPlant&) = delete;

  // kOk, or why the configuration was rejected.  A rejected plant still steps: kBadConfig
  // simulates the default configuration instead, kOutOfReach starts the arm at the zero pose.
  ErmPlantStatus status() const { return status_; }

  // Advances the motors (each reading its SimPwm duty/enable and brake output) and the patient
  // by dt, then the passive wrist, encoders and metrics.
  void Step(double dt_s);

  // The hardware a drive node binds to: motor encoder, PWM, brake (brakes start engaged).
  SimJointHardware& Joint(ErmJoint j) { return *joints_[static_cast<size_t>(j)]; }
  const SimJointHardware& Joint(ErmJoint j) const { return *joints_[static_cast<size_t>(j)]; }
  // Motor-encoder count of the initial pose from the joint zero (floor): a drive whose raw
  // counter reads 0 at start uses offset_counts = -StartCounts(j) to read absolute positions.
  int32_t StartCounts(ErmJoint j) const { return start_counts_[static_cast<size_t>(j)]; }
  // Joint units per motor-encoder count: mm for d1, rad for theta2/theta3.
  double JointCountResolution(ErmJoint j) const;

  // Wrist encoders, latched at the end of each Step (what a wrist node publishes).
  uint32_t WristEncoderRaw(ErmWristJoint j) const { return wrist_raw_[static_cast<size_t>(j)]; }
  uint32_t WristCountsPerRev() const { return config_.wrist_counts_per_rev; }
  // The same count decoded to rad in (-pi, pi] (ErmWristAngleFromRaw): what a wrist node
  // taking angles (canopen::WristEncoderNode::SetAngles) is given.
  double WristEncoderAngle(ErmWristJoint j) const {
    return ErmWristAngleFromRaw(WristEncoderRaw(j), config_.wrist_counts_per_rev);
  }

  // Ground truth.
  double time_s() const { return time_s_; }
  double JointPosition(ErmJoint j) const;  // d1 mm, theta rad
  double JointVelocity(ErmJoint j) const;  // mm/s, rad/s
  ErmArmPose TrueArm() const;
  double TrueTheta4() const { return wrist_.theta4_rad; }  // continuous (not wrapped)
  double TrueTheta5() const { return wrist_.theta5_rad; }
  ErmSpherical TrueSpherical() const;  // alpha = theta2+theta3+theta4, beta = -theta5, rho = |W - F|
  ErmVec3 Fulcrum() const { return fulcrum_; }
  ErmVec3 WristCentre() const { return wrist_centre_; }
  ErmVec3 OpticDirection() const { return n_; }           // fulcrum -> W
  ErmVec3 ViewDirection() const { return n_ * -1.0; }     // where the camera looks
  ErmVec3 Tip() const { return wrist_centre_ - n_ * config_.optic_length_mm; }
  double InsertionDepthMm() const { return config_.optic_length_mm - wrist_.rho_mm; }
  // The fulcrum the patient puts at time t (breathing + bumps), independent of the arm.
  ErmVec3 FulcrumAt(double t_s) const;
  // ... without breathing (bumps only): the fulcrum a breath oscillates about.
  ErmVec3 MeanFulcrumAt(double t_s) const;

  // Metrics since construction or ResetMetrics().
  double SpeedFraction(ErmJoint j) const;       // |motor speed| / limit, now
  double PeakSpeedFraction(ErmJoint j) const { return peak_fraction_[static_cast<size_t>(j)]; }
  double PeakSpeedFraction() const;             // over all joints
  bool Saturated() const { return saturated_; }
  bool OpticLeftTrocar() const { return optic_left_trocar_; }  // rho_true > optic length, ever
  bool JointRangeLeft() const { return joint_range_left_; }    // any joint outside its range, ever
  void ResetMetrics();

  const ErmPlantConfig& config() const { return config_; }

 private:
  void UpdatePassive();
  void UpdateMetrics(double dt_s);
  bool OutsideJointRange() const;

  ErmPlantConfig config_;
  ErmPlantStatus status_ = ErmPlantStatus::kOk;
  ErmArmPose initial_arm_;
  SimJointHardware d1_;
  SimJointHardware theta2_;
  SimJointHardware theta3_;
  SimJointHardware* joints_[kErmJointCount];
  int32_t start_counts_[kErmJointCount] = {0, 0, 0};
  ErmVec3 breathing_dir_{0.0, 0.0, 1.0};

  double time_s_ = 0.0;
  ErmVec3 fulcrum_;
  ErmVec3 wrist_centre_;
  ErmVec3 n_{0.0, 0.0, 1.0};
  ErmWristAngles wrist_;
  uint32_t wrist_raw_[2] = {0, 0};

  double peak_fraction_[kErmJointCount] = {0.0, 0.0, 0.0};
  double duty_limit_time_s_[kErmJointCount] = {0.0, 0.0, 0.0};
  bool saturated_ = false;
  bool optic_left_trocar_ = false;
  bool joint_range_left_ = false;
};

}  // namespace sim
