#pragma once
// Differential inverse kinematics of the PA10-7C (paper section 3.1-3.3):
//   qdot = J# pdot + qdot_ker                                    (eq. 21/22)
//   J#   = sum_i s_i/(s_i^2 + w_i) v_i u_i^T                       (eq. 13/14)
//   w_i  = k_s (1 - s_i/s_max)^(2r)                               (eq. 15)
//   k_s  = k0   or   k_s,i = alpha (s_max/s_min)(s_max - s_i)      (eq. 16)
//   qdot_ker = V (I - S^+ S) V^T (-grad Gamma_tot(q))              (eq. 17/18)
// Fixed-size, allocation-free; float on the target.  The plain pseudoinverse (eq. 3) and the
// constant-lambda DLS (eq. 4) are the same code with other w_i, for the comparison.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "firmware/pa10/decomposition.hpp"
#include "firmware/pa10/kinematics.hpp"
#include "firmware/pa10/potential.hpp"

namespace pa10 {

enum class Solver : uint8_t {
  kAdaptiveDls = 0,    // the paper's method (eq. 13-16)
  kPseudoinverse = 1,  // eq. 3 (w_i = 0, ranked singular values only)
  kConstantDls = 2,    // eq. 4 (w_i = lambda for every i)
};

enum class ScaleLaw : uint8_t {
  kConstant = 0,         // eq. 16, first line: k_s = k0
  kConditionScaled = 1,  // eq. 16, second line: k_s,i = alpha * kappa * (s_max - s_i)
};

template <typename T>
struct IkConfig {
  Solver solver = Solver::kAdaptiveDls;
  ScaleLaw scale_law = ScaleLaw::kConstant;
  T k0 = T(0.02);        // eq. 16 k_s = k0 (units of s^2: the Jacobian mixes m and rad)
  T alpha = T(0.002);    // eq. 16 second law
  T lambda = T(0.02);    // constant-lambda DLS (comparison only)
  // Rank threshold: s_i counts as non-zero when s_i > rank_tol * s_max.  1e-3 sits above the
  // float resolution of s_i from J^T J (about sqrt(eps_float) * s_max = 3.5e-4 s_max).
  T rank_tol = T(1e-3);
  bool null_space = true;
  PotentialConfig<T> potential[kJoints];
  EigenConfig<T> eigen;
};

template <typename T>
struct IkState {
  EigenState<T> eigen;
};

template <typename T>
struct IkResult {
  JointVec<T> qdot = JointVec<T>::Zero();     // rad/s, primary + null-space
  JointVec<T> primary = JointVec<T>::Zero();  // J# pdot
  JointVec<T> null = JointVec<T>::Zero();     // qdot_ker
  T sigma[kTask] = {};
  T w[kTask] = {};
  int rank = 0;
  int sweeps = 0;
  T manipulability = T(0);      // eq. 24 as the product of the s_i
  T condition = T(0);           // eq. 25 (inf if s_min == 0)
};

// Default secondary task: sinc potentials on q4 (elbow) and q6 (wrist), maxima at 0 and
// minima at +-pi/2 (paper Fig. 3), and a q^8 joint-limit term on every joint, normalised
// so that it reaches k0 at the joint limit.
template <typename T>
void DefaultPotentials(IkConfig<T>* c, T k_sinc = T(1.0), T k_limit = T(1.0)) {
  for (int i = 0; i < kJoints; ++i) {
    PotentialConfig<T>& p = c->potential[i];
    const T lim = JointLimit<T>(i);
    p.z = 4;
    const T ql8 = IntPow(lim, 2 * p.z);
    p.k0 = k_limit;
    p.beta = T(1) / ql8;
    p.gamma = T(0);
    if (i == 3 || i == 5) {
      p.k0 = k_sinc;
      p.gamma = static_cast<T>(kSincFirstMinimum / 1.5707963267948966);
      p.beta = (k_limit / k_sinc) / ql8;
    }
  }
}

// eq. 15 shape factor (1 - s/s_max)^(2r), with the eq. 16 scale.
template <typename T>
T AdaptiveDamping(const IkConfig<T>& c, T s, T s_max, T s_min, int r) {
  const T ratio = s_max > T(0) ? s / s_max : T(0);
  const T shape = IntPow(T(1) - ratio, 2 * r);
  T ks = c.k0;
  if (c.scale_law == ScaleLaw::kConditionScaled) ks = c.alpha * (s_max / s_min) * (s_max - s);
  return ks * shape;
}

// Computes the weights w_i and the rank of one singular system.
template <typename T>
void Damping(const IkConfig<T>& c, const SingularSystem<T>& ss, IkResult<T>* out) {
  const T s_max = ss.sigma[0];
  int r = 0;
  for (int i = 0; i < kTask; ++i) {
    if (ss.sigma[i] > c.rank_tol * s_max) ++r;
  }
  out->rank = r;
  // s_min for eq. 16 and eq. 25: floored at the rank threshold so kappa <= 1/rank_tol.
  T s_min = ss.sigma[kTask - 1];
  const T floor_s = c.rank_tol * s_max;
  if (s_min < floor_s) s_min = floor_s;
  out->condition = ConditionNumber(ss.sigma[0], ss.sigma[kTask - 1]);
  T psi = T(1);
  for (int i = 0; i < kTask; ++i) {
    out->sigma[i] = ss.sigma[i];
    psi *= ss.sigma[i];
    switch (c.solver) {
      case Solver::kAdaptiveDls:
        out->w[i] = s_min > T(0) ? AdaptiveDamping(c, ss.sigma[i], s_max, s_min, r) : c.k0;
        break;
      case Solver::kPseudoinverse:
        out->w[i] = T(0);
        break;
      case Solver::kConstantDls:
        out->w[i] = c.lambda;
        break;
    }
  }
  out->manipulability = psi;
}

// One IK step from measured joints q and the Cartesian velocity pdot (flange twist, base frame).
template <typename T>
void IkStep(const IkConfig<T>& c, IkState<T>* st, const JointVec<T>& q, const Twist<T>& pdot,
            IkResult<T>* out, Jacobian<T>* J_out = nullptr) {
  Frames<T> f;
  ComputeFrames(q, &f);
  Jacobian<T> J;
  GeometricJacobian(f, &J);
  if (J_out != nullptr) *J_out = J;
  SingularSystem<T> ss;
  DecomposeJacobian(c.eigen, &st->eigen, J, &ss);
  out->sweeps = ss.sweeps;
  Damping(c, ss, out);

  // Primary task, eq. 14 through v_i v_i^T J^T (see decomposition.hpp): continuous in s_i.
  const JointVec<T> g = J.transpose() * pdot;
  JointVec<T> qp = JointVec<T>::Zero();
  for (int i = 0; i < kTask; ++i) {
    const T den = ss.lambda(i) + out->w[i];
    if (c.solver == Solver::kPseudoinverse && i >= out->rank) continue;
    if (!(den > T(0))) continue;
    qp += (ss.V.col(i).dot(g) / den) * ss.V.col(i);
  }
  out->primary = qp;

  // Secondary task, eq. 17/18 with H = -grad Gamma_tot (eq. 19/22).
  JointVec<T> qn = JointVec<T>::Zero();
  if (c.null_space) {
    JointVec<T> H;
    for (int i = 0; i < kJoints; ++i) H(i) = -PotentialGradient(c.potential[i], q(i));
    // V (I - S^+ S) V^T H: the columns beyond the rank span the kernel of J.
    for (int i = out->rank; i < kJoints; ++i) qn += ss.V.col(i).dot(H) * ss.V.col(i);
  }
  out->null = qn;
  out->qdot = qp + qn;
}

}  // namespace pa10
