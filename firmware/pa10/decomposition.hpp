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
  T tol = static_cast<T>(sizeof(T) == sizeof(float) ? 2e-7 : 1e-14);
  int max_sweeps = 12;
  bool warm_start = true;
};

template <typename T>
struct EigenState {
  Mat7<T> V = Mat7<T>::Identity();  // previous period's eigenvectors (columns)
  bool valid = false;               // false: next decomposition starts cold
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

// Eigen-decomposition of the symmetric A (only used through B = V^T A V).
template <typename T>
void SymmetricEigen(const EigenConfig<T>& cfg, EigenState<T>* st, const Mat7<T>& A, SingularSystem<T>* out) {
  Mat7<T>& V = out->V;
  Mat7<T> B;
  if (cfg.warm_start && st->valid) {
    V = st->V;
    Orthonormalise(&V);
    const Mat7<T> AV = A * V;
    B.noalias() = V.transpose() * AV;
  } else {
    V.setIdentity();
    B = A;
  }
  const T tiny = static_cast<T>(sizeof(T) == sizeof(float) ? 1e-30 : 1e-200);
  int sweep = 0;
  for (; sweep < cfg.max_sweeps; ++sweep) {
    T off = T(0);
    T diag = T(0);
    for (int p = 0; p < kJoints; ++p) {
      diag += B(p, p) * B(p, p);
      for (int q = p + 1; q < kJoints; ++q) off += B(p, q) * B(p, q);
    }
    if (off <= cfg.tol * cfg.tol * diag || off <= tiny) break;
    for (int p = 0; p < kJoints - 1; ++p) {
      for (int q = p + 1; q < kJoints; ++q) {
        const T apq = B(p, q);
        if (std::abs(apq) <= tiny) continue;
        const T app = B(p, p);
        const T aqq = B(q, q);
        // Rotation zeroing B(p,q) (the classic stable form, Rutishauser).
        const T theta = (aqq - app) / (T(2) * apq);
        const T at = std::abs(theta);
        T t;
        if (at > static_cast<T>(1e15)) {
          t = T(0.5) / theta;  // theta^2 would overflow; t ~ 1/(2 theta)
        } else {
          t = T(1) / (at + std::sqrt(theta * theta + T(1)));
          if (theta < T(0)) t = -t;
        }
        const T c = T(1) / std::sqrt(t * t + T(1));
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

// Singular system of J (eq. 23) from J^T J.
template <typename T>
void DecomposeJacobian(const EigenConfig<T>& cfg, EigenState<T>* st, const Jacobian<T>& J, SingularSystem<T>* out) {
  // J^T J, upper triangle then mirrored (symmetric by construction).
  Mat7<T> A;
  for (int i = 0; i < kJoints; ++i) {
    for (int j = i; j < kJoints; ++j) {
      const T v = J.col(i).dot(J.col(j));
      A(i, j) = v;
      A(j, i) = v;
    }
  }
  SymmetricEigen(cfg, st, A, out);
}

}  // namespace pa10
