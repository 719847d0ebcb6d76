#pragma once
// Error analysis of section 2 of the ERM paper: what an error rho_e in the estimated outer
// distance does to a move planned on the sphere of radius rho' (true rho = rho' + rho_e).
// Angles in rad, lengths in mm.  Templated so kin and the tests can use double.
#include <cmath>

namespace erm {

// Altitude error phi_beta of a move of altitude beta (ERM eq. 3).
template <typename T>
inline T AltitudeError(T rho_est, T rho_err, T beta) {  // ERM eq. 3
  return std::atan2(rho_err * std::sin(beta), rho_est + rho_err * std::cos(beta));
}

// Insertion error e_beta: true rho minus the distance of the reached point B (ERM eq. 4).
template <typename T>
inline T InsertionError(T rho_est, T rho_err, T beta) {  // ERM eq. 4
  const T x = rho_est * std::sin(beta);
  const T z = rho_err + rho_est * std::cos(beta);
  return rho_est + rho_err - std::sqrt(x * x + z * z);
}

// Altitude change gamma caused by an orientation move whose path deviates by e_alpha in the
// horizontal projection, at altitude beta (ERM eq. 5).
template <typename T>
inline T CouplingAltitudeChange(T rho_est, T rho_err, T e_alpha, T beta) {  // ERM eq. 5
  return std::atan2(e_alpha * std::cos(beta), rho_est + rho_err - e_alpha * std::sin(beta));
}

}  // namespace erm
