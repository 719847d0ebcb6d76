#include "firmware/erm/erm_fulcrum.hpp"

#include "firmware/erm/erm_robot.hpp"

#include <cmath>

namespace erm {

namespace {

bool FiniteVec(const Vec3<float>& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Component of v across the unit vector n: P v = v - (v . n) n.
Vec3<float> AcrossPart(const Vec3<float>& v, const Vec3<float>& n) { return Sub(v, Scale(n, Dot(v, n))); }

}  // namespace

void FulcrumReset(const FulcrumConfig& c, FulcrumState* s, const Vec3<float>& w, const Vec3<float>& n,
                  float rho0_mm) {
  *s = FulcrumState{};
  s->rho_mm = rho0_mm;
  s->var_mm2 = c.sigma0_along_mm * c.sigma0_along_mm;
  s->sigma_along_mm = c.sigma0_along_mm;
  s->f = s->f_hold_mean = FulcrumFromRho(w, n, rho0_mm);
  s->w_prev = w;
  s->n_prev = n;
  s->have_prev = true;
}

namespace {

void OpenWindow(FulcrumState* s, const Vec3<float>& w, const Vec3<float>& n, const Vec3<float>& n_desired) {
  s->w_ref = w;
  s->n_ref = n;
  s->n_desired_ref = n_desired;
  s->rho_since_ref_mm = 0.0F;
  s->window_age_s = 0.0F;
  s->have_ref = true;
}

}  // namespace

FulcrumResult FulcrumObserve(const FulcrumConfig& c, FulcrumState* s, const Vec3<float>& w,
                             const Vec3<float>& n, const Vec3<float>& n_desired, float dt_s,
                             FulcrumMotion motion) {
  const bool robot_holding = motion == FulcrumMotion::kHolding;
  if (!FiniteVec(w) || !FiniteVec(n) || !FiniteVec(n_desired) || !std::isfinite(dt_s) || !(dt_s > 0.0F)) {
    ++s->refused;
    return FulcrumResult::kNotFinite;
  }
  if (!s->have_prev) {
    s->w_prev = w;
    s->n_prev = n;
    s->f = s->f_hold_mean = FulcrumFromRho(w, n, s->rho_mm);
    s->have_prev = true;
    OpenWindow(s, w, n, n_desired);
    return FulcrumResult::kFirstSample;
  }
  const FulcrumState before = *s;  // restored if the arithmetic breaks down
  // Time update: rho follows the radial motion since the previous sample.
  const float drho = Dot(Sub(w, s->w_prev), s->n_prev) + s->rho_mm * (1.0F - Dot(n, s->n_prev));
  s->rho_mm += drho;
  s->rho_since_ref_mm += drho;
  s->last_time_update_mm = drho;
  s->var_mm2 += c.drift_mm2_per_s * dt_s;
  s->window_age_s += dt_s;
  if (s->since_jump_s < 1e6F) s->since_jump_s += dt_s;

  // The fulcrum's motion across the optic since the last sample, as this estimate sees it.
  const Vec3<float> step = AcrossPart(Sub(FulcrumFromRho(w, n, s->rho_mm), s->f), n);
  const float step2 = Dot(step, step);
  const Vec3<float> turn = Scale(AcrossPart(s->n_prev, n), -1.0F);
  const float sensor = 2.0F * (c.angle_noise_rad * c.angle_noise_rad * s->rho_mm * s->rho_mm +
                               c.position_noise_mm * c.position_noise_mm);
  const float expected2 = s->speed_var_mm2_s2 * dt_s * dt_s + s->var_mm2 * Dot(turn, turn) + sensor;
  // A line that turned well beyond the encoders' noise must have turned about a point at a
  // plausible depth: for a still fulcrum the wrist's motion across the new line is rho times
  // the turn, P (W - W_prev) = rho_prev turn.  A turn the wrist did not make (it held, or moved
  // far less) is the fulcrum moving: a knock, however slow the estimate's depth is to show it.
  const float turn2 = Dot(turn, turn);
  bool implausible_turn = false;
  if (turn2 > 2.0F * c.gate_sigma * c.gate_sigma * c.angle_noise_rad * c.angle_noise_rad) {
    const float rho_implied = Dot(AcrossPart(Sub(w, s->w_prev), n), turn) / turn2;
    implausible_turn = rho_implied < 0.5F * c.rho_min_mm || rho_implied > 2.0F * c.rho_max_mm;
  }
  const bool jump = (step2 > c.gate_sigma * c.gate_sigma * expected2 || implausible_turn) &&
                    step2 > c.jump_floor_mm * c.jump_floor_mm;

  FulcrumResult result = FulcrumResult::kPredicted;
  if (jump) {
    // Knocked: this window spans the move; drop it, and allow that the fulcrum moved as far
    // along the optic as across it.
    s->var_mm2 += step2;
    ++s->jumps;
    s->since_jump_s = 0.0F;
    OpenWindow(s, w, n, n_desired);
    result = FulcrumResult::kJump;
  } else if (!s->have_ref || motion == FulcrumMotion::kAcquiring || s->since_jump_s < c.jump_holdoff_s) {
    OpenWindow(s, w, n, n_desired);
  } else {
    const Vec3<float> z = AcrossPart(Sub(n_desired, s->n_desired_ref), n);
    const float z_norm = Norm(z);
    if (z_norm >= c.window_turn_rad) {
      // (*) over the window, with the instrument z.
      const Vec3<float> y = AcrossPart(Sub(w, s->w_ref), n);
      const Vec3<float> x = Scale(AcrossPart(s->n_ref, n), -1.0F);
      const float rho_r = s->rho_mm - s->rho_since_ref_mm;
      const float zx = Dot(z, x);
      // Teach only when the optic turned the way it was told (instrument and regressor agree
      // in direction), so the information only grows.
      if (zx > 0.5F * z_norm * Norm(x)) {
        const float h = zx / z_norm;  // effective regressor (rad)
        const float innovation = Dot(z, Sub(y, Scale(x, rho_r))) / z_norm;  // mm
        // The patient's motion over the window, and no less than its whole excursion: breathing
        // is slow against a window, so successive windows of one move see the same breath
        // (their errors add up, they do not average out).
        float patient = s->speed_var_mm2_s2 * s->window_age_s * s->window_age_s;
        const float whole = 2.0F * s->excursion_mm * s->excursion_mm;
        if (patient < whole) patient = whole;
        const float sv = h * h * s->var_mm2 + sensor + patient;
        // A knock on a patient not yet watched: weigh the window as if the patient breathed
        // unobserved_excursion_mm (the gates keep what was seen).
        const float unknown = 2.0F * c.unobserved_excursion_mm * c.unobserved_excursion_mm;
        const float sv_gain = s->motion_unknown && patient < unknown ? sv - patient + unknown : sv;
        s->last_innovation_mm = innovation;
        // A wrong depth moves the wrist along the turn only; what moved across it was the
        // fulcrum.
        const Vec3<float> r = Sub(y, Scale(x, rho_r));
        const Vec3<float> r_side = Sub(r, Scale(z, Dot(r, z) / (z_norm * z_norm)));
        const float side2 = Dot(r_side, r_side);
        const bool moved_aside = side2 > c.gate_sigma * c.gate_sigma * (sensor + patient) &&
                                 side2 > c.side_floor_mm * c.side_floor_mm;
        if (moved_aside || innovation * innovation > c.gate_sigma * c.gate_sigma * sv) {
          // Far more than a wrong depth or the patient's known motion explains: the fulcrum
          // moved during the move (a knock, slower than one sample).  Learn nothing; it may
          // have moved as far along the optic as across it.
          s->var_mm2 += innovation * innovation + side2;
          ++s->jumps;
          s->since_jump_s = 0.0F;
          result = FulcrumResult::kJump;
        } else {
          const float k = s->var_mm2 * h / sv_gain;
          s->rho_mm += k * innovation;
          s->var_mm2 *= (1.0F - k * h);
          ++s->updates;
          result = FulcrumResult::kUpdated;
        }
      }
      OpenWindow(s, w, n, n_desired);
    } else if (s->window_age_s > c.window_max_s) {
      OpenWindow(s, w, n, n_desired);  // too little commanded turn for too long: start afresh
    }
  }
  // Speed level and excursion of the patient's fulcrum, while the robot holds (then the line
  // moves because the fulcrum does).
  const Vec3<float> f_new = FulcrumFromRho(w, n, s->rho_mm);
  if (result == FulcrumResult::kJump) {
    // A knock moves where the fulcrum rests; it is not the patient's motion level (which would
    // make every later window and lock-in expect a breath of the knock's size).
    s->f_hold_mean = Add(s->f_hold_mean, step);
  } else if (robot_holding) {
    s->held_s += dt_s;
    const float k_m = dt_s / (c.motion_time_constant_s + dt_s);
    s->speed_var_mm2_s2 += k_m * (step2 / (dt_s * dt_s) - s->speed_var_mm2_s2);
    s->f_hold_mean = Add(s->f_hold_mean, Scale(Sub(f_new, s->f_hold_mean), k_m));
  } else {
    // The robot moves the line: the mean's across part goes with it.
    s->f_hold_mean = Add(f_new, Scale(n, Dot(Sub(s->f_hold_mean, f_new), n)));
  }
  const float dev = Norm(AcrossPart(Sub(f_new, s->f_hold_mean), n));
  const float decay = std::exp(-dt_s / c.excursion_time_constant_s);
  s->excursion_mm = dev > s->excursion_mm * decay ? dev : s->excursion_mm * decay;
  if (result == FulcrumResult::kJump && s->held_s < c.motion_observed_min_s) s->motion_unknown = true;
  if (s->held_s >= c.motion_observed_min_s) s->motion_unknown = false;

  // Bounds: plausible range, variance floor and cap.
  if (s->rho_mm < c.rho_min_mm || s->rho_mm > c.rho_max_mm) {
    s->rho_mm = s->rho_mm < c.rho_min_mm ? c.rho_min_mm : c.rho_max_mm;
    ++s->clamps;
    result = FulcrumResult::kClamped;
  }
  const float cap2 = c.sigma_along_max_mm * c.sigma_along_max_mm;
  if (s->var_mm2 > cap2) s->var_mm2 = cap2;
  if (s->var_mm2 < 1e-4F) s->var_mm2 = 1e-4F;
  if (!std::isfinite(s->rho_mm) || !std::isfinite(s->var_mm2) || !std::isfinite(s->speed_var_mm2_s2) ||
      !FiniteVec(s->f_hold_mean)) {
    *s = before;
    ++s->refused;
    return FulcrumResult::kNotFinite;
  }
  s->sigma_along_mm = std::sqrt(s->var_mm2);
  s->f = f_new;
  s->w_prev = w;
  s->n_prev = n;
  return result;
}

float FulcrumLockInSigma(float leakage, float excursion_mm, float turn_rms_rad, float sigma_floor_mm) {
  return sigma_floor_mm + leakage * excursion_mm / (turn_rms_rad > 1e-6F ? turn_rms_rad : 1e-6F);
}

void FulcrumLockInBegin(const FulcrumConfig& c, FulcrumLockIn* l, const Vec3<float>& w, const Vec3<float>& n) {
  const uint16_t inconsistent = l->inconsistent, refused = l->refused;
  *l = FulcrumLockIn{};
  l->inconsistent = inconsistent;
  l->refused = refused;
  l->active = true;
  l->window_taper = c.lockin_window_taper;
  l->w0 = w;
  l->n0 = n;
}

namespace {

void AddToSums(FulcrumLockInSums* s, float weight, const Vec3<float>& z, const Vec3<float>& y, const Vec3<float>& m,
               float depth_mm) {
  s->depth += weight * depth_mm;
  s->zy += weight * Dot(z, y);
  s->zm += weight * Dot(z, m);
  s->z = Add(s->z, Scale(z, weight));
  s->y = Add(s->y, Scale(y, weight));
  s->m = Add(s->m, Scale(m, weight));
  s->zz += weight * Dot(z, z);
  s->zz_w2 += weight * weight * Dot(z, z);
  s->weights += weight;
}

// rhobar = N / D if the turn followed the instrument (not a stalled arm, not noise).  For a
// turn that follows its instrument through the planner's first-order lag, D = sum w |z|^2
// cos^2(lag) (the lag at the wiggle's 2 Hz is 30-60 deg: atan(2 pi f tau), tau 0.05-0.14 s),
// at least 0.25 of sum w |z|^2; a stalled arm or noise gives about 0.  The ratio is unbiased at
// any lag.
bool RhoBarOf(const FulcrumLockInSums& s, float* rho_bar) {
  if (!(s.zz > 0.0F) || !(s.weights > 0.0F)) return false;
  const float inv_w = 1.0F / s.weights;
  const float num = s.zy - Dot(s.y, s.z) * inv_w;
  const float den = s.zm - Dot(s.m, s.z) * inv_w;
  if (!(den > 0.15F * s.zz)) return false;
  *rho_bar = num / den;
  return std::isfinite(*rho_bar);
}

// The standard deviation of a rhobar from RhoBarOf(s): the breath's part (FulcrumLockInSigma)
// and the encoders' part in quadrature.
float SigmaOf(const FulcrumConfig& c, const FulcrumLockInSums& s, float rho_bar, float leakage, float excursion_mm,
              float sigma_floor_mm) {
  const float inv_w = 1.0F / s.weights;
  const float den = s.zm - Dot(s.m, s.z) * inv_w;
  const float breath = FulcrumLockInSigma(leakage, excursion_mm, std::sqrt(s.zz * inv_w), sigma_floor_mm);
  const float noise = (std::fabs(rho_bar) * c.angle_noise_rad + c.position_noise_mm) * std::sqrt(s.zz_w2) / den;
  return std::sqrt(breath * breath + noise * noise);
}

// Adds the held sample to the sums, standing for time_s of the acquisition.
void AccumulateHeld(FulcrumLockIn* l, float time_s) {
  const FulcrumLockIn::Held& h = l->held;
  const float weight = TukeyWindow(h.u, l->window_taper) * time_s;
  const float s_half = std::sin(2.0F * kPi * h.u);
  AddToSums(&l->whole, weight, h.z, h.y, h.m, h.depth_mm);
  AddToSums(&l->half[h.u < 0.5F ? 0 : 1], s_half * s_half * time_s, h.z, h.y, h.m, h.depth_mm);
  l->uu += weight * Dot(h.pu, h.pu);
  l->uv += weight * Dot(h.pu, h.pv);
  l->vv += weight * Dot(h.pv, h.pv);
  l->u = Add(l->u, Scale(h.pu, weight));
  l->v = Add(l->v, Scale(h.pv, weight));
}

}  // namespace

void FulcrumLockInSample(FulcrumLockIn* l, const Vec3<float>& w, const Vec3<float>& n,
                         const Vec3<float>& dn_instrument, float u, float dt_s, float rho_filter_mm) {
  if (!l->active) return;
  if (!FiniteVec(w) || !FiniteVec(n) || !FiniteVec(dn_instrument) || !std::isfinite(u) || !(dt_s > 0.0F) ||
      !std::isfinite(dt_s) || !std::isfinite(rho_filter_mm)) {
    ++l->refused;  // changes nothing
    return;
  }
  if (l->samples == 0) l->rho_filter0_mm = rho_filter_mm;
  if (u < 0.0F) u = 0.0F;
  if (u > 1.0F) u = 1.0F;
  // The trapezoidal rule: a sample stands for half the interval on each side of it, so the
  // previous sample is added now that the interval after it is known.
  if (l->samples > 0) AccumulateHeld(l, 0.5F * (l->held.dt_s + dt_s));
  FulcrumLockIn::Held& h = l->held;
  h.y = Sub(w, l->w0);
  h.m = Sub(n, l->n0);
  h.z = AcrossPart(dn_instrument, n);
  h.pu = AcrossPart(h.y, n);
  h.pv = AcrossPart(h.m, n);
  h.u = u;
  h.dt_s = dt_s;
  h.depth_mm = rho_filter_mm - l->rho_filter0_mm;
  ++l->samples;
}

bool FulcrumLockInEnd(const FulcrumConfig& c, FulcrumLockIn* l, FulcrumState* s, float sigma_floor_mm) {
  const bool was_active = l->active;
  l->active = false;
  if (!was_active || l->samples < 8) return false;
  AccumulateHeld(l, 0.5F * l->held.dt_s);  // the last sample's half interval
  if (!(l->whole.weights > 0.0F)) return false;
  const float inv_w = 1.0F / l->whole.weights;
  // The depth now: rhobar, the window's weighted mean depth, plus the in/out motion since then
  // (the filter's time updates at the last sample against their weighted mean).  Not the last
  // wrist centre against the mean one along the last optic: across a commanded turn of theta
  // the mean wrist centre lies off that line, short by about rho (1 - cos theta) (a 26 deg
  // alpha move during the acquisition put the depth 2.9 mm short).
  float rho_bar = 0.0F;
  if (!RhoBarOf(l->whole, &rho_bar)) return false;
  // The residual across the optic, about its mean: the fulcrum's own motion (and the encoders').
  const float var_u = l->uu * inv_w - Dot(l->u, l->u) * inv_w * inv_w;
  const float cov_uv = l->uv * inv_w - Dot(l->u, l->v) * inv_w * inv_w;
  const float var_v = l->vv * inv_w - Dot(l->v, l->v) * inv_w * inv_w;
  float resid2 = var_u - 2.0F * rho_bar * cov_uv + rho_bar * rho_bar * var_v;
  if (resid2 < 0.0F) resid2 = 0.0F;
  const float seen = 2.0F * std::sqrt(resid2);
  const float excursion = seen > s->excursion_mm ? seen : s->excursion_mm;
  const float sigma = SigmaOf(c, l->whole, rho_bar, c.lockin_leakage, excursion, sigma_floor_mm);
  if (!std::isfinite(sigma)) return false;
  const float depth_last = l->held.depth_mm;
  const float rho = rho_bar + depth_last - l->whole.depth * inv_w;
  if (!std::isfinite(rho) || rho < c.rho_min_mm || rho > c.rho_max_mm) return false;
  // The halves must agree (both estimate the depth about their own mean fulcrum; a still
  // fulcrum gives the same rhobar up to the radial motion between the two means, which the
  // comparison removes): a knock shows as a disagreement.
  float rho_half[2] = {0.0F, 0.0F};
  float sig2 = 0.0F;
  for (int i = 0; i < 2; ++i) {
    const FulcrumLockInSums& h = l->half[i];
    if (!RhoBarOf(h, &rho_half[i])) return false;
    const float sh = SigmaOf(c, h, rho_half[i], c.lockin_half_leakage, excursion, sigma_floor_mm);
    rho_half[i] += depth_last - h.depth / h.weights;  // both as the depth at the end
    sig2 += sh * sh;
  }
  const float gap = rho_half[0] - rho_half[1];
  if (gap * gap > 9.0F * sig2) {
    ++l->inconsistent;
    return false;
  }
  if (sigma * sigma >= s->var_mm2) return false;  // knows no more than the filter
  s->rho_mm = rho;
  s->var_mm2 = sigma * sigma;
  s->sigma_along_mm = sigma;
  if (excursion > s->excursion_mm) s->excursion_mm = excursion;
  s->have_ref = false;  // a fresh window from here
  ++s->acquisitions;
  return true;
}

}  // namespace erm
