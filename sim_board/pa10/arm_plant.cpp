#include "sim_board/pa10/arm_plant.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace sim {

ArmPlant::ArmPlant(const ArmPlantParams& p) : p_(p) {
  for (int i = 0; i < pa10::kJoints; ++i) {
    if (p_.speed_limit(i) <= 0.0) p_.speed_limit(i) = pa10::SpeedLimit<double>(i);
    if (p_.pos_limit(i) <= 0.0) p_.pos_limit(i) = pa10::JointLimit<double>(i);
  }
}

void ArmPlant::Reset(const Joints& q0) {
  q_ = q0;
  qd_.setZero();
  cmd_.setZero();
}

void ArmPlant::Step(double dt) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt / p_.substep_s - 1e-9)));
  const double h = dt / n;
  const double a = 1.0 - std::exp(-h / p_.tau_s);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < pa10::kJoints; ++i) {
      const double c = std::isfinite(cmd_(i)) ? std::clamp(cmd_(i), -p_.speed_limit(i), p_.speed_limit(i)) : 0.0;
      qd_(i) += a * (c - qd_(i));
      q_(i) += qd_(i) * h;
      if (std::fabs(q_(i)) > p_.pos_limit(i)) {
        q_(i) = std::copysign(p_.pos_limit(i), q_(i));
        qd_(i) = 0.0;
        ++limit_hits_;
      }
    }
  }
}

double ForceSensor::Noise(double half_width) {
  // xorshift64*: deterministic runs.
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  const uint64_t r = rng_ * 2685821657736338717ULL;
  const double u = static_cast<double>(r >> 11) * (1.0 / 9007199254740992.0);
  return (2.0 * u - 1.0) * half_width;
}

SensedWrench ForceSensor::Read(const Vec3d& f, const Vec3d& t) {
  SensedWrench w;
  for (int i = 0; i < 3; ++i) {
    double fi = f(i) + p_.force_bias(i) + Noise(p_.force_noise);
    double ti = t(i) + Noise(p_.torque_noise);
    fi = std::round(fi / p_.force_lsb) * p_.force_lsb;
    ti = std::round(ti / p_.torque_lsb) * p_.torque_lsb;
    w.force(i) = std::clamp(fi, -p_.force_range(i), p_.force_range(i));
    w.torque(i) = std::clamp(ti, -p_.torque_range(i), p_.torque_range(i));
  }
  if (saturate_) w.force(2) = p_.force_range(2);
  if (nan_) w.force(0) = std::numeric_limits<double>::quiet_NaN();
  return w;
}

void HandWrench(const HandParams& h, const Vec3d& p_hand, const Mat3d& R_hand, const Vec3d& p_tool,
                const Mat3d& R_tool, const Vec3d& v_tool, const Vec3d& w_tool, Vec3d* force, Vec3d* torque) {
  Vec3d f = h.k_lin * (p_hand - p_tool) - h.d_lin * v_tool;
  if (f.norm() > h.f_max) f *= h.f_max / f.norm();
  const Eigen::AngleAxisd aa(R_hand * R_tool.transpose());
  const Vec3d e = aa.axis() * aa.angle();
  *force = f;
  *torque = h.k_rot * e - h.d_rot * w_tool;
}

}  // namespace sim
