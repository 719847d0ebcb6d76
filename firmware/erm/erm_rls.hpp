#pragma once
// Online estimate of the outer distance rho (ERM paper, section 3: recursive least squares,
// rho the static gain of a first-order system).
//
// Model.  For a fixed fulcrum F, every sample j satisfies W_j - rho_j n_j = F (W wrist
// centre, n optic direction, both measured exactly by the encoders, eq. 14).  Subtracting two
// samples and removing the component along n_j:
//     P_j (W_k - W_j) = rho_k P_j (n_k - n_j),       P_j = I - n_j n_j^T,
// exact, whatever the path (including in/out motion).  So the tangential motion of the wrist
// centre is the angular motion of the optic times the gain rho_k: the static gain from the
// optic's angle to the arc length travelled, which in the loop of Fig. 6 is what follows the
// first-order planner (arc = rho * angle).  We regress on the measured quantities at both
// ends, so the planner's dynamics drop out and only the static gain is left:
//     z = phi . y / |phi| = rho x + noise,   x = |phi|,  phi = P_j dn,  y = P_j dW.
// Time update: between consecutive samples rho itself changes (in/out motion) by
//     rho_k - rho_j = (dW . n_j) + rho (1 - n_k . n_j)   (same identity, dotted with n_j),
// applied every sample, so the estimate follows insertion exactly while the regression
// corrects its offset.
// Safeguards: forgetting factor lambda (old data fade, so a slowly moving fulcrum, e.g.
// breathing, is followed); covariance clamped to [p_min, p_max] (no windup, no lock-up);
// no regression update until the optic has turned by min_excitation_rad since the last one;
// innovations beyond outlier_sigma standard deviations are rejected, and after
// reacquire_after consecutive rejections the covariance is reopened (the fulcrum really moved).
#include <cstdint>

#include "firmware/erm/erm_kinematics.hpp"

namespace erm {

struct RhoRlsConfig {
  float forgetting = 0.97F;            // lambda per regression update
  float p_init_mm2 = 2500.0F;          // initial variance (50 mm standard deviation)
  float p_min_mm2 = 0.04F;             // floor: keeps the estimator alive
  float p_max_mm2 = 1.0e4F;            // ceiling: 100 mm standard deviation
  float noise_var_mm2 = 0.01F;         // variance of z (0.1 mm)
  float min_excitation_rad = 0.004F;   // |phi| needed for a regression update
  float outlier_sigma = 5.0F;
  uint16_t reacquire_after = 4;
  float rho_min_mm = 40.0F;            // plausible range; outside: the estimate is clamped
  float rho_max_mm = 450.0F;           // and the result reports it
};

enum class RlsResult : uint8_t {
  kFirstSample,
  kPredicted,     // time update only (not enough excitation yet)
  kUpdated,       // regression update applied
  kOutlier,       // innovation rejected
  kReacquired,    // covariance reopened after repeated outliers, then updated
  kNotFinite,     // input NaN/inf: ignored
  kClamped,       // estimate left the plausible range and was clamped
};

struct RhoRlsState {
  float rho_mm = 0.0F;
  float p_mm2 = 0.0F;
  bool have_prev = false;
  Vec3<float> w_prev, n_prev;  // last sample (time update)
  Vec3<float> w_ref, n_ref;    // sample of the last regression update (window start)
  float last_innovation_mm = 0.0F;
  uint32_t updates = 0;
  uint32_t outliers = 0;
  uint32_t reacquisitions = 0;
  uint16_t consecutive_outliers = 0;
};

void RhoRlsReset(const RhoRlsConfig& c, RhoRlsState* s, float rho0_mm);

// One sample: measured wrist centre (mm) and optic direction (unit).
RlsResult RhoRlsObserve(const RhoRlsConfig& c, RhoRlsState* s, const Vec3<float>& w,
                        const Vec3<float>& n);

}  // namespace erm
