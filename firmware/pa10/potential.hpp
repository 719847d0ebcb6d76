#pragma once
// Fictitious potentials of the secondary task (paper section 3.2, eq. 19/20/22).
//
// Function used (eq. 20 as printed, sinc the unnormalised sin(x)/x):
//     Gamma(q) = k0 * ( sinc(gamma*q) + beta * q^(2z) )
//     dGamma/dq = k0 * ( gamma * sinc'(gamma*q) + 2 z beta q^(2z-1) ),
//     sinc'(x) = (x cos x - sin x) / x^2.
// Eq. 22 prints (gamma q cos(gamma q) - sin(gamma q)) / q^2, which is d/dq[sin(gamma q)/q]
// = gamma^2 sinc'(gamma q) without k0: it differs from the derivative of eq. 20 by the constant
// factor gamma (absorbed in k0).  We keep eq. 20 and differentiate it exactly.
// q -> 0 is a removable singularity: below |x| < 0.5 sinc and sinc' are evaluated by their
// Taylor series (truncation < 1e-15), so nothing is divided by a small number.
#include <cmath>

namespace pa10 {

template <typename T>
struct PotentialConfig {
  T k0 = T(0);      // gain (rad/s per unit gradient); 0 disables the joint
  T gamma = T(0);   // 1/rad; 0 = no sinc term (joint-limit term only)
  T beta = T(0);    // 1/rad^(2z)
  int z = 4;        // joint-limit term order q^(2z)
};

// Unnormalised sinc(x) = sin(x)/x, C-infinity, sinc(0) = 1.
template <typename T>
T Sinc(T x) {
  if (std::abs(x) < T(0.5)) {
    const T x2 = x * x;
    // 1 - x^2/3! + x^4/5! - x^6/7! + x^8/9! - x^10/11! + x^12/13! (next term < 1e-16 at 0.5)
    return T(1) + x2 * (T(-1.0 / 6.0) + x2 * (T(1.0 / 120.0) + x2 * (T(-1.0 / 5040.0) +
                  x2 * (T(1.0 / 362880.0) + x2 * (T(-1.0 / 39916800.0) + x2 * T(1.0 / 6227020800.0))))));
  }
  return std::sin(x) / x;
}

// d/dx sinc(x) = (x cos x - sin x)/x^2; odd, sinc'(0) = 0.
template <typename T>
T SincDerivative(T x) {
  if (std::abs(x) < T(0.5)) {
    const T x2 = x * x;
    // -x/3 + x^3/30 - x^5/840 + x^7/45360 - x^9/3991680 + x^11/518918400 (next < 1e-15)
    return x * (T(-1.0 / 3.0) + x2 * (T(1.0 / 30.0) + x2 * (T(-1.0 / 840.0) +
                x2 * (T(1.0 / 45360.0) + x2 * (T(-1.0 / 3991680.0) + x2 * T(1.0 / 518918400.0))))));
  }
  return (x * std::cos(x) - std::sin(x)) / (x * x);
}

template <typename T>
T IntPow(T x, int n) {
  T r = T(1);
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}

// Paper eq. 20 (one joint).
template <typename T>
T Potential(const PotentialConfig<T>& c, T q) {
  const T s = c.gamma != T(0) ? Sinc(c.gamma * q) : T(0);
  return c.k0 * (s + c.beta * IntPow(q, 2 * c.z));
}

// Derivative of eq. 20 (our eq. 22, see the header comment).
template <typename T>
T PotentialGradient(const PotentialConfig<T>& c, T q) {
  const T s = c.gamma != T(0) ? c.gamma * SincDerivative(c.gamma * q) : T(0);
  return c.k0 * (s + T(2 * c.z) * c.beta * IntPow(q, 2 * c.z - 1));
}

// First positive minimum of sinc: tan x = x at x = 4.4934094579 (places the preferred
// configuration of a singular joint at q = x/gamma).
constexpr double kSincFirstMinimum = 4.493409457909064;

}  // namespace pa10
