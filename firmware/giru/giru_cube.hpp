#pragma once
// Virtual-cube rule base of the GIRU haptic interface (paper Fig. 6, section III).
//
// The operator's Cartesian command moves freely inside an axis-aligned box.  When the
// command crosses a face the mode flag goes to automatic and the end effector is held on the
// boundary: the desired point is the projection of the command onto the box (per-axis
// clamp, which is the nearest box point; identity inside).
//
// Force felt by the operator (our model; the paper shows the correction but gives no law):
// a virtual wall spring on the penetration of the command beyond the faces,
//   F = K_wall (x_d - x_cmd),  |F| <= F_max,
// pointing back into the box; zero in free mode and whenever the command is inside.
//
// Hysteresis (no chatter of the flag when the command hovers at a face): enter automatic
// as soon as the command is outside the box; return to free only after the command has
// been inside the box shrunk by exit_band_m on every face for exit_periods consecutive
// periods.  Because x_d is the projection in both modes, the desired point is continuous
// across every switch; the hysteresis only keeps the flag (and what the operator is told)
// from toggling.
#include <cstdint>

namespace giru {

struct CubeConfig {
  float min_m[3] = {0.08F, 0.10F, -0.50F};
  float max_m[3] = {0.24F, 0.45F, 0.50F};
  float exit_band_m = 1.0e-3F;       // h: how far inside counts as "left the wall"
  uint16_t exit_periods = 20;        // N: consecutive periods inside the band to leave
  float wall_stiffness_n_per_m = 1000.0F;
  float max_force_n = 10.0F;
};

enum class CubeMode : uint8_t { kFree = 0, kAutomatic = 1 };

struct CubeState {
  CubeMode mode = CubeMode::kFree;
  uint16_t inside_periods = 0;  // consecutive periods deep inside, while automatic
  uint32_t switches = 0;        // free->automatic and automatic->free transitions
};

struct CubeOutput {
  float x_d_m[3];        // desired point for the controller
  float force_n[3];      // force fed back to the operator
  float penetration_m;   // |x_cmd - x_d|
  bool force_limited;    // |F| clipped at max_force_n
  CubeMode mode;
};

// True if min < max on every axis (with room for the band) and the gains are sane.
bool CubeConfigValid(const CubeConfig& c);

// One period of the rule base.  x_cmd must be finite (the caller rejects NaN first).
void CubeStep(const CubeConfig& c, CubeState* s, const float x_cmd_m[3], CubeOutput* out);

}  // namespace giru
