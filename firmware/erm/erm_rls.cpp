#include "firmware/erm/erm_rls.hpp"

#include <cmath>

namespace erm {

void RhoRlsReset(const RhoRlsConfig& c, RhoRlsState* s, float rho0_mm) {
  *s = RhoRlsState{};
  s->rho_mm = rho0_mm;
  s->p_mm2 = c.p_init_mm2;
}

namespace {
// P_n v = v - (v . n) n
Vec3<float> Reject(const Vec3<float>& v, const Vec3<float>& n) { return Sub(v, Scale(n, Dot(v, n))); }
}  // namespace

RlsResult RhoRlsObserve(const RhoRlsConfig& c, RhoRlsState* s, const Vec3<float>& w,
                        const Vec3<float>& n) {
  if (!(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z) && std::isfinite(n.x) &&
        std::isfinite(n.y) && std::isfinite(n.z))) {
    return RlsResult::kNotFinite;
  }
  if (!s->have_prev) {
    s->have_prev = true;
    s->w_prev = s->w_ref = w;
    s->n_prev = s->n_ref = n;
    return RlsResult::kFirstSample;
  }
  // Time update: rho follows the radial motion since the previous sample.
  const float drho = Dot(Sub(w, s->w_prev), s->n_prev) + s->rho_mm * (1.0F - Dot(n, s->n_prev));
  s->rho_mm += drho;
  s->w_prev = w;
  s->n_prev = n;

  // Regression over the window since the last update.
  const Vec3<float> phi = Reject(Sub(n, s->n_ref), s->n_ref);
  const float x = Norm(phi);
  RlsResult result = RlsResult::kPredicted;
  if (x >= c.min_excitation_rad) {
    const Vec3<float> y = Reject(Sub(w, s->w_ref), s->n_ref);
    const float z = Dot(phi, y) / x;
    float p = s->p_mm2 / c.forgetting;
    if (p > c.p_max_mm2) p = c.p_max_mm2;
    const float innovation = z - s->rho_mm * x;
    const float var = c.noise_var_mm2 + x * x * p;
    s->last_innovation_mm = innovation;
    bool accept = innovation * innovation <= c.outlier_sigma * c.outlier_sigma * var;
    result = RlsResult::kUpdated;
    if (!accept) {
      ++s->outliers;
      if (++s->consecutive_outliers >= c.reacquire_after) {
        // Repeatedly inconsistent: the fulcrum moved (a bump).  The present window starts
        // before the move, so its regression is biased: drop it, reopen the covariance and
        // start a fresh window here; the samples that follow re-acquire rho.
        ++s->reacquisitions;
        s->consecutive_outliers = 0;
        s->p_mm2 = c.p_max_mm2;
        s->w_ref = w;
        s->n_ref = n;
        result = RlsResult::kReacquired;
      } else {
        result = RlsResult::kOutlier;
      }
    }
    if (accept) {
      s->consecutive_outliers = 0;
      const float v = c.noise_var_mm2 + x * x * p;
      const float k = p * x / v;
      s->rho_mm += k * (z - s->rho_mm * x);
      p = (1.0F - k * x) * p;
      if (p < c.p_min_mm2) p = c.p_min_mm2;
      s->p_mm2 = p;
      ++s->updates;
      s->w_ref = w;  // the next window starts here
      s->n_ref = n;
    }
    // A rejected sample is dropped and the window keeps its start, so one bad sample costs
    // one rejection; a fulcrum that really moved keeps being rejected until reacquired.
  }
  if (s->rho_mm < c.rho_min_mm) {
    s->rho_mm = c.rho_min_mm;
    result = RlsResult::kClamped;
  } else if (s->rho_mm > c.rho_max_mm) {
    s->rho_mm = c.rho_max_mm;
    result = RlsResult::kClamped;
  }
  if (!std::isfinite(s->p_mm2) || !std::isfinite(s->rho_mm)) {
    s->p_mm2 = c.p_max_mm2;
    result = RlsResult::kNotFinite;
  }
  return result;
}

}  // namespace erm
