#pragma once
// The GIRU arm as a plant for the virtual board: the direct dynamic model (paper eq. 5) in
// double, integrated with classic RK4 at `substeps` steps per control period, torque held
// over the period (zero-order hold, as a PWM drive would), optional viscous joint friction
// that the controller does not know about.
#include "firmware/giru/giru_dynamics.hpp"

namespace sim {

struct GiruPlantConfig {
  int substeps = 10;                                  // RK4 steps per control period
  double viscous_nm_s_per_rad[giru::kDof] = {0, 0, 0, 0};
  double gravity = giru::kGravity;
};

class GiruPlant {
 public:
  explicit GiruPlant(const GiruPlantConfig& c);

  void SetState(const double q[giru::kDof], const double qd[giru::kDof]);
  // Advances by dt seconds with the joint torques tau held constant.
  void Step(const double tau[giru::kDof], double dt);

  const double* q() const { return q_; }
  const double* qd() const { return qd_; }
  double time() const { return t_; }
  // Kinetic + potential energy (J), for checks.
  double Energy() const;
  // False once the direct model failed (A not positive definite, or non-finite state).
  bool healthy() const { return healthy_; }

 private:
  void Deriv(const double q[giru::kDof], const double qd[giru::kDof], const double tau[giru::kDof],
             double qdd[giru::kDof]);

  GiruPlantConfig cfg_;
  giru::Dynamics<double> model_;
  double q_[giru::kDof] = {0, 0, 0, 0};
  double qd_[giru::kDof] = {0, 0, 0, 0};
  double t_ = 0.0;
  bool healthy_ = true;
};

}  // namespace sim
