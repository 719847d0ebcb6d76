#include "firmware/giru/giru_cube.hpp"

#include <cmath>

namespace giru {

bool CubeConfigValid(const CubeConfig& c) {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(c.min_m[k]) || !std::isfinite(c.max_m[k])) return false;
    if (!(c.max_m[k] - c.min_m[k] > 2.0F * c.exit_band_m)) return false;
  }
  if (!(c.braking_m_s2 >= 0.0F) || !std::isfinite(c.braking_m_s2)) return false;
  if (!(c.wall_damping_n_s_per_m >= 0.0F) || !std::isfinite(c.wall_damping_n_s_per_m)) return false;
  return c.exit_band_m >= 0.0F && c.wall_stiffness_n_per_m >= 0.0F && c.max_force_n >= 0.0F &&
         std::isfinite(c.wall_stiffness_n_per_m) && std::isfinite(c.max_force_n);
}

void CubeStep(const CubeConfig& c, CubeState* s, const float x_cmd_m[3], float dt,
              CubeOutput* out) {
  bool outside = false;
  bool deep_inside = true;
  float pen2 = 0.0F;
  for (int k = 0; k < 3; ++k) {
    const float x = x_cmd_m[k];
    float xd = x;
    if (x < c.min_m[k]) xd = c.min_m[k];
    if (x > c.max_m[k]) xd = c.max_m[k];
    if (xd != x) outside = true;
    if (x < c.min_m[k] + c.exit_band_m || x > c.max_m[k] - c.exit_band_m) deep_inside = false;
    out->x_d_m[k] = xd;
    const float d = xd - x;
    pen2 += d * d;
  }
  if (s->mode == CubeMode::kFree) {
    if (outside) {
      s->mode = CubeMode::kAutomatic;
      s->inside_periods = 0;
      ++s->switches;
    }
  } else {
    if (deep_inside) {
      if (s->inside_periods < UINT16_MAX) ++s->inside_periods;
      if (s->inside_periods >= c.exit_periods) {
        s->mode = CubeMode::kFree;
        s->inside_periods = 0;
        ++s->switches;
      }
    } else {
      s->inside_periods = 0;
    }
  }
  out->mode = s->mode;
  out->penetration_m = std::sqrt(pen2);
  out->force_limited = false;
  // Eq. W5: spring and damper on the penetration, never pulling outward, then clipped.
  const float b_over_t = s->in_contact ? c.wall_damping_n_s_per_m / dt : 0.0F;
  float f2 = 0.0F;
  for (int k = 0; k < 3; ++k) {
    const float p = out->x_d_m[k] - x_cmd_m[k];
    float f = c.wall_stiffness_n_per_m * p + b_over_t * (p - s->penetration_m[k]);
    if (f * p <= 0.0F) f = 0.0F;
    if (s->mode == CubeMode::kFree) f = 0.0F;
    out->force_n[k] = f;
    f2 += f * f;
    s->penetration_m[k] = p;
  }
  s->in_contact = outside;
  if (f2 > c.max_force_n * c.max_force_n) {
    const float scale = c.max_force_n / std::sqrt(f2);
    for (int k = 0; k < 3; ++k) out->force_n[k] *= scale;
    out->force_limited = true;
  }
}

namespace {

// Eq. W1 (docs/giru.md): the largest step from which braking at u per period stops within d.
// It solves s (s + u) = 2 d u, so s(d - s(d)) = s(d) - u exactly: braking from it loses u per
// period.  Below d = u it would exceed d (s -> 2 d): the last step is d itself.
float BrakingStep(float d, float u) {
  const float dd = d > 0.0F ? d : 0.0F;
  return std::fmin(dd, std::sqrt(0.25F * u * u + 2.0F * dd * u) - 0.5F * u);
}

}  // namespace

void ApproachReset(ApproachState* s, const float x_m[3]) {
  for (int k = 0; k < 3; ++k) {
    s->x_m[k] = x_m[k];
    s->target_m[k] = x_m[k];
    s->step_m[k] = 0.0F;
  }
  s->primed = true;
}

bool ApproachStep(const CubeConfig& c, ApproachState* s, const float x_target_m[3], float dt,
                  float x_out_m[3]) {
  if (!s->primed || !(c.braking_m_s2 > 0.0F)) {
    ApproachReset(s, x_target_m);
    for (int k = 0; k < 3; ++k) x_out_m[k] = x_target_m[k];
    return false;
  }
  const float u = c.braking_m_s2 * dt * dt;
  bool limited = false;
  for (int k = 0; k < 3; ++k) {
    const float p = s->x_m[k];
    // W2: the target's step plus a catch-up that can be braked in time.
    const float e = s->target_m[k] - p;
    const float ae = std::fabs(e);
    const float catch_up = BrakingStep(ae, u);
    float step = (x_target_m[k] - s->target_m[k]) + (e >= 0.0F ? catch_up : -catch_up);
    // W3: bounded acceleration.
    const float prev = s->step_m[k];
    if (step > prev + u) {
      step = prev + u;
      limited = true;
    } else if (step < prev - u) {
      step = prev - u;
      limited = true;
    }
    // W4: toward a face, no faster than braking at a can stop at it.
    if (step > 0.0F) {
      const float s_max = BrakingStep(c.max_m[k] - p, u);
      if (step > s_max) {
        step = s_max;
        limited = true;
      }
    } else {
      const float s_max = BrakingStep(p - c.min_m[k], u);
      if (step < -s_max) {
        step = -s_max;
        limited = true;
      }
    }
    s->x_m[k] = p + step;
    s->step_m[k] = step;
    s->target_m[k] = x_target_m[k];
    x_out_m[k] = s->x_m[k];
  }
  if (limited) ++s->braked_periods;
  return limited;
}

}  // namespace giru
