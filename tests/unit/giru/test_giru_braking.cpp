// The cube's braking deceleration (CubeConfig::braking_m_s2, eq. W1-W4 in docs/giru.md) is
// within the motors' torque limits: computed with the independent reference model (Table 1
// chain of elementary matrices, mass matrix from Jacobians, Coriolis from Christoffel symbols
// of that mass matrix, gravity from the gradient of the potential), not the firmware's RNE.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "CppUTest/TestHarness.h"
#include "firmware/giru/giru_cube.hpp"
#include "firmware/giru/giru_kinematics.hpp"
#include "tests/unit/giru/giru_reference.hpp"

namespace {

Eigen::Vector3d Point(const Eigen::Vector4d& q) {
  const double a[4] = {q(0), q(1), q(2), q(3)};
  return giru_ref::Tool(a).block<3, 1>(0, 3);
}

Eigen::Matrix4d Mass(const Eigen::Vector4d& q) {
  const double a[4] = {q(0), q(1), q(2), q(3)};
  return giru_ref::MassMatrixJacobian(a);
}

// Paper eq. 4, Gamma = A qdd + C qd + Q, from the reference pieces.
Eigen::Vector4d Torque(const Eigen::Vector4d& q, const Eigen::Vector4d& qd,
                       const Eigen::Vector4d& qdd) {
  const double h = 1e-5;
  Eigen::Matrix4d dA[4];  // dA/dq_k
  Eigen::Vector4d Q;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    dA[k] = (Mass(qp) - Mass(qm)) / (2 * h);
    const double ap[4] = {qp(0), qp(1), qp(2), qp(3)};
    const double am[4] = {qm(0), qm(1), qm(2), qm(3)};
    Q(k) = (giru_ref::Potential(ap) - giru_ref::Potential(am)) / (2 * h);
  }
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c(i) += (dA[k](i, j) - 0.5 * dA[i](j, k)) * qd(j) * qd(k);
  return Mass(q) * qdd + c + Q;
}

}  // namespace

TEST_GROUP(GiruBraking){};

TEST(GiruBraking, TheBrakingDecelerationIsWithinTheTorqueLimits) {
  // Over the desk-top workspace (the default and test-2 cubes, z = -0.05..0.05 m), moving at
  // 0.3 m/s along x, y, z or a diagonal of two axes and braking at a on each moving axis (a
  // corner brakes two axes at once): |tau_j| <= 80 % of the limit, the rest left to the PD
  // correction.  Points outside the reachable set or the soft limits are skipped, and so is
  // the rim of the reach, |p| > 0.315 m (q3 < ~40 deg, towards the stretched singularity):
  // there the Cartesian inertia grows and this a is NOT within the limits (1.5x the limit
  // at |p| = 0.327 m); the cubes of the tests stay well inside (|p| <= 0.29 m).
  const double a = giru::CubeConfig{}.braking_m_s2;
  const double v = 0.3;
  const double dirs[][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                            {1, 1, 0}, {1, -1, 0}, {-1, 1, 0}, {-1, -1, 0}};
  double worst = 0;
  int points = 0;
  for (double x = 0.08; x <= 0.2401; x += 0.02)
    for (double y = 0.10; y <= 0.4501; y += 0.025)
      for (double z = -0.05; z <= 0.0501; z += 0.05) {
        const double p[3] = {x, y, z};
        if (std::sqrt(x * x + y * y + z * z) > 0.315) continue;
        giru::IkSolutions<double> sol;
        if (giru::InverseGeometric(p, &sol) != giru::IkStatus::kOk) continue;
        const double home[3] = {0.5, 0.0, 1.8};
        double q3[3];
        if (giru::NearestSolution(sol, home, true, q3) < 0) continue;
        const Eigen::Vector4d q(q3[0], q3[1], q3[2], 0.0);
        if ((Point(q) - Eigen::Vector3d(x, y, z)).norm() > 1e-9) FAIL("IK/FK mismatch");
        // Positional Jacobian by central differences of the reference chain.
        Eigen::Matrix3d J;
        const double h = 1e-7;
        for (int j = 0; j < 3; ++j) {
          Eigen::Vector4d qp = q, qm = q;
          qp(j) += h;
          qm(j) -= h;
          J.col(j) = (Point(qp) - Point(qm)) / (2 * h);
        }
        if (std::fabs(J.determinant()) < 1e-6) continue;
        ++points;
        for (const auto& d : dirs) {
          const Eigen::Vector3d dir = Eigen::Vector3d(d[0], d[1], d[2]);
          const Eigen::Vector3d xd = v * dir.normalized();
          const Eigen::Vector3d xdd = -a * dir;  // a on each braking axis
          Eigen::Vector4d qd = Eigen::Vector4d::Zero();
          qd.head<3>() = J.partialPivLu().solve(xd);
          // Jdot qd = d^2/dt^2 x(q + qd t) at t = 0 (second central difference).
          const double e = 1e-4;
          const Eigen::Vector3d jdqd = (Point(q + e * qd) - 2 * Point(q) + Point(q - e * qd)) / (e * e);
          Eigen::Vector4d qdd = Eigen::Vector4d::Zero();
          qdd.head<3>() = J.partialPivLu().solve(xdd - jdqd);
          const Eigen::Vector4d tau = Torque(q, qd, qdd);
          for (int j = 0; j < 4; ++j) worst = std::fmax(worst, std::fabs(tau(j)) / giru::kTorqueLimit[j]);
        }
      }
  std::printf("\nbraking at %.1f m/s^2 from 0.3 m/s over %d points: largest |tau_j| / limit %.2f\n",
              a, points, worst);
  CHECK(points > 50);
  CHECK(worst <= 0.8);
}
