#pragma once
// GIRU dynamic models, templated on the scalar (double in tests and in the plant, float in
// the controller).  Fixed-size arrays only: the controller's RNE must fit a haptic period on
// a Cortex-M4F.  Paper: giru-haptic-interface.md eq. 4 (inverse model) and eq. 5 (direct).
#include "firmware/giru/giru_kinematics.hpp"
#include "firmware/giru/giru_params.hpp"

namespace giru {

template <typename T>
class Dynamics {
 public:
  Dynamics() {
    for (int j = 0; j < kDof; ++j) {
      mass_[j] = static_cast<T>(kBodies[j].mass);
      for (int k = 0; k < 3; ++k) com_[j][k] = static_cast<T>(kBodies[j].com[k]);
      for (int k = 0; k < 6; ++k) inertia_[j][k] = static_cast<T>(kBodies[j].inertia[k]);
      armature_[j] = static_cast<T>(kArmature[j]);
    }
  }

  T gravity = static_cast<T>(kGravity);  // m/s^2 along -z0; 0 to drop Q(q)

  // Inverse dynamic model by recursive Newton-Euler (paper eq. 4):
  //   tau = A(q) qdd + C(q, qd) qd + Q(q).
  // Gravity enters as an upward acceleration of the base (dv0 = +g z0), the usual trick.
  void InverseDynamics(const JointTrig<T>& t, const T qd[kDof], const T qdd[kDof],
                       T tau[kDof], bool with_gravity = true) const {
    T w[kDof][3];
    T F[kDof][3];
    T N[kDof][3];
    T wp[3] = {T(0), T(0), T(0)};
    T dwp[3] = {T(0), T(0), T(0)};
    T dvp[3] = {T(0), T(0), with_gravity ? gravity : T(0)};
    for (int j = 0; j < kDof; ++j) {
      const T s = t.s[j];
      const T c = t.c[j];
      // Acceleration of origin j, still in frame j-1: dv + dw x P + w x (w x P).  Only
      // link 2 has an offset, P = (0, R2, 0) (Table 1: d = 0, r2 = R2, alpha2 = -90).
      T a[3] = {dvp[0], dvp[1], dvp[2]};
      if (Tables<T>::r[j] != T(0)) {
        const T P[3] = {T(0), -Tables<T>::r[j] * Tables<T>::sin_alpha[j],
                        Tables<T>::r[j] * Tables<T>::cos_alpha[j]};
        T wxp[3];
        T tmp[3];
        T tmp2[3];
        Cross(wp, P, wxp);
        Cross(dwp, P, tmp);
        Cross(wp, wxp, tmp2);
        for (int k = 0; k < 3; ++k) a[k] += tmp[k] + tmp2[k];
      }
      T wr[3];
      T dwr[3];
      T dv[3];
      RotT(j, s, c, wp, wr);
      RotT(j, s, c, dwp, dwr);
      RotT(j, s, c, a, dv);
      w[j][0] = wr[0];
      w[j][1] = wr[1];
      w[j][2] = wr[2] + qd[j];
      // wr x (qd z) = (wr_y qd, -wr_x qd, 0)
      T dw[3];
      dw[0] = dwr[0] + wr[1] * qd[j];
      dw[1] = dwr[1] - wr[0] * qd[j];
      dw[2] = dwr[2] + qdd[j];
      // COM acceleration and the body's resultant force and moment about its COM.
      T dwxc[3];
      T wxc[3];
      T wxwxc[3];
      Cross(dw, com_[j], dwxc);
      Cross(w[j], com_[j], wxc);
      Cross(w[j], wxc, wxwxc);
      for (int k = 0; k < 3; ++k) F[j][k] = mass_[j] * (dv[k] + dwxc[k] + wxwxc[k]);
      T Iw[3];
      T Idw[3];
      MulInertia(inertia_[j], w[j], Iw);
      MulInertia(inertia_[j], dw, Idw);
      T wxIw[3];
      Cross(w[j], Iw, wxIw);
      for (int k = 0; k < 3; ++k) N[j][k] = Idw[k] + wxIw[k];
      for (int k = 0; k < 3; ++k) {
        wp[k] = w[j][k];
        dwp[k] = dw[k];
        dvp[k] = dv[k];
      }
    }
    // Backward recursion: force f and moment n exerted on body j by body j-1, at origin j.
    T f[3] = {F[kDof - 1][0], F[kDof - 1][1], F[kDof - 1][2]};
    T n[3];
    {
      T cxF[3];
      Cross(com_[kDof - 1], F[kDof - 1], cxF);
      for (int k = 0; k < 3; ++k) n[k] = N[kDof - 1][k] + cxF[k];
      tau[kDof - 1] = n[2] + armature_[kDof - 1] * qdd[kDof - 1];
    }
    for (int j = kDof - 2; j >= 0; --j) {
      T fn[3];
      T nn[3];
      Rot(j + 1, t.s[j + 1], t.c[j + 1], f, fn);  // child's force into frame j
      Rot(j + 1, t.s[j + 1], t.c[j + 1], n, nn);
      if (Tables<T>::r[j + 1] != T(0)) {
        const T P[3] = {T(0), -Tables<T>::r[j + 1] * Tables<T>::sin_alpha[j + 1],
                        Tables<T>::r[j + 1] * Tables<T>::cos_alpha[j + 1]};
        T pxf[3];
        Cross(P, fn, pxf);
        for (int k = 0; k < 3; ++k) nn[k] += pxf[k];
      }
      T cxF[3];
      Cross(com_[j], F[j], cxF);
      for (int k = 0; k < 3; ++k) {
        n[k] = N[j][k] + nn[k] + cxF[k];
        f[k] = F[j][k] + fn[k];
      }
      tau[j] = n[2] + armature_[j] * qdd[j];
    }
  }

  // A(q) column by column: RNE with zero velocity, no gravity, unit acceleration.
  void MassMatrix(const JointTrig<T>& t, T A[kDof][kDof]) const {
    const T zero[kDof] = {T(0), T(0), T(0), T(0)};
    for (int i = 0; i < kDof; ++i) {
      T e[kDof] = {T(0), T(0), T(0), T(0)};
      e[i] = T(1);
      T col[kDof];
      InverseDynamics(t, zero, e, col, false);
      for (int r = 0; r < kDof; ++r) A[r][i] = col[r];
    }
    // Symmetrise: the two triangles differ only by round-off.
    for (int r = 0; r < kDof; ++r) {
      for (int c = r + 1; c < kDof; ++c) {
        const T m = (A[r][c] + A[c][r]) * T(0.5);
        A[r][c] = m;
        A[c][r] = m;
      }
    }
  }

  // Direct dynamic model (paper eq. 5): qdd = A(q)^-1 (tau - C(q,qd) qd - Q(q)).
  // C qd + Q comes from RNE with qdd = 0; A is factored by Cholesky.  False if A is not
  // positive definite (cannot happen with the stated parameters).
  bool DirectDynamics(const JointTrig<T>& t, const T qd[kDof], const T tau[kDof],
                      T qdd[kDof]) const {
    const T zero[kDof] = {T(0), T(0), T(0), T(0)};
    T h[kDof];
    InverseDynamics(t, qd, zero, h, true);
    T A[kDof][kDof];
    MassMatrix(t, A);
    T b[kDof];
    for (int i = 0; i < kDof; ++i) b[i] = tau[i] - h[i];
    return SolveSpd(A, b, qdd);
  }

  // Potential energy sum m_j g z_cj (zero at z = 0).
  T PotentialEnergy(const JointTrig<T>& t) const {
    Frame<T> frames[kDof];
    Frame<T> tool;
    ForwardChain(t, frames, &tool);
    T v = T(0);
    for (int j = 0; j < kDof; ++j) {
      const T z = frames[j].p[2] + frames[j].R[2][0] * com_[j][0] +
                  frames[j].R[2][1] * com_[j][1] + frames[j].R[2][2] * com_[j][2];
      v += mass_[j] * gravity * z;
    }
    return v;
  }

  // Kinetic energy qd' A qd / 2.
  T KineticEnergy(const JointTrig<T>& t, const T qd[kDof]) const {
    T A[kDof][kDof];
    MassMatrix(t, A);
    T e = T(0);
    for (int r = 0; r < kDof; ++r) {
      for (int c = 0; c < kDof; ++c) e += qd[r] * A[r][c] * qd[c];
    }
    return e * T(0.5);
  }

  // x = A^-1 b for a symmetric positive-definite 4x4 A (Cholesky, in place on a copy).
  static bool SolveSpd(const T A[kDof][kDof], const T b[kDof], T x[kDof]) {
    T L[kDof][kDof] = {};
    for (int i = 0; i < kDof; ++i) {
      for (int k = 0; k <= i; ++k) {
        T sum = A[i][k];
        for (int m = 0; m < k; ++m) sum -= L[i][m] * L[k][m];
        if (i == k) {
          if (!(sum > T(0))) return false;
          L[i][i] = std::sqrt(sum);
        } else {
          L[i][k] = sum / L[k][k];
        }
      }
    }
    T y[kDof];
    for (int i = 0; i < kDof; ++i) {
      T sum = b[i];
      for (int m = 0; m < i; ++m) sum -= L[i][m] * y[m];
      y[i] = sum / L[i][i];
    }
    for (int i = kDof - 1; i >= 0; --i) {
      T sum = y[i];
      for (int m = i + 1; m < kDof; ++m) sum -= L[m][i] * x[m];
      x[i] = sum / L[i][i];
    }
    return true;
  }

  T mass(int j) const { return mass_[j]; }
  const T* com(int j) const { return com_[j]; }
  const T* inertia(int j) const { return inertia_[j]; }
  T armature(int j) const { return armature_[j]; }

 private:
  static void Cross(const T a[3], const T b[3], T out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
  }
  // out = (j-1)R(j) v and its transpose, with R = RotX(alpha_j) RotZ(q_j) (eq. 1) written
  // out for the three twists of Table 1 (checked against the full matrix in the tests).
  static void Rot(int j, T s, T c, const T v[3], T out[3]) {
    out[0] = c * v[0] - s * v[1];
    const T y = s * v[0] + c * v[1];
    switch (kTwist[j]) {
      case Twist::kZero: out[1] = y; out[2] = v[2]; break;
      case Twist::kMinus90: out[1] = v[2]; out[2] = -y; break;
      case Twist::kPlus90: out[1] = -v[2]; out[2] = y; break;
    }
  }
  static void RotT(int j, T s, T c, const T v[3], T out[3]) {
    T v1 = v[1];
    T v2 = v[2];
    switch (kTwist[j]) {
      case Twist::kZero: break;
      case Twist::kMinus90: v1 = -v[2]; v2 = v[1]; break;   // RotX(-90)' v = (v0, -v2, v1)
      case Twist::kPlus90: v1 = v[2]; v2 = -v[1]; break;    // RotX(+90)' v = (v0, v2, -v1)
    }
    out[0] = c * v[0] + s * v1;
    out[1] = -s * v[0] + c * v1;
    out[2] = v2;
  }
  // I = [xx xy xz; xy yy yz; xz yz zz] stored as xx yy zz xy xz yz.
  static void MulInertia(const T I[6], const T v[3], T out[3]) {
    out[0] = I[0] * v[0] + I[3] * v[1] + I[4] * v[2];
    out[1] = I[3] * v[0] + I[1] * v[1] + I[5] * v[2];
    out[2] = I[4] * v[0] + I[5] * v[1] + I[2] * v[2];
  }

  T mass_[kDof];
  T com_[kDof][3];
  T inertia_[kDof][6];
  T armature_[kDof];
};

}  // namespace giru
