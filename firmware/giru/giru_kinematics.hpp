#pragma once
// GIRU geometric models, templated on the scalar so the tests run them in double and the
// controller in float.  Paper: giru-haptic-interface.md (Table 1, eq. 1-3).
#include <cmath>
#include <limits>

#include "firmware/giru/giru_params.hpp"

namespace giru {

template <typename T>
struct Frame {
  T R[3][3];  // orientation of the frame in the base frame 0
  T p[3];     // m, origin in frame 0
};

// Sine/cosine of the joint angles, computed once per period and shared by the models.
template <typename T>
struct JointTrig {
  T s[kDof];
  T c[kDof];
};

template <typename T>
inline void ComputeTrig(const T q[kDof], JointTrig<T>* t) {
  for (int j = 0; j < kDof; ++j) {
    t->s[j] = std::sin(q[j]);
    t->c[j] = std::cos(q[j]);
  }
}

// Rotation and origin of frame j (0-based row of Table 1) in frame j-1, paper eq. 1:
// T = RotX(alpha) TransX(d) RotZ(theta) TransZ(r), all d_j = 0.
template <typename T>
inline void DhLink(int j, T s_theta, T c_theta, T R[3][3], T p[3]) {
  const T sa = Tables<T>::sin_alpha[j];
  const T ca = Tables<T>::cos_alpha[j];
  const T r = Tables<T>::r[j];
  R[0][0] = c_theta;      R[0][1] = -s_theta;     R[0][2] = T(0);
  R[1][0] = ca * s_theta; R[1][1] = ca * c_theta; R[1][2] = -sa;
  R[2][0] = sa * s_theta; R[2][1] = sa * c_theta; R[2][2] = ca;
  p[0] = T(0);
  p[1] = -r * sa;
  p[2] = r * ca;
}

// out = a * b for frames (a in 0, b in a).
template <typename T>
inline void Compose(const Frame<T>& a, const T Rb[3][3], const T pb[3], Frame<T>* out) {
  Frame<T> r;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      r.R[i][k] = a.R[i][0] * Rb[0][k] + a.R[i][1] * Rb[1][k] + a.R[i][2] * Rb[2][k];
    }
    r.p[i] = a.R[i][0] * pb[0] + a.R[i][1] * pb[1] + a.R[i][2] * pb[2] + a.p[i];
  }
  *out = r;
}

// Frames 1..4 of the chain (frames[j] = 0T(j+1)) and the tool frame 5 (eq. 2: U0 = 0T5).
template <typename T>
inline void ForwardChain(const JointTrig<T>& t, Frame<T> frames[kDof], Frame<T>* tool) {
  Frame<T> cur;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) cur.R[i][k] = (i == k) ? T(1) : T(0);
    cur.p[i] = T(0);
  }
  for (int j = 0; j < kDof; ++j) {
    T R[3][3];
    T p[3];
    DhLink(j, t.s[j], t.c[j], R, p);
    Compose(cur, R, p, &cur);
    frames[j] = cur;
  }
  // Row 5 of Table 1: fixed frame, alpha = 0, theta = 0, r = R5.
  const T I3[3][3] = {{T(1), T(0), T(0)}, {T(0), T(1), T(0)}, {T(0), T(0), T(1)}};
  const T p5[3] = {T(0), T(0), static_cast<T>(kR5)};
  Compose(cur, I3, p5, tool);
}

// Direct geometric model (MGD), paper eq. 2, evaluated from the table.
template <typename T>
inline Frame<T> ForwardGeometric(const T q[kDof]) {
  JointTrig<T> t;
  ComputeTrig(q, &t);
  Frame<T> frames[kDof];
  Frame<T> tool;
  ForwardChain(t, frames, &tool);
  return tool;
}

// End-effector position in closed form, the last column of eq. 2 (which is printed
// correctly): px = C1C2S3R5 - S1(C3R5+R2), py = S1C2S3R5 + C1(C3R5+R2), pz = -S2S3R5.
template <typename T>
inline void PositionFromTrig(const T s[3], const T c[3], T p[3]) {
  const T R2 = static_cast<T>(kR2);
  const T R5 = static_cast<T>(kR5);
  const T a = c[1] * s[2] * R5;    // along x1
  const T b = c[2] * R5 + R2;      // along y1
  p[0] = c[0] * a - s[0] * b;
  p[1] = s[0] * a + c[0] * b;
  p[2] = -s[1] * s[2] * R5;
}

template <typename T>
inline void Position(const T q[3], T p[3]) {
  const T s[3] = {std::sin(q[0]), std::sin(q[1]), std::sin(q[2])};
  const T c[3] = {std::cos(q[0]), std::cos(q[1]), std::cos(q[2])};
  PositionFromTrig(s, c, p);
}

// ---------------------------------------------------------------------------------------
// Inverse geometric model (MGI) for the position (q1, q2, q3), Paul's method.
//
// The printed eq. 3 has typos; derived here from Table 1.  Premultiplying the position
// column of U0 by 1T0 (i.e. rotating p by -q1) isolates the joints after q1:
//   (a)  C1 px + S1 py =  C2 S3 R5
//   (b) -S1 px + C1 py =  C3 R5 + R2
//   (c)            pz  = -S2 S3 R5
// Squaring and adding (a), (b), (c) removes q1 and q2:
//   |p|^2 = R5^2 + R2^2 + 2 R2 R5 C3,  hence from (b)
//   -S1 px + C1 py = w,  w = (|p|^2 + R2^2 - R5^2) / (2 R2)      (the paper's a S1 + b C1 = c)
// which is Paul's "type 2" equation X S1 + Y C1 = Z with X = -px, Y = py, Z = w:
//   S1 = (X Z + e Y sqrt(X^2+Y^2-Z^2)) / (X^2+Y^2),  C1 = (Y Z - e X sqrt(...)) / (X^2+Y^2),
//   e = +-1; no real q1 (unreachable) if X^2 + Y^2 < Z^2.
// Then C3 = (w - R2) / R5 from (b), and with u = C1 px + S1 py, (a) and (c) give
//   S3 R5 = s sqrt(u^2 + pz^2), s = +-1;  q3 = atan2(S3, C3);  q2 = atan2(-s pz, s u).
// Four solutions in general (e, s); S3 = 0 (arm stretched or folded) leaves q2 free.
// q4 does not move the end-effector point (it lies on the z4 axis).
// Against the printed eq. 3: its q1 is garbled (the type-2 solution above is what it
// tries to say, with a = 2 px R2, b = -2 py R2, c = R5^2 - |p|^2 - R2^2); its q2 and q3
// agree with ours on the s = +1 branch; its q4 (orientation, not used here) lacks the '+'
// in C1 px + S1 py.
// ---------------------------------------------------------------------------------------
enum class IkStatus : unsigned char {
  kOk = 0,
  kUnreachable = 1,     // X^2 + Y^2 < Z^2: outside the workspace
  kNotFinite = 2,       // NaN / inf target
  kJointLimits = 3,     // reachable, but every solution violates the soft joint limits
};

template <typename T>
struct IkSolutions {
  int count = 0;
  T q[4][3] = {};
  bool singular = false;  // S3 ~ 0: q2 undetermined, set to 0
};

template <typename T>
inline IkStatus InverseGeometric(const T p[3], IkSolutions<T>* out) {
  out->count = 0;
  out->singular = false;
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
    return IkStatus::kNotFinite;
  }
  const T R2 = static_cast<T>(kR2);
  const T R5 = static_cast<T>(kR5);
  const T px = p[0];
  const T py = p[1];
  const T pz = p[2];
  const T norm2 = px * px + py * py + pz * pz;
  const T w = (norm2 + R2 * R2 - R5 * R5) / (T(2) * R2);
  const T X = -px;
  const T Y = py;
  const T Z = w;
  const T xy2 = X * X + Y * Y;
  T disc = xy2 - Z * Z;
  // Round-off at the boundary of the workspace: accept a few ulps below zero.
  const T tol = T(64) * std::numeric_limits<T>::epsilon() * (xy2 + Z * Z);
  // px = py = 0 is reported unreachable too: on z0 only |p| = sqrt(R5^2 - R2^2) can be
  // reached, with q1 free (a measure-zero set the arm must not be steered through).
  if (xy2 <= tol || disc < -tol) return IkStatus::kUnreachable;
  if (disc < T(0)) disc = T(0);
  const T root = std::sqrt(disc);
  T c3 = (w - R2) / R5;
  if (c3 > T(1)) c3 = T(1);
  if (c3 < T(-1)) c3 = T(-1);
  // S3 R5 = sqrt(u^2 + pz^2) = sqrt(|p|^2 - w^2), the same for both q1 branches.
  T s3sq = norm2 - w * w;
  if (s3sq < T(0)) s3sq = T(0);
  const T s3r5 = std::sqrt(s3sq);
  const T q3 = std::atan2(s3r5 / R5, c3);
  for (int e = 0; e < 2; ++e) {
    const T sign_e = (e == 0) ? T(1) : T(-1);
    const T s1 = (X * Z + sign_e * Y * root) / xy2;
    const T c1 = (Y * Z - sign_e * X * root) / xy2;
    const T q1 = std::atan2(s1, c1);
    const T u = c1 * px + s1 * py;
    T q2 = T(0);
    if (s3r5 > T(64) * std::numeric_limits<T>::epsilon() * R5) {
      q2 = std::atan2(-pz, u);
    } else {
      out->singular = true;
    }
    // s = +1 and s = -1: (q2, q3) and (q2 + pi, -q3).
    out->q[out->count][0] = q1;
    out->q[out->count][1] = q2;
    out->q[out->count][2] = q3;
    ++out->count;
    const T pi = static_cast<T>(kPi);
    out->q[out->count][0] = q1;
    out->q[out->count][1] = (q2 > T(0)) ? q2 - pi : q2 + pi;
    out->q[out->count][2] = -q3;
    ++out->count;
  }
  return IkStatus::kOk;
}

// The cheap half of InverseGeometric: whether p is reachable, and whether the elbow can take
// it inside its soft limits, without the atan2s.  q3 is fixed by |p| alone (C3 = (w - R2)/R5,
// from |p|^2 = R5^2 + R2^2 + 2 R2 R5 C3 above), so its limits are a range of C3; q1 and q2
// depend on the direction and are left to the full model.  kOk, kUnreachable, kNotFinite or
// kJointLimits, as InverseGeometric + NearestSolution would say for q3.
template <typename T>
inline IkStatus ReachableWithinElbowLimits(const T p[3]) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
    return IkStatus::kNotFinite;
  }
  const T R2 = static_cast<T>(kR2);
  const T R5 = static_cast<T>(kR5);
  const T norm2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
  const T w = (norm2 + R2 * R2 - R5 * R5) / (T(2) * R2);
  const T xy2 = p[0] * p[0] + p[1] * p[1];
  const T tol = T(64) * std::numeric_limits<T>::epsilon() * (xy2 + w * w);
  if (xy2 <= tol || xy2 - w * w < -tol) return IkStatus::kUnreachable;
  const T c3 = (w - R2) / R5;
  // q3 in [min, max] within (0, pi): C3 in [cos max, cos min] (cos decreasing there).
  if (c3 > Tables<T>::elbow_cos_at_min || c3 < Tables<T>::elbow_cos_at_max) return IkStatus::kJointLimits;
  return IkStatus::kOk;
}

// Wraps an angle difference into (-pi, pi], in bounded time for every input.  |a| <= 3 pi (every
// difference of two joint angles the controller makes) takes one exact +-2 pi step (Sterbenz:
// the operands are within a factor 2), as the loop this replaces did, so the 1 kHz path costs
// the same; anything else goes through fmod, which is exact, where a subtract-2-pi loop would
// run ~1e307 times on 1e308 and forever on infinity.  NaN and +-inf give NaN, which the
// callers' range checks then refuse.
template <typename T>
inline T WrapAngle(T a) {
  const T pi = static_cast<T>(kPi);
  const T two_pi = static_cast<T>(2.0 * kPi);
  T r = a;
  if (!(std::fabs(a) <= static_cast<T>(3.0 * kPi))) r = std::fmod(a, two_pi);  // in (-2 pi, 2 pi)
  if (r > pi) {
    r -= two_pi;
  } else if (r <= -pi) {
    r += two_pi;
  }
  return r;
}

// Picks the solution nearest (sum of squared wrapped joint differences) to q_ref, each
// joint unwrapped next to q_ref so the setpoint never jumps by 2 pi.  With
// respect_limits, solutions outside the soft joint limits are skipped.  Returns the index
// chosen, or -1 if none qualifies.
template <typename T>
inline int NearestSolution(const IkSolutions<T>& s, const T q_ref[3], bool respect_limits,
                           T q_out[3]) {
  int best = -1;
  T best_d = T(0);
  T best_q[3] = {T(0), T(0), T(0)};
  for (int i = 0; i < s.count; ++i) {
    T cand[3];
    T d = T(0);
    bool ok = true;
    for (int j = 0; j < 3; ++j) {
      const T delta = WrapAngle(s.q[i][j] - q_ref[j]);
      cand[j] = q_ref[j] + delta;
      d += delta * delta;
      if (respect_limits &&
          (cand[j] < Tables<T>::joint_min[j] || cand[j] > Tables<T>::joint_max[j])) {
        ok = false;
      }
    }
    if (ok && (best < 0 || d < best_d)) {
      best = i;
      best_d = d;
      for (int j = 0; j < 3; ++j) best_q[j] = cand[j];
    }
  }
  if (best >= 0) {
    for (int j = 0; j < 3; ++j) q_out[j] = best_q[j];
  }
  return best;
}

}  // namespace giru
