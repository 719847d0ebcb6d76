#include "sim_board/giru/giru_plant.hpp"

#include <cmath>

namespace sim {

using giru::kDof;

GiruPlant::GiruPlant(const GiruPlantConfig& c) : cfg_(c) {
  if (cfg_.substeps < 1) cfg_.substeps = 1;
  model_.gravity = cfg_.gravity;
}

void GiruPlant::SetState(const double q[kDof], const double qd[kDof]) {
  for (int j = 0; j < kDof; ++j) {
    q_[j] = q[j];
    qd_[j] = qd[j];
  }
}

void GiruPlant::Deriv(const double q[kDof], const double qd[kDof], const double tau[kDof],
                      double qdd[kDof]) {
  giru::JointTrig<double> t;
  giru::ComputeTrig(q, &t);
  double tau_net[kDof];
  for (int j = 0; j < kDof; ++j) tau_net[j] = tau[j] - cfg_.viscous_nm_s_per_rad[j] * qd[j];
  if (!model_.DirectDynamics(t, qd, tau_net, qdd)) {
    healthy_ = false;
    for (int j = 0; j < kDof; ++j) qdd[j] = 0.0;
  }
}

void GiruPlant::Step(const double tau[kDof], double dt) {
  const double h = dt / cfg_.substeps;
  for (int s = 0; s < cfg_.substeps; ++s) {
    double k1q[kDof], k1v[kDof], k2q[kDof], k2v[kDof], k3q[kDof], k3v[kDof], k4q[kDof],
        k4v[kDof], tq[kDof], tv[kDof];
    for (int j = 0; j < kDof; ++j) k1q[j] = qd_[j];
    Deriv(q_, qd_, tau, k1v);
    for (int j = 0; j < kDof; ++j) {
      tq[j] = q_[j] + 0.5 * h * k1q[j];
      tv[j] = qd_[j] + 0.5 * h * k1v[j];
      k2q[j] = tv[j];
    }
    Deriv(tq, tv, tau, k2v);
    for (int j = 0; j < kDof; ++j) {
      tq[j] = q_[j] + 0.5 * h * k2q[j];
      tv[j] = qd_[j] + 0.5 * h * k2v[j];
      k3q[j] = tv[j];
    }
    Deriv(tq, tv, tau, k3v);
    for (int j = 0; j < kDof; ++j) {
      tq[j] = q_[j] + h * k3q[j];
      tv[j] = qd_[j] + h * k3v[j];
      k4q[j] = tv[j];
    }
    Deriv(tq, tv, tau, k4v);
    for (int j = 0; j < kDof; ++j) {
      q_[j] += h / 6.0 * (k1q[j] + 2.0 * k2q[j] + 2.0 * k3q[j] + k4q[j]);
      qd_[j] += h / 6.0 * (k1v[j] + 2.0 * k2v[j] + 2.0 * k3v[j] + k4v[j]);
      if (!std::isfinite(q_[j]) || !std::isfinite(qd_[j])) healthy_ = false;
    }
  }
  t_ += dt;
}

double GiruPlant::Energy() const {
  giru::JointTrig<double> t;
  giru::ComputeTrig(q_, &t);
  return model_.KineticEnergy(t, qd_) + model_.PotentialEnergy(t);
}

}  // namespace sim
