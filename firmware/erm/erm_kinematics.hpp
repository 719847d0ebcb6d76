#pragma once
// Kinematics of the ERM (ERM paper, section 5.1), templated on the scalar so the firmware
// runs it in float and the tests can check it in double.
//
// Geometry (our frames; the paper draws them but gives no numbers):
//   Base frame: z vertical up along the d1 axis; theta2 and theta3 rotate about vertical
//   axes, angles measured from +x towards +y.  The wrist centre W (the intersection of the
//   passive axes theta4 and theta5) is
//       W = (l2 c2 + l3 c23,  l2 s2 + l3 s23,  d1)          c23 = cos(theta2 + theta3).
//   Passive wrist: theta4 about the vertical axis at W sets the heading of the theta5 axis;
//   theta5 tilts the optic in the vertical plane of that heading.  The unit vector n along
//   the optic, pointing from the fulcrum F up to W, is in spherical coordinates (Fig. 1)
//       n = (sin b cos a,  sin b sin a,  cos b),    a = theta2 + theta3 + theta4,  b = -theta5
//   (eq. 14), i.e. beta is the angle of the optic from the vertical, signed, and alpha its
//   azimuth.  (a, b) and (a + pi, -b) give the same n: we keep the b < 0 branch (section 6).
//   The fulcrum lies on the optic at the outer distance rho below W:  F = W - rho n, and the
//   optic tip at  W - optic_length n; the tip is optic_length - rho past the fulcrum.
//   The encoders give a and b exactly (eq. 14); only rho is unknown, so the fulcrum is known
//   only through an estimate rho':  F' = W - rho' n.
#include <cmath>

#include "firmware/erm/erm_robot.hpp"

namespace erm {

template <typename T>
struct Vec3 {
  T x = T(0), y = T(0), z = T(0);
};

template <typename T>
inline Vec3<T> Add(const Vec3<T>& a, const Vec3<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <typename T>
inline Vec3<T> Sub(const Vec3<T>& a, const Vec3<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <typename T>
inline Vec3<T> Scale(const Vec3<T>& a, T s) { return {a.x * s, a.y * s, a.z * s}; }
template <typename T>
inline T Dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T>
inline T Norm(const Vec3<T>& a) { return std::sqrt(Dot(a, a)); }

// Active joints of the PRR arm.
template <typename T>
struct ArmJoints {
  T d1_mm = T(0);
  T theta2_rad = T(0);
  T theta3_rad = T(0);
};

// Spherical coordinates of the optic about a fulcrum (Fig. 1).
template <typename T>
struct Spherical {
  T alpha_rad = T(0);
  T beta_rad = T(0);
  T rho_mm = T(0);
};

// Forward kinematics of the wrist centre (mm).
template <typename T>
inline Vec3<T> WristCentre(const ErmRobot& r, const ArmJoints<T>& q) {
  const T l2 = static_cast<T>(r.l2_mm), l3 = static_cast<T>(r.l3_mm);
  const T t23 = q.theta2_rad + q.theta3_rad;
  return {l2 * std::cos(q.theta2_rad) + l3 * std::cos(t23),
          l2 * std::sin(q.theta2_rad) + l3 * std::sin(t23), q.d1_mm};
}

// Planar Jacobian of eq. 15: (xdot, ydot) = J (theta2dot, theta3dot), mm/rad, row-major.
template <typename T>
struct Jacobian2 {
  T j11, j12, j21, j22;
};

template <typename T>
inline Jacobian2<T> PlanarJacobian(const ErmRobot& r, T theta2, T theta3) {  // ERM eq. 15
  const T l2 = static_cast<T>(r.l2_mm), l3 = static_cast<T>(r.l3_mm);
  const T s2 = std::sin(theta2), c2 = std::cos(theta2);
  const T s23 = std::sin(theta2 + theta3), c23 = std::cos(theta2 + theta3);
  return {-l2 * s2 - l3 * s23, -l3 * s23, l2 * c2 + l3 * c23, l3 * c23};
}

enum class IkStatus : unsigned char {
  kOk = 0,
  kOutOfReach,   // |W_xy| outside the annulus the links can reach
  kJointLimit,   // reachable, but a joint would leave its range (eq. 18 or the d1 stroke)
  kNotFinite,
};

// Analytic inverse kinematics of the PRR arm.  elbow_sign (+1 or -1) picks the sign of
// theta3; the range |theta3| >= 5 deg of eq. 18 means the elbow never changes branch, so the
// caller keeps the branch it started on.  Joint limits are checked when check_limits.
template <typename T>
inline IkStatus ArmIk(const ErmRobot& r, const Vec3<T>& w, T elbow_sign, ArmJoints<T>* q,
                      bool check_limits = true) {
  if (!(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z))) return IkStatus::kNotFinite;
  const T l2 = static_cast<T>(r.l2_mm), l3 = static_cast<T>(r.l3_mm);
  const T rr = w.x * w.x + w.y * w.y;
  const T c3 = (rr - l2 * l2 - l3 * l3) / (T(2) * l2 * l3);
  if (c3 > T(1) || c3 < T(-1)) return IkStatus::kOutOfReach;
  const T s3 = elbow_sign * std::sqrt(T(1) - c3 * c3);
  const T theta3 = std::atan2(s3, c3);
  const T theta2 = std::atan2(w.y, w.x) - std::atan2(l3 * s3, l2 + l3 * c3);
  q->d1_mm = w.z;
  q->theta2_rad = theta2;
  q->theta3_rad = theta3;
  if (check_limits) {
    const T a3 = std::fabs(theta3);
    if (w.z < static_cast<T>(r.d1_min_mm) || w.z > static_cast<T>(r.d1_max_mm) ||
        theta2 < static_cast<T>(r.theta2_min_rad) || theta2 > static_cast<T>(r.theta2_max_rad) ||
        a3 < static_cast<T>(r.theta3_abs_min_rad) || a3 > static_cast<T>(r.theta3_abs_max_rad)) {
      return IkStatus::kJointLimit;
    }
  }
  return IkStatus::kOk;
}

// Joint rates for a wrist-centre velocity (mm/s): d1dot = zdot, (theta2dot, theta3dot) =
// J^-1 (xdot, ydot) (eq. 15 inverted; det J = l2 l3 sin theta3, nonzero inside eq. 18).
template <typename T>
inline ArmJoints<T> ArmJointRates(const ErmRobot& r, const ArmJoints<T>& q, const Vec3<T>& wdot) {
  const Jacobian2<T> j = PlanarJacobian(r, q.theta2_rad, q.theta3_rad);
  const T det = j.j11 * j.j22 - j.j12 * j.j21;
  ArmJoints<T> qd;
  qd.d1_mm = wdot.z;
  qd.theta2_rad = (j.j22 * wdot.x - j.j12 * wdot.y) / det;
  qd.theta3_rad = (-j.j21 * wdot.x + j.j11 * wdot.y) / det;
  return qd;
}

// Inverse kinematics and joint rates in one pass, for the control tick: cos/sin theta2 come
// from the wrist position algebraically ((x, y) is (l2 + l3 c3, l3 s3) turned by theta2),
// and the Jacobian of eq. 15 from W itself (first column (-y, x)), so the only transcendental
// calls are one sqrt and two atan2.  Same conventions as ArmIk + ArmJointRates.
template <typename T>
inline IkStatus ArmIkWithRates(const ErmRobot& r, const Vec3<T>& w, const Vec3<T>& wdot, T elbow_sign,
                               ArmJoints<T>* q, ArmJoints<T>* qd) {
  if (!(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z))) return IkStatus::kNotFinite;
  const T l2 = static_cast<T>(r.l2_mm), l3 = static_cast<T>(r.l3_mm);
  const T rr = w.x * w.x + w.y * w.y;
  const T c3 = (rr - l2 * l2 - l3 * l3) / (T(2) * l2 * l3);
  if (c3 > T(1) || c3 < T(-1)) return IkStatus::kOutOfReach;
  const T s3 = elbow_sign * std::sqrt(T(1) - c3 * c3);
  const T a = l2 + l3 * c3, b = l3 * s3;
  const T c2 = (w.x * a + w.y * b) / rr, s2 = (w.y * a - w.x * b) / rr;
  q->d1_mm = w.z;
  q->theta2_rad = std::atan2(s2, c2);
  q->theta3_rad = std::atan2(s3, c3);
  const T a3 = std::fabs(q->theta3_rad);
  if (w.z < static_cast<T>(r.d1_min_mm) || w.z > static_cast<T>(r.d1_max_mm) ||
      q->theta2_rad < static_cast<T>(r.theta2_min_rad) || q->theta2_rad > static_cast<T>(r.theta2_max_rad) ||
      a3 < static_cast<T>(r.theta3_abs_min_rad) || a3 > static_cast<T>(r.theta3_abs_max_rad)) {
    return IkStatus::kJointLimit;
  }
  // J = [-y, -l3 s23; x, l3 c23], det = l2 l3 s3.
  const T l3c23 = w.x - l2 * c2, l3s23 = w.y - l2 * s2;
  const T det = l2 * l3 * s3;
  qd->d1_mm = wdot.z;
  qd->theta2_rad = (l3c23 * wdot.x + l3s23 * wdot.y) / det;
  qd->theta3_rad = (-w.x * wdot.x - w.y * wdot.y) / det;
  return IkStatus::kOk;
}

// Eq. 14: the optic's orientation and altitude from the encoders.
template <typename T>
inline T AlphaFromEncoders(T theta2, T theta3, T theta4) { return theta2 + theta3 + theta4; }  // ERM eq. 14
template <typename T>
inline T BetaFromEncoders(T theta5) { return -theta5; }  // ERM eq. 14

// Unit vector along the optic, fulcrum -> wrist centre.
template <typename T>
inline Vec3<T> OpticDirection(T alpha, T beta) {
  const T sb = std::sin(beta);
  return {sb * std::cos(alpha), sb * std::sin(alpha), std::cos(beta)};
}
// OpticDirection and its partial derivatives d/d alpha, d/d beta from one sine and cosine of
// each angle: the path generator's wrist velocity (ERM eqs. 8-9 differentiated).
template <typename T>
struct OpticFrame {
  Vec3<T> n, d_alpha, d_beta;
};
template <typename T>
inline OpticFrame<T> OpticDirectionWithDerivatives(T alpha, T beta) {
  const T sa = std::sin(alpha), ca = std::cos(alpha), sb = std::sin(beta), cb = std::cos(beta);
  return {{sb * ca, sb * sa, cb}, {-sb * sa, sb * ca, T(0)}, {cb * ca, cb * sa, -sb}};
}

// Fulcrum estimated from the wrist centre, the optic direction and an outer distance.
template <typename T>
inline Vec3<T> FulcrumFromRho(const Vec3<T>& w, const Vec3<T>& n, T rho) { return Sub(w, Scale(n, rho)); }

// Spherical coordinates of a vector v = W - F (b < 0 branch; alpha = 0 when v is vertical).
template <typename T>
inline Spherical<T> SphericalFromVector(const Vec3<T>& v) {
  Spherical<T> s;
  s.rho_mm = Norm(v);
  const T h = std::sqrt(v.x * v.x + v.y * v.y);
  s.beta_rad = -std::atan2(h, v.z);
  s.alpha_rad = h > T(0) ? std::atan2(-v.y, -v.x) : T(0);
  return s;
}

// Wrist centre on the sphere of radius rho about the fulcrum f.
template <typename T>
inline Vec3<T> WristOnSphere(const Vec3<T>& f, const Spherical<T>& s) {
  return Add(f, Scale(OpticDirection(s.alpha_rad, s.beta_rad), s.rho_mm));
}

// What the passive wrist does when the optic passes through a true fulcrum f: the encoder
// angles (theta4, theta5) that eq. 14 will read.  For plants and tests, never for control.
template <typename T>
inline void WristFromFulcrum(const ErmRobot& r, const ArmJoints<T>& q, const Vec3<T>& f, T* theta4,
                             T* theta5) {
  const Spherical<T> s = SphericalFromVector(Sub(WristCentre(r, q), f));
  T t4 = s.alpha_rad - q.theta2_rad - q.theta3_rad;
  // Wrap to (-pi, pi]: theta4 is a physical joint angle.
  const T pi = static_cast<T>(kPiD);
  while (t4 > pi) t4 -= T(2) * pi;
  while (t4 <= -pi) t4 += T(2) * pi;
  *theta4 = t4;
  *theta5 = -s.beta_rad;
}

}  // namespace erm
