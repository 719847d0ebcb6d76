#pragma once
// State generator (eq. 6) and the dead-beat adaptive PI (Fig. 8, eq. 7) of the ERM paper.
//
// The discrete loop, one per spherical variable sigma (alpha, beta; rho with g = 1), sampled
// every T (T <= tau / 10, section 3):
//   PI        e_k = sigma_d,k - sigma_k,   u_k = K_P e_k + I_k,   I_k+1 = I_k + K_I e_k
//             (I holds the sum of *past* errors; u is the "referred" spherical trajectory)
//   K_rho     L_r = K_rho u  (arc length requested; K_rho = rho', the planning radius)
//   planner   L_k+1 = a L_k + (1 - a) L_r,   a = e^{-T/tau}        (eq. 6 with K = 1)
//   pivot     sigma = L / rho                                        (Fig. 6, true rho)
// so the plant from u to sigma is  b / (z - a)  with  b = g (1 - a),  g = K_rho / rho.
// Closing the loop gives the characteristic polynomial
//   z^2 + (b K_P - (1 + a)) z + (a - b K_P + b K_I)
// and both poles sit at the origin (dead-beat: the error of a step is zero from the second
// sample on) iff
//   K_P = (1 + a) / (g (1 - a)),   K_I = 1 / (g (1 - a)).
// Against eq. 7 as printed: K_I = rho / ((a - 1) rho') is the same number with the opposite
// error sign (the paper's error is sigma - sigma_d) once g = rho' / rho, where rho' is the
// radius the current move was planned with and rho the online estimate (the paper says so);
// the printed K_P = (a + 1) / (1 - a) lacks the 1 / g and is exact only when rho' = rho.  We
// use the exact pair, retuned with the live estimate, so the poles return to the origin as
// the estimate converges.
namespace erm {

struct PiGains {
  float kp = 0.0F;  // per unit of the variable (rad/rad or mm/mm)
  float ki = 0.0F;
};

// Dead-beat gains for pole a = e^{-T/tau} and plant gain g = K_rho / rho (ERM eq. 7, exact form).
inline PiGains DeadbeatPiGains(float a, float g) {  // ERM eq. 7
  const float b = g * (1.0F - a);
  return {(1.0F + a) / b, 1.0F / b};
}

// Eq. 7 exactly as printed, for comparison in tests and tools.
inline PiGains PaperEq7Gains(float a, float rho_mm, float rho_plan_mm) {  // ERM eq. 7 (printed)
  return {(a + 1.0F) / (1.0F - a), rho_mm / ((a - 1.0F) * rho_plan_mm)};
}

// Coefficients (c1, c0) of z^2 + c1 z + c0, the closed loop of gains `k` on the plant
// b / (z - a), b = g_true (1 - a).  Both zero <=> dead-beat.
struct CharPoly2 {
  float c1, c0;
};
inline CharPoly2 ClosedLoopCharPoly(float a, float g_true, const PiGains& k) {
  const float b = g_true * (1.0F - a);
  return {b * k.kp - (1.0F + a), a - b * k.kp + b * k.ki};
}

struct PiState {
  float integral = 0.0F;  // I_k: K_I times the sum of past errors, plus the bumpless offset
  float output = 0.0F;    // u_k
  float error = 0.0F;     // e_k
};

// One PI sample.  Returns u_k.
inline float PiStep(const PiGains& k, PiState* s, float error) {
  s->error = error;
  s->output = k.kp * error + s->integral;
  s->integral += k.ki * error;
  return s->output;
}

// State generator of Fig. 7 (ERM eq. 6): first order with pole a and static gain K.
inline float StateGeneratorStep(float a, float gain, float arc_now, float arc_requested) {  // ERM eq. 6
  return a * arc_now + gain * (1.0F - a) * arc_requested;
}

}  // namespace erm
