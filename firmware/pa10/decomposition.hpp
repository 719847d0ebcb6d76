#pragma once
// Singular system of the 6x7 Jacobian through the eigen-decomposition of the 7x7 J^T J by
// cyclic Jacobi rotations (paper App. A, eq. 23: J = U [S 0] V^T, so J^T J = V diag(s^2) V^T).
//
// Why J^T J and not a JacobiSVD of J: the SR-inverse (eq. 14) and the null-space projector
// (eq. 18) only need V and the s_i:  s_i/(s_i^2+w_i) v_i u_i^T = 1/(s_i^2+w_i) v_i v_i^T J^T
// (because J v_i = s_i u_i), and I - J^+ J = sum over the non-ranked v_i v_i^T.  So U is never
// formed and nothing is divided by a small s_i.
//
// Warm start: J changes little between control periods, so V of the previous period nearly
// diagonalises this period's J^T J; Jacobi sweeps then start from B = V^T (J^T J) V, whose
// off-diagonal part is already small, and usually one sweep suffices.  The result is the same
// decomposition as a cold start (tested: same eigenvalues, same J#, same projector).
#include <Eigen/Core>
#include <cmath>

#include "firmware/pa10/kinematics.hpp"

namespace pa10 {

template <typename T>
using Mat7 = Eigen::Matrix<T, kJoints, kJoints>;

template <typename T>
struct EigenConfig {
  // Sweeps stop once sum_{p<q} B_pq^2 <= tol^2 * sum_p B_pp^2.
  T tol = static_cast<T>(sizeof(T) == sizeof(float) ? 2e-7 : 1e-9);
  int max_sweeps = 12;
  bool warm_start = true;
  // A warm V is re-orthonormalised every this many calls (rounding drift is ~eps per call,
  // so the period only needs to keep it far below the tolerance).
  int reorthonormalise_every = 32;
};

template <typename T>
struct EigenState {
  Mat7<T> V = Mat7<T>::Identity();  // previous period's eigenvectors (columns)
  bool valid = false;               // false: next decomposition starts cold
  int calls = 0;
};

template <typename T>
struct SingularSystem {
  Eigen::Matrix<T, kJoints, 1> lambda;  // eigenvalues of J^T J, descending, >= 0
  Mat7<T> V;                            // matching eigenvectors (columns)
  T sigma[kTask];                       // singular values of J, descending
  int sweeps = 0;                       // Jacobi sweeps this call (for the budget)
};

// Re-orthonormalises the columns of V (modified Gram-Schmidt): a warm-started V is a product
// of thousands of rotations, and float rounding would otherwise drift it off orthogonality.
template <typename T>
void Orthonormalise(Mat7<T>* V) {
  for (int j = 0; j < kJoints; ++j) {
    for (int k = 0; k < j; ++k) {
      const T d = V->col(k).dot(V->col(j));
      V->col(j) -= d * V->col(k);
    }
    const T n = V->col(j).norm();
    if (n > T(0)) V->col(j) /= n;
  }
}

// Cyclic Jacobi on the symmetric B (= V^T A V for the V given); V accumulates the rotations.
// Results sorted into out; st keeps V for the next call.
template <typename T>
void JacobiSweeps(const EigenConfig<T>& cfg, EigenState<T>* st, Mat7<T> B, SingularSystem<T>* out) {
  Mat7<T>& V = out->V;
  const T tiny = static_cast<T>(sizeof(T) == sizeof(float) ? 1e-30 : 1e-200);
  int sweep = 0;
  for (; sweep < cfg.max_sweeps; ++sweep) {
    T off = T(0);
    T diag = T(0);
    for (int p = 0; p < kJoints; ++p) {
      diag += B(p, p) * B(p, p);
      for (int q = p + 1; q < kJoints; ++q) off += B(p, q) * B(p, q);
    }
    const T target = cfg.tol * cfg.tol * diag;
    if (off <= target || off <= tiny) break;
    // Elements this small could all stay and still meet the target: skip their rotations.
    const T skip = target / T(21);
    for (int p = 0; p < kJoints - 1; ++p) {
      for (int q = p + 1; q < kJoints; ++q) {
        const T apq = B(p, q);
        if (apq * apq <= skip || std::abs(apq) <= tiny) continue;
        const T app = B(p, p);
        const T aqq = B(q, q);
        // Rotation zeroing B(p,q) (the classic stable form, Rutishauser).
        const T theta = (aqq - app) / (T(2) * apq);
        const T at = std::abs(theta);
        T t;
        T c;
        if (at > static_cast<T>(1e3)) {
          // Warm-started periods: small rotations.  t = 1/(2 theta) - 1/(8 theta^3) + ... and
          // c = 1 - t^2/2 + 3t^4/8: truncation < 1e-13 here, and no sqrt on the hot path.
          t = T(0.5) / theta;
          t -= t * t * t;
          const T t2 = t * t;
          c = T(1) - T(0.5) * t2 + T(0.375) * t2 * t2;
        } else {
          t = T(1) / (at + std::sqrt(theta * theta + T(1)));
          if (theta < T(0)) t = -t;
          c = T(1) / std::sqrt(t * t + T(1));
        }
        const T s = t * c;
        for (int k = 0; k < kJoints; ++k) {
          const T bkp = B(k, p);
          const T bkq = B(k, q);
          B(k, p) = c * bkp - s * bkq;
          B(k, q) = s * bkp + c * bkq;
        }
        for (int k = 0; k < kJoints; ++k) {
          B(p, k) = B(k, p);
          B(q, k) = B(k, q);
        }
        B(p, p) = app - t * apq;
        B(q, q) = aqq + t * apq;
        B(p, q) = T(0);
        B(q, p) = T(0);
        for (int k = 0; k < kJoints; ++k) {
          const T vkp = V(k, p);
          const T vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
  out->sweeps = sweep;
  // Sort descending (insertion sort on 7 values, columns follow).  Ordering is stable from
  // period to period, so a warm V needs almost no swaps.
  for (int i = 0; i < kJoints; ++i) out->lambda(i) = B(i, i);
  for (int i = 1; i < kJoints; ++i) {
    int j = i;
    while (j > 0 && out->lambda(j - 1) < out->lambda(j)) {
      const T tmp = out->lambda(j);
      out->lambda(j) = out->lambda(j - 1);
      out->lambda(j - 1) = tmp;
      V.col(j).swap(V.col(j - 1));
      --j;
    }
  }
  for (int i = 0; i < kJoints; ++i) {
    if (!(out->lambda(i) > T(0))) out->lambda(i) = T(0);  // also catches rounding below zero
  }
  for (int i = 0; i < kTask; ++i) out->sigma[i] = std::sqrt(out->lambda(i));
  st->V = V;
  st->valid = true;
}

// Eigen-decomposition of a symmetric 7x7 A (warm-started from st when enabled).
template <typename T>
void SymmetricEigen(const EigenConfig<T>& cfg, EigenState<T>* st, const Mat7<T>& A, SingularSystem<T>* out) {
  if (cfg.warm_start && st->valid) {
    out->V = st->V;
    if (++st->calls % cfg.reorthonormalise_every == 0) Orthonormalise(&out->V);
    const Mat7<T> AV = A * out->V;
    Mat7<T> B;
    B.noalias() = out->V.transpose() * AV;
    JacobiSweeps(cfg, st, B, out);
  } else {
    out->V.setIdentity();
    JacobiSweeps(cfg, st, A, out);
  }
}

// Singular system of J (eq. 23) from J^T J.  Warm: B = (J V)^T (J V) directly, which is
// V^T J^T J V without forming J^T J (fewer operations, same matrix).
template <typename T>
void DecomposeJacobian(const EigenConfig<T>& cfg, EigenState<T>* st, const Jacobian<T>& J, SingularSystem<T>* out) {
  Mat7<T> B;
  const bool warm = cfg.warm_start && st->valid;
  Jacobian<T> JV;
  if (warm) {
    out->V = st->V;
    if (++st->calls % cfg.reorthonormalise_every == 0) Orthonormalise(&out->V);
    JV.noalias() = J * out->V;
  } else {
    out->V.setIdentity();
    JV = J;
  }
  for (int i = 0; i < kJoints; ++i) {
    for (int j = i; j < kJoints; ++j) {
      const T v = JV.col(i).dot(JV.col(j));
      B(i, j) = v;
      B(j, i) = v;
    }
  }
  JacobiSweeps(cfg, st, B, out);
}

}  // namespace pa10
