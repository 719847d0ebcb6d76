#pragma once
// Differential inverse kinematics of the PA10-7C (paper section 3.1-3.3):
//   qdot = J# pdot + qdot_ker                                    (eq. 21/22)
//   J#   = sum_i s_i/(s_i^2 + w_i) v_i u_i^T                       (eq. 13/14)
//   w_i  = k_s (1 - s_i/s_max)^(2r)                               (eq. 15)
//   k_s  = k0   or   k_s,i = alpha (s_max/s_min)(s_max - s_i)      (eq. 16)
//   qdot_ker = V (I - S^+ S) V^T (-grad Gamma_tot(q))              (eq. 17/18)
// Fixed-size, allocation-free; float on the target.  The plain pseudoinverse (eq. 3) and the
// constant-lambda DLS (eq. 4) are the same code with other w_i, for the comparison.
//
// Task weighting (ours, not in the paper): J mixes m/rad (linear rows) and rad/rad (angular
// rows), so its singular values, and the damping of eq. 15 that acts on them, depend on the
// unit of length.  Everything above is evaluated on the weighted task  Jw = W J, pw = W pdot,
// W = diag(1/L, 1/L, 1/L, 1, 1, 1), L = task_length (a characteristic length of the arm:
// 0.4 m maximises the median s_min/s_max over the workspace).  W is invertible, so Jw qdot =
// pw is the same task and ker(Jw) = ker(J); only the damping sees the weighting.
//
// Task priority: the secondary velocity is projected on the exact kernel of J (the columns of V
// beyond the 6 task rows), never on damped or below-threshold directions, so J qdot_ker = 0 for
// any damping: the secondary task cannot leak into the primary (a damped I - J# J would).
// The kernel is one-dimensional, so the secondary is one rate alpha along its unit vector:
// eq. 17/18 gives alpha = v7 . H; with BarrierConfig enabled (ours) alpha is then clamped by
// control-barrier bounds on q6 and on the joint limits (BarrierRate).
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

// Barriers on the self-motion (ours, docs/pa10.md "Barriers on the arm angle"): the rate along
// the exact kernel is the eq. 17/18 gradient rate, clamped so that every bound h >= 0 obeys
// hdot >= -h / horizon_s (a control barrier function): the bound is approached no faster than
// exponentially, so it is never crossed while the self-motion can act on it, and the motion starts
// as soon as the current rate would reach the bound within horizon_s (the look-ahead).
template <typename T>
struct BarrierConfig {
  bool enabled = false;          // false: eq. 17/18 alone (the paper)
  T horizon_s = T(0.25);         // s (docs/pa10.md: 0.1-0.25 s kept the most sweep cases)
  // |q_i| >= floor_i (0: none): q6, the wrist alignment the paper's sinc guards and the
  // self-motion can move (q4 is not listed: the self-motion keeps the elbow angle; a floor on q2,
  // the shoulder alignment, was tried at 0.1-0.2 rad and lost 8-11 sweep cases).
  T floor_rad[kJoints] = {T(0), T(0), T(0), T(0), T(0), T(0.30), T(0)};
  T limit_margin_rad = T(0.05);  // |q_i| <= limit_i - margin on every joint (the controller stops at 0.02)
  // |alpha v_i| <= speed_fraction * speed limit_i: a bound that needs more is given up (conflict)
  // rather than asking the speed scaling to slow the primary down.
  T speed_fraction = T(0.5);
  T max_speed = T(0.5);  // rad/s, and at most this on any joint (a fast self-motion costs tracking)
};

template <typename T>
struct IkConfig {
  Solver solver = Solver::kAdaptiveDls;
  ScaleLaw scale_law = ScaleLaw::kConstant;
  T k0 = T(0.02);        // eq. 16 k_s = k0 (units of the weighted s^2)
  // eq. 16 second law, made scale-free: k_s,i = alpha kappa (1 - s_i/s_max) s_max^2, so
  // w_i / s_max^2 depends only on the ratios s_i/s_max (the same damping in any unit).
  T alpha = T(3e-5);
  T task_length = T(0.4);  // m, L of the task weighting W (see the header comment)
  // Demand factor (ours, adaptive solver only): the eq. 15 weight of direction i is applied
  // in the proportion d_i = x^2/(1 + x^2), x = |u_i^T pw| / (s_i demand_speed), i.e. by how much
  // the undamped joint speed along v_i would exceed demand_speed.  A weak direction the task
  // does not ask much of is not damped (exact tracking near, not at, a singularity); at a
  // singularity that the task pushes into, x -> inf and eq. 15 acts in full.
  T demand_speed = T(2.0);  // rad/s; 0 turns the demand factor off (eq. 15 as printed)
  T lambda = T(0.02);    // constant-lambda DLS (comparison only)
  // Rank threshold: s_i counts as non-zero when s_i > rank_tol * s_max.  1e-3 sits above the
  // float resolution of s_i from J^T J (about sqrt(eps_float) * s_max = 3.5e-4 s_max).
  T rank_tol = T(1e-3);
  bool null_space = true;
  BarrierConfig<T> barrier;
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
  JointVec<T> null = JointVec<T>::Zero();     // qdot_ker = alpha * kernel
  JointVec<T> kernel = JointVec<T>::Zero();   // unit vector of ker(J) (7th column of V; its sign is arbitrary)
  T alpha_gradient = T(0);  // eq. 17/18 rate along kernel: kernel . (-grad Gamma)
  T alpha = T(0);           // the rate used (alpha_gradient within the barriers)
  bool barrier_conflict = false;  // a floor gave way to a joint limit (or two bounds disagree)
  T sigma[kTask] = {};      // singular values of the weighted Jacobian W J
  T w[kTask] = {};          // eq. 15/16 weights
  T w_applied[kTask] = {};  // what the primary used: w_i times the demand factor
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
  if (c.scale_law == ScaleLaw::kConditionScaled) ks = c.alpha * (s_max / s_min) * (T(1) - ratio) * s_max * s_max;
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

// Interval of kernel rates alpha with a * alpha >= b (one barrier constraint).
template <typename T>
void BarrierBound(T a, T b, T* lo, T* hi) {
  if (a > T(1e-6)) {
    *lo = std::fmax(*lo, b / a);
  } else if (a < T(-1e-6)) {
    *hi = std::fmin(*hi, b / a);
  }
  // |a| ~ 0: the self-motion does not move this joint; nothing it can do.
}

// Barrier-clamped kernel rate (BarrierConfig).  Joint i moves at qp_i + alpha v_i; with
// s = sign(q_i):  floor h = s q_i - floor,           hdot = s (qp_i + alpha v_i)
//                 limit h = limit_i - margin - s q_i, hdot = -s (qp_i + alpha v_i)
// and hdot >= -h/T is linear in alpha: each bound is an interval of alpha.  The joint limits
// always hold (a limit the self-motion does not avoid is one the primary runs into); the floors
// are scaled by floor_scale in [0, 1] (the controller's task priority: 0 = they yield) and hold
// where they agree with the limits, else conflict is set.  alpha_pref is clamped into the result.
template <typename T>
T BarrierRate(const IkConfig<T>& c, const JointVec<T>& q, const JointVec<T>& qp, const JointVec<T>& v, T alpha_pref,
              T floor_scale, bool* conflict) {
  const T inf = T(1e30);
  const T rate = T(1) / c.barrier.horizon_s;
  // The speed cap first: no bound may ask for more than a_max.
  T a_max = inf;
  for (int i = 0; i < kJoints; ++i) {
    const T vi = std::fabs(v(i));
    const T lim = std::fmin(c.barrier.speed_fraction * SpeedLimit<T>(i), c.barrier.max_speed);
    if (vi * a_max > lim) a_max = lim / vi;
  }
  T lo_l = -inf, hi_l = inf, lo_f = -inf, hi_f = inf;
  for (int i = 0; i < kJoints; ++i) {
    const T s = q(i) < T(0) ? T(-1) : T(1);
    const T h_lim = JointLimit<T>(i) - c.barrier.limit_margin_rad - s * q(i);
    BarrierBound(-s * v(i), -rate * h_lim + s * qp(i), &lo_l, &hi_l);
    if (c.barrier.floor_rad[i] > T(0)) {
      const T h_floor = s * q(i) - c.barrier.floor_rad[i];
      BarrierBound(s * v(i), -rate * h_floor - s * qp(i), &lo_f, &hi_f);
    }
  }
  // A limit beyond the cap is held as far as the cap allows, and is a conflict.
  *conflict = lo_l > a_max || hi_l < -a_max;
  lo_l = std::fmin(lo_l, a_max);
  hi_l = std::fmax(hi_l, -a_max);
  if (lo_l > hi_l) {  // two limits pull apart: split the difference
    *conflict = true;
    return T(0.5) * (lo_l + hi_l);
  }
  T lo = lo_l, hi = hi_l;
  if (floor_scale > T(0)) {
    // The floors, scaled towards 0 by the task priority, where they agree with the limits (and
    // the cap); where they do not, the end of the limits' interval nearest them (as much floor
    // as the limits allow) and a conflict.
    const T lf = floor_scale * lo_f;
    const T hf = floor_scale * hi_f;
    if (lf > hf) {
      *conflict = true;  // two floors disagree: the limits alone
    } else if (hf < lo) {
      *conflict = true;
      hi = lo;
    } else if (lf > hi) {
      *conflict = true;
      lo = hi;
    } else {
      lo = std::fmax(lo, lf);
      hi = std::fmin(hi, hf);
    }
  }
  if (lo > a_max || hi < -a_max) *conflict = true;  // a floor beyond the cap: the cap
  lo = std::fmin(std::fmax(lo, -a_max), a_max);
  hi = std::fmin(std::fmax(hi, -a_max), a_max);
  return std::fmin(std::fmax(alpha_pref, lo), hi);
}

// One IK step from measured joints q and the Cartesian velocity pdot (flange twist, base frame).
// J_out (optional) receives the unweighted geometric Jacobian.
template <typename T>
void IkStep(const IkConfig<T>& c, IkState<T>* st, const JointVec<T>& q, const Twist<T>& pdot,
            IkResult<T>* out, Jacobian<T>* J_out = nullptr) {
  Frames<T> f;
  ComputeFrames(q, &f);
  Jacobian<T> J;
  GeometricJacobian(f, &J);
  if (J_out != nullptr) *J_out = J;
  // Weighted task Jw = W J, pw = W pdot (header comment).
  const T inv_l = T(1) / c.task_length;
  J.template topRows<3>() *= inv_l;
  Twist<T> pw = pdot;
  pw.template head<3>() *= inv_l;
  SingularSystem<T> ss;
  DecomposeJacobian(c.eigen, &st->eigen, J, &ss);
  out->sweeps = ss.sweeps;
  Damping(c, ss, out);

  // Primary task, eq. 14 through v_i v_i^T J^T (see decomposition.hpp): continuous in s_i.
  const JointVec<T> g = J.transpose() * pw;
  JointVec<T> qp = JointVec<T>::Zero();
  for (int i = 0; i < kTask; ++i) {
    const T a = ss.V.col(i).dot(g);  // = s_i u_i^T pw
    T wi = out->w[i];
    if (c.solver == Solver::kAdaptiveDls && c.demand_speed > T(0)) {
      // d_i = x^2/(1+x^2) with x = |a| / (s_i^2 demand_speed): written without dividing by s_i.
      const T a2 = a * a;
      const T s4 = ss.lambda(i) * ss.lambda(i) * c.demand_speed * c.demand_speed;
      wi = a2 + s4 > T(0) ? wi * (a2 / (a2 + s4)) : T(0);
    }
    out->w_applied[i] = wi;
    const T den = ss.lambda(i) + wi;
    if (c.solver == Solver::kPseudoinverse && i >= out->rank) continue;
    if (!(den > T(0))) continue;
    qp += (a / den) * ss.V.col(i);
  }
  out->primary = qp;

  // Secondary task, eq. 17/18 with H = -grad Gamma_tot (eq. 19/22), on the exact kernel only:
  // the 7th column of V (J v_7 = 0 whatever the rank or the damping).  The paper's ranked
  // projector would also use below-threshold directions, which move the flange by s_i |H|.
  const JointVec<T> v = ss.V.col(kTask);
  out->kernel = v;
  out->alpha_gradient = T(0);
  out->alpha = T(0);
  out->barrier_conflict = false;
  if (c.null_space) {
    JointVec<T> H;
    for (int i = 0; i < kJoints; ++i) H(i) = -PotentialGradient(c.potential[i], q(i));
    out->alpha_gradient = v.dot(H);
    out->alpha = out->alpha_gradient;
    if (c.barrier.enabled) out->alpha = BarrierRate(c, q, qp, v, out->alpha_gradient, T(1), &out->barrier_conflict);
  }
  const JointVec<T> qn = out->alpha * v;
  out->null = qn;
  out->qdot = qp + qn;
}

}  // namespace pa10
