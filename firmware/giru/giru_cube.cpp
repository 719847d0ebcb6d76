#include "firmware/giru/giru_cube.hpp"

#include <cmath>

namespace giru {

bool CubeConfigValid(const CubeConfig& c) {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(c.min_m[k]) || !std::isfinite(c.max_m[k])) return false;
    if (!(c.max_m[k] - c.min_m[k] > 2.0F * c.exit_band_m)) return false;
  }
  return c.exit_band_m >= 0.0F && c.wall_stiffness_n_per_m >= 0.0F && c.max_force_n >= 0.0F &&
         std::isfinite(c.wall_stiffness_n_per_m) && std::isfinite(c.max_force_n);
}

void CubeStep(const CubeConfig& c, CubeState* s, const float x_cmd_m[3], CubeOutput* out) {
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
  float scale = c.wall_stiffness_n_per_m;
  if (s->mode == CubeMode::kFree) scale = 0.0F;
  const float f = scale * out->penetration_m;
  if (f > c.max_force_n && f > 0.0F) {
    scale *= c.max_force_n / f;
    out->force_limited = true;
  }
  for (int k = 0; k < 3; ++k) out->force_n[k] = scale * (out->x_d_m[k] - x_cmd_m[k]);
}

}  // namespace giru
