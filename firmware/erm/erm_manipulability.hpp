#pragma once
// Manipulability and the choice of tau (ERM paper, sections 4 and 5.2).
//
// The arm maps actuator speeds to wrist-centre speeds.  For the planar part the joint
// Jacobian of eq. 15 is divided by the gear k (eq. 16: theta = theta_a / k); the vertical axis
// maps through the lead screw, psi_z = p / (2 pi k) (eq. 17).  The "inscribed sphere" of
// section 4 replaces the ellipse of eq. 9 by its minor semi-axis, so each posture has one
// factor psi, and psi_min over the workspace of eq. 18 bounds the Cartesian speed the
// actuators can always deliver (eqs. 19-20); tau = l / v_max (eq. 13) then never saturates.
// Units: psi in mm/rad (mm of wrist motion per rad of motor), speeds in mm/s.
#include <cmath>

#include "firmware/erm/erm_kinematics.hpp"
#include "firmware/erm/erm_robot.hpp"

namespace erm {

// Psi along a unit direction u = (ux, uy): 1 / sqrt(u^T (J J^T)^-1 u)  (ERM eq. 11).
template <typename T>
inline T PsiAlongDirection(const Jacobian2<T>& j, T ux, T uy) {  // ERM eq. 11
  const T a = j.j11 * j.j11 + j.j12 * j.j12;  // J J^T = [a b; b c]
  const T b = j.j11 * j.j21 + j.j12 * j.j22;
  const T c = j.j21 * j.j21 + j.j22 * j.j22;
  const T det = a * c - b * b;
  const T q = (c * ux * ux - T(2) * b * ux * uy + a * uy * uy) / det;
  return T(1) / std::sqrt(q);
}

// Semi-axes mu_i = sqrt(lambda_i(J J^T)) of the manipulability ellipse (ERM eqs. 9-10),
// major first.  The minor one is |det J| / mu_major: no cancellation near the singularity.
template <typename T>
struct SemiAxes {
  T major, minor;
};
template <typename T>
inline SemiAxes<T> ManipulabilitySemiAxes(const Jacobian2<T>& j) {  // ERM eq. 10
  const T a = j.j11 * j.j11 + j.j12 * j.j12;
  const T b = j.j11 * j.j21 + j.j12 * j.j22;
  const T c = j.j21 * j.j21 + j.j22 * j.j22;
  const T h = T(0.5) * (a - c);
  const T major = std::sqrt(T(0.5) * (a + c) + std::sqrt(h * h + b * b));
  const T det = std::fabs(j.j11 * j.j22 - j.j12 * j.j21);
  return {major, det / major};
}

// Inscribed-sphere factor of the xy plane at one posture, actuator side (eqs. 10, 16).
template <typename T>
inline T PsiXy(const ErmRobot& r, T theta2, T theta3) {
  return ManipulabilitySemiAxes(PlanarJacobian(r, theta2, theta3)).minor / static_cast<T>(r.gear_ratio);
}

// Vertical factor psi_z = p / (2 pi k) (ERM eq. 17).
template <typename T>
inline T PsiZ(const ErmRobot& r) {  // ERM eq. 17
  return static_cast<T>(r.lead_mm_per_rev) / (T(2) * static_cast<T>(kPiD) * static_cast<T>(r.gear_ratio));
}

// Result of the workspace study of section 5.2.
template <typename T>
struct WorkspacePsi {
  T psi_xy_min = T(0);     // mm/rad, minimum inscribed-sphere radius over eq. 18
  T theta2_at_min = T(0);  // rad, where it occurs
  T theta3_at_min = T(0);
  T psi_z = T(0);          // mm/rad (eq. 17)
  T psi_min = T(0);        // mm/rad (eq. 19)
  T v_max_mm_s = T(0);     // mm/s (eq. 20)
  unsigned samples = 0;
};

// Sweeps the workspace of eq. 18 on a grid (bounds included) once, at init: never per tick.
// n2 samples of theta2 over [theta2_min, theta2_max]; n3 samples of |theta3| over
// [theta3_abs_min, theta3_abs_max], both signs.
template <typename T>
inline WorkspacePsi<T> ComputeWorkspacePsi(const ErmRobot& r, unsigned n2, unsigned n3) {
  WorkspacePsi<T> w;
  w.psi_xy_min = T(1e30F);
  if (n2 < 2) n2 = 2;
  if (n3 < 2) n3 = 2;
  const T t2a = static_cast<T>(r.theta2_min_rad), t2b = static_cast<T>(r.theta2_max_rad);
  const T t3a = static_cast<T>(r.theta3_abs_min_rad), t3b = static_cast<T>(r.theta3_abs_max_rad);
  for (unsigned i = 0; i < n2; ++i) {
    const T t2 = t2a + (t2b - t2a) * static_cast<T>(i) / static_cast<T>(n2 - 1);
    for (unsigned k = 0; k < n3; ++k) {
      const T m3 = t3a + (t3b - t3a) * static_cast<T>(k) / static_cast<T>(n3 - 1);
      for (int sign = -1; sign <= 1; sign += 2) {
        const T t3 = static_cast<T>(sign) * m3;
        const T psi = PsiXy(r, t2, t3);
        ++w.samples;
        if (psi < w.psi_xy_min) {
          w.psi_xy_min = psi;
          w.theta2_at_min = t2;
          w.theta3_at_min = t3;
        }
      }
    }
  }
  w.psi_z = PsiZ<T>(r);
  w.psi_min = w.psi_z < w.psi_xy_min ? w.psi_z : w.psi_xy_min;         // ERM eq. 19
  w.v_max_mm_s = w.psi_min * static_cast<T>(r.motor_max_speed_rad_s);  // ERM eq. 20
  return w;
}

// tau for an arc of length l (mm) so that the first-order move (peak speed l / tau) never
// asks more than v_max (ERM eq. 13), never below the surgeons' comfort floor.
template <typename T>
inline T TauForArc(T arc_mm, T v_max_mm_s, T tau_floor_s) {  // ERM eq. 13
  const T tau = std::fabs(arc_mm) / v_max_mm_s;
  return tau > tau_floor_s ? tau : tau_floor_s;
}

}  // namespace erm
