#include "sim_board/erm/erm_plant.hpp"

#include <cmath>

namespace sim {

namespace {

bool Finite(double x) { return std::isfinite(x); }
bool Positive(double x) { return std::isfinite(x) && x > 0.0; }
bool NonNegative(double x) { return std::isfinite(x) && x >= 0.0; }
bool FiniteVec(const ErmVec3& v) { return Finite(v.x) && Finite(v.y) && Finite(v.z); }

bool ConfigValid(const ErmPlantConfig& c) {
  if (!Positive(c.l2_mm) || !Positive(c.l3_mm) || !Positive(c.optic_length_mm)) return false;
  if (!Positive(c.gear_ratio) || !Positive(c.lead_mm_per_rev) || !Positive(c.motor_speed_limit_rad_s)) return false;
  const DcMotorParams& m = c.motor;
  if (!Positive(m.resistance_ohm) || !Positive(m.inductance_h) || !Positive(m.torque_constant) ||
      !Positive(m.back_emf_constant) || !Positive(m.rotor_inertia) || !NonNegative(m.viscous_friction) ||
      !NonNegative(m.coulomb_friction) || !Positive(m.bus_voltage) || m.encoder_counts_per_rev == 0 ||
      m.encoder_bits == 0 || m.encoder_bits > 32) {
    return false;
  }
  if (!NonNegative(c.d1_moving_mass_kg) || !NonNegative(c.d1_coulomb_n) || !NonNegative(c.d1_viscous_n_s_per_m) ||
      !NonNegative(c.gravity_m_s2) || !NonNegative(c.link2_mass_kg) || !NonNegative(c.link3_mass_kg) ||
      !NonNegative(c.payload_mass_kg) || !NonNegative(c.arm_coulomb_nm) || !NonNegative(c.arm_viscous_nm_s_per_rad)) {
    return false;
  }
  if (!FiniteVec(c.fulcrum_mm) || !Finite(c.alpha0_rad) || !Finite(c.beta0_rad) || !Positive(c.rho0_mm) ||
      !Finite(c.elbow_sign)) {
    return false;
  }
  const ErmBreathing& b = c.breathing;
  if (!NonNegative(b.amplitude_mm) || !Positive(b.period_s) || !FiniteVec(b.direction) || !Finite(b.phase_rad)) {
    return false;
  }
  if (b.amplitude_mm > 0.0 && !(ErmNorm(b.direction) > 0.0)) return false;
  if (c.bump_count > kErmMaxBumps) return false;
  for (size_t i = 0; i < c.bump_count; ++i) {
    if (!Finite(c.bumps[i].time_s) || !FiniteVec(c.bumps[i].displacement_mm) || !NonNegative(c.bumps[i].rise_time_s)) {
      return false;
    }
  }
  if (c.wrist_counts_per_rev == 0) return false;
  if (!NonNegative(c.saturation_time_s) || !Positive(c.saturation_speed_fraction)) return false;
  if (!Finite(c.d1_min_mm) || !Finite(c.d1_max_mm) || !(c.d1_min_mm < c.d1_max_mm) ||
      !NonNegative(c.theta2_abs_max_rad) || !NonNegative(c.theta3_abs_min_rad) ||
      !(c.theta3_abs_min_rad < c.theta3_abs_max_rad) || !Finite(c.theta3_abs_max_rad)) {
    return false;
  }
  return true;
}

// The patient's fulcrum at time t without breathing: every bump that has happened.
ErmVec3 MeanFulcrumOf(const ErmPlantConfig& c, double t) {
  ErmVec3 f = c.fulcrum_mm;
  for (size_t i = 0; i < c.bump_count; ++i) {
    const ErmBump& k = c.bumps[i];
    if (t < k.time_s) continue;
    double frac = 1.0;
    if (k.rise_time_s > 0.0) {
      frac = (t - k.time_s) / k.rise_time_s;
      if (frac > 1.0) frac = 1.0;
    }
    f = f + k.displacement_mm * frac;
  }
  return f;
}

// ... and breathing on top.
ErmVec3 FulcrumOf(const ErmPlantConfig& c, const ErmVec3& breathing_dir, double t) {
  const ErmBreathing& b = c.breathing;
  ErmVec3 f = MeanFulcrumOf(c, t);
  if (b.amplitude_mm > 0.0) {
    f = f + breathing_dir * (b.amplitude_mm * std::sin(2.0 * kErmPi * t / b.period_s + b.phase_rad));
  }
  return f;
}

ErmVec3 BreathingDirection(const ErmPlantConfig& c) {
  const double len = ErmNorm(c.breathing.direction);
  return len > 0.0 ? c.breathing.direction * (1.0 / len) : ErmVec3{0.0, 0.0, 1.0};
}

// The configuration actually simulated: a rejected one is replaced by the defaults, so the
// plant never divides by a zero gear or period.
ErmPlantConfig Sanitised(const ErmPlantConfig& c) { return ConfigValid(c) ? c : ErmPlantConfig{}; }

// Initial arm pose: the optic through F(0) at (alpha0, beta0, rho0); W = F + rho n.
bool InitialArm(const ErmPlantConfig& c, ErmArmPose* q) {
  const ErmVec3 f0 = FulcrumOf(c, BreathingDirection(c), 0.0);
  const ErmVec3 w0 = f0 + ErmOpticDirection(c.alpha0_rad, c.beta0_rad) * c.rho0_mm;
  return ErmArmIk(c.l2_mm, c.l3_mm, w0, c.elbow_sign, q) == ErmIkStatus::kOk;
}

ErmArmPose InitialArmOrZero(const ErmPlantConfig& c) {
  ErmArmPose q;
  if (!InitialArm(c, &q)) q = ErmArmPose{};
  return q;
}

double LinearReduction(const ErmPlantConfig& c) {  // motor rad per metre of d1
  return c.gear_ratio * 2.0 * kErmPi / (c.lead_mm_per_rev * 1e-3);
}

}  // namespace

DcMotorParams ErmDefaultMotor() {
  DcMotorParams p;
  // A 24 V RE 25-class winding.  Ke is chosen for the speed, not taken from a catalogue:
  // ideal no-load 24 / 0.0224 = 1071 rad/s; each joint's friction (and d1's gravity going up)
  // brings the reached speed to 1052-1075 rad/s, within 1.5 % of the 1060 rad/s limit of
  // erm_robot.hpp (the tests check the figure against the simulated physics).
  p.resistance_ohm = 2.3;
  p.inductance_h = 0.24e-3;
  p.torque_constant = 0.0224;    // Nm/A
  p.back_emf_constant = 0.0224;  // V s/rad
  p.rotor_inertia = 1.08e-6;     // kg m^2
  p.viscous_friction = 1.0e-7;   // Nm s/rad
  p.coulomb_friction = 0.7e-3;   // Nm: a no-load current of ~31 mA
  p.bus_voltage = 24.0;
  p.encoder_counts_per_rev = 2000;  // 500-line quadrature encoder on the motor shaft
  p.encoder_bits = 16;
  return p;
}

ErmArmInertia ErmArmInertiaAt(const ErmPlantConfig& c, double theta3_rad) {
  const double l2 = c.l2_mm * 1e-3, l3 = c.l3_mm * 1e-3;  // m
  const double c3 = std::cos(theta3_rad);
  ErmArmInertia j;
  // Uniform rods and a point payload at W.  About the elbow: rod m l^2/3, payload m l3^2.
  j.theta3_kg_m2 = c.link3_mass_kg * l3 * l3 / 3.0 + c.payload_mass_kg * l3 * l3;
  // About the shoulder with theta3 held: link 2 m l2^2/3; link 3 m (d_c^2 + l3^2/12) with
  // d_c^2 = l2^2 + l3^2/4 + l2 l3 c3 its centre's distance squared; payload m |W|^2.
  j.theta2_kg_m2 = c.link2_mass_kg * l2 * l2 / 3.0 +
                   c.link3_mass_kg * (l2 * l2 + l3 * l3 / 3.0 + l2 * l3 * c3) +
                   c.payload_mass_kg * (l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * c3);
  return j;
}

DcMotorParams ErmJointMotorParams(const ErmPlantConfig& c, ErmJoint j, double theta3_rad) {
  DcMotorParams p = c.motor;
  p.gear_ratio = c.gear_ratio;
  // Joint-side Coulomb friction is folded into the motor's (DcMotor has one Coulomb term),
  // divided by the reduction it is seen through.
  if (j == ErmJoint::kD1) {
    const double n = LinearReduction(c);
    p.lead_m_per_rev = c.lead_mm_per_rev * 1e-3;
    p.load_inertia = c.d1_moving_mass_kg;                 // kg
    p.load_viscous = c.d1_viscous_n_s_per_m;              // N s/m
    p.load_force = c.d1_moving_mass_kg * c.gravity_m_s2;  // N, down (against +d1)
    p.coulomb_friction = c.motor.coulomb_friction + c.d1_coulomb_n / n;
  } else {
    // Constant inertia from the initial theta3: ERM moves are slow (tens of mm/s) and the
    // reduction is 111, so the configuration-dependent and coupling terms stay far below the
    // friction torque; they are neglected.
    const ErmArmInertia in = ErmArmInertiaAt(c, theta3_rad);
    p.lead_m_per_rev = 0.0;
    p.load_inertia = j == ErmJoint::kTheta2 ? in.theta2_kg_m2 : in.theta3_kg_m2;
    p.load_viscous = c.arm_viscous_nm_s_per_rad;
    p.load_force = 0.0;  // vertical axes: no gravity torque
    p.coulomb_friction = c.motor.coulomb_friction + c.arm_coulomb_nm / c.gear_ratio;
  }
  return p;
}

ErmPlant::ErmPlant(const ErmPlantConfig& config)
    : config_(Sanitised(config)),
      initial_arm_(InitialArmOrZero(config_)),
      d1_(ErmJointMotorParams(config_, ErmJoint::kD1, initial_arm_.theta3_rad)),
      theta2_(ErmJointMotorParams(config_, ErmJoint::kTheta2, initial_arm_.theta3_rad)),
      theta3_(ErmJointMotorParams(config_, ErmJoint::kTheta3, initial_arm_.theta3_rad)),
      joints_{&d1_, &theta2_, &theta3_} {
  if (!ConfigValid(config)) {
    status_ = ErmPlantStatus::kBadConfig;
  } else {
    ErmArmPose q;
    status_ = InitialArm(config_, &q) ? ErmPlantStatus::kOk : ErmPlantStatus::kOutOfReach;
  }
  breathing_dir_ = BreathingDirection(config_);
  d1_.motor.SetJointPosition(initial_arm_.d1_mm * 1e-3);
  theta2_.motor.SetJointPosition(initial_arm_.theta2_rad);
  theta3_.motor.SetJointPosition(initial_arm_.theta3_rad);
  for (size_t i = 0; i < kErmJointCount; ++i) {
    DcMotor& m = joints_[i]->motor;
    const double counts =
        std::floor(m.state().motor_angle / (2.0 * kErmPi) * static_cast<double>(m.params().encoder_counts_per_rev));
    start_counts_[i] = static_cast<int32_t>(counts);
    if (config_.zero_motor_encoders_at_start) {
      m.SetEncoderOffset(static_cast<uint32_t>(-static_cast<int64_t>(start_counts_[i])));
    }
    joints_[i]->encoder.Latch();
  }
  // The wrist's theta4 starts on the branch in (-pi, pi] that a wrist-encoder node decodes.
  const double t23 = initial_arm_.theta2_rad + initial_arm_.theta3_rad;
  wrist_.theta4_rad = ErmWrapPi(config_.alpha0_rad - t23);
  UpdatePassive();
  joint_range_left_ = OutsideJointRange();
}

bool ErmPlant::OutsideJointRange() const {
  const ErmArmPose q = TrueArm();
  const double a3 = std::fabs(q.theta3_rad);
  return q.d1_mm < config_.d1_min_mm || q.d1_mm > config_.d1_max_mm ||
         std::fabs(q.theta2_rad) > config_.theta2_abs_max_rad || a3 < config_.theta3_abs_min_rad ||
         a3 > config_.theta3_abs_max_rad;
}

void ErmPlant::Step(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;  // time never runs backwards
  for (size_t i = 0; i < kErmJointCount; ++i) joints_[i]->StepPlant(dt_s);
  time_s_ += dt_s;
  UpdatePassive();
  UpdateMetrics(dt_s);
}

void ErmPlant::UpdatePassive() {
  const ErmArmPose q = TrueArm();
  wrist_centre_ = ErmWristCentre(config_.l2_mm, config_.l3_mm, q);
  fulcrum_ = FulcrumAt(time_s_);
  wrist_ = ErmWristFromFulcrum(wrist_centre_, fulcrum_, q.theta2_rad + q.theta3_rad, wrist_.theta4_rad);
  if (wrist_.rho_mm > 0.0) n_ = (wrist_centre_ - fulcrum_) * (1.0 / wrist_.rho_mm);
  wrist_raw_[0] = ErmWristEncoderRaw(wrist_.theta4_rad, config_.wrist_counts_per_rev);
  wrist_raw_[1] = ErmWristEncoderRaw(wrist_.theta5_rad, config_.wrist_counts_per_rev);
  if (wrist_.rho_mm > config_.optic_length_mm) optic_left_trocar_ = true;
}

void ErmPlant::UpdateMetrics(double dt_s) {
  if (OutsideJointRange()) joint_range_left_ = true;
  for (size_t i = 0; i < kErmJointCount; ++i) {
    const SimJointHardware& h = *joints_[i];
    const double f = std::fabs(h.motor.state().motor_speed) / config_.motor_speed_limit_rad_s;
    if (f > peak_fraction_[i]) peak_fraction_[i] = f;
    if (f >= config_.saturation_speed_fraction) saturated_ = true;
    const double duty = std::fabs(static_cast<double>(h.pwm.duty()));
    if (h.pwm.Enabled() && duty >= 1.0) {
      duty_limit_time_s_[i] += dt_s;
      if (duty_limit_time_s_[i] > config_.saturation_time_s) saturated_ = true;
    } else {
      duty_limit_time_s_[i] = 0.0;
    }
  }
}

void ErmPlant::ResetMetrics() {
  for (size_t i = 0; i < kErmJointCount; ++i) {
    peak_fraction_[i] = 0.0;
    duty_limit_time_s_[i] = 0.0;
  }
  saturated_ = false;
  optic_left_trocar_ = wrist_.rho_mm > config_.optic_length_mm;
  joint_range_left_ = OutsideJointRange();
}

ErmVec3 ErmPlant::FulcrumAt(double t_s) const { return FulcrumOf(config_, breathing_dir_, t_s); }
ErmVec3 ErmPlant::MeanFulcrumAt(double t_s) const { return MeanFulcrumOf(config_, t_s); }

double ErmPlant::JointCountResolution(ErmJoint j) const {
  const double cpr = static_cast<double>(Joint(j).motor.params().encoder_counts_per_rev);
  return j == ErmJoint::kD1 ? config_.lead_mm_per_rev / (config_.gear_ratio * cpr)
                            : 2.0 * kErmPi / (config_.gear_ratio * cpr);
}

double ErmPlant::JointPosition(ErmJoint j) const {
  const double x = Joint(j).motor.JointPosition();
  return j == ErmJoint::kD1 ? x * 1e3 : x;
}

double ErmPlant::JointVelocity(ErmJoint j) const {
  const double v = Joint(j).motor.JointVelocity();
  return j == ErmJoint::kD1 ? v * 1e3 : v;
}

ErmArmPose ErmPlant::TrueArm() const {
  ErmArmPose q;
  q.d1_mm = JointPosition(ErmJoint::kD1);
  q.theta2_rad = JointPosition(ErmJoint::kTheta2);
  q.theta3_rad = JointPosition(ErmJoint::kTheta3);
  return q;
}

ErmSpherical ErmPlant::TrueSpherical() const {
  const ErmArmPose q = TrueArm();
  ErmSpherical s;
  s.alpha_rad = q.theta2_rad + q.theta3_rad + wrist_.theta4_rad;  // ERM eq. 14
  s.beta_rad = -wrist_.theta5_rad;                                 // ERM eq. 14
  s.rho_mm = wrist_.rho_mm;
  return s;
}

double ErmPlant::SpeedFraction(ErmJoint j) const {
  return std::fabs(Joint(j).motor.state().motor_speed) / config_.motor_speed_limit_rad_s;
}

double ErmPlant::PeakSpeedFraction() const {
  double p = 0.0;
  for (size_t i = 0; i < kErmJointCount; ++i) p = peak_fraction_[i] > p ? peak_fraction_[i] : p;
  return p;
}

}  // namespace sim
