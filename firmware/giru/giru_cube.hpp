#pragma once
// Virtual-cube rule base of the GIRU haptic interface (paper Fig. 6, section III).
//
// The operator's Cartesian command moves freely inside an axis-aligned box.  When the
// command crosses a face the mode flag goes to automatic and the end effector is held on the
// boundary: the desired point is the projection of the command onto the box (per-axis
// clamp, which is the nearest box point; identity inside).
//
// Force felt by the operator (our model; the paper shows the correction but gives no law):
// a virtual wall, spring and damper on the penetration p = x_d - x_cmd of the command beyond
// the faces (eq. W5 in docs/giru.md),
//   F = K_wall p + B_wall (p[k] - p[k-1]) / T,  per axis never pulling outward (F_i p_i >= 0),
//   |F| <= F_max,
// pointing back into the box; zero in free mode and whenever the command is inside.  The
// damper is what keeps the sampled wall passive: a spring alone, its force held over each
// period, gives back K T v p_max more than it took on each in-and-out (the force on the way
// out is the deeper sample's), so B_wall >= K_wall T / 2 (Colgate & Schenkel's bound for a
// sampled virtual wall); the default 1 N s/m covers K = 1000 N/m down to 500 Hz.  The damper
// starts on the second period in contact (the first has no previous penetration).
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
  float wall_damping_n_s_per_m = 1.0F;  // B_wall, eq. W5
  // Walls at speed (ApproachStep below): the deceleration the desired point may ask of the
  // tool along each axis when it brakes for a face.  0 turns the anticipation off (the paper's
  // bare rule base).  The default needs at most 73 % of the torque limits at 0.3 m/s, two
  // axes braking at once (a corner), wherever |p| <= 0.315 m; nearer the rim of the reach
  // (towards the stretched singularity) it does not fit (tests/unit/giru/test_giru_braking.cpp,
  // against an independent A(q), C and Q).
  float braking_m_s2 = 8.0F;
};

enum class CubeMode : uint8_t { kFree = 0, kAutomatic = 1 };

struct CubeState {
  CubeMode mode = CubeMode::kFree;
  uint16_t inside_periods = 0;  // consecutive periods deep inside, while automatic
  uint32_t switches = 0;        // free->automatic and automatic->free transitions
  bool in_contact = false;      // the command was outside last period
  float penetration_m[3] = {0.0F, 0.0F, 0.0F};  // p of last period (eq. W5's damper)
};

struct CubeOutput {
  float x_d_m[3];        // desired point for the controller
  float force_n[3];      // force fed back to the operator
  float penetration_m;   // |x_cmd - x_d|
  bool force_limited;    // |F| clipped at max_force_n
  CubeMode mode;
};

// Walls at speed (docs/giru.md, "Walls at speed").
//
// The projection alone turns an approach at speed v into a velocity step at the face (and
// leaving a face, or turning a corner, into another one): the computed-torque loop then asks
// for an impulse the 3 N m motors cannot give, and the tool overshoots the face by about
// v^2 / (2 a_avail), 1.4 mm at 0.25 m/s.  So the point handed to the controller is the rule
// base's point passed through a per-axis filter whose acceleration is bounded by a = braking_m_s2
// (T the period, u = a T^2 the step change allowed per period):
//   W1  s_max(d) = min(d, sqrt(u^2 / 4 + 2 d u) - u / 2): the largest step from which braking
//       at a, one period at a time, stops within distance d (discrete braking distance:
//       s (s + u) / (2 u) = d, the arithmetic series s + (s - u) + ... + u);
//   W2  step = (x_t[k] - x_t[k-1]) + sign(e) s_max(|e|),  e = x_t[k-1] - p[k-1]:
//       follow the target's own step, plus a catch-up that can always be braked in time
//       (the sqrt law of time-optimal position control);
//   W3  |step - step[k-1]| <= u: bounded acceleration;
//   W4  toward a face at distance d: step <= s_max(d), which a reaches with zero normal speed.
// With the target inside the box and accelerating less than a (a hand in free space), W2 is
// the identity: p = x_t.  The output never leaves the box (W4 and W1: the steps toward a face
// at braking add up to at most d) and its acceleration toward a face is at most a per axis,
// so the tool follows it within its torque limits: nothing to overshoot.
struct ApproachState {
  bool primed = false;
  float x_m[3] = {0.0F, 0.0F, 0.0F};       // p: last point handed to the controller
  float step_m[3] = {0.0F, 0.0F, 0.0F};    // its last step (velocity times T)
  float target_m[3] = {0.0F, 0.0F, 0.0F};  // last target x_t
  uint32_t braked_periods = 0;             // periods in which W3 or W4 shortened a step
};

// x_target is the rule base's point (CubeOutput::x_d_m); dt > 0.  Writes the filtered point.
// Returns true if W3 or W4 changed a step this period.
bool ApproachStep(const CubeConfig& c, ApproachState* s, const float x_target_m[3], float dt,
                  float x_out_m[3]);

// Restarts the filter at rest at x (the tool's point, or a held setpoint).
void ApproachReset(ApproachState* s, const float x_m[3]);

// True if min < max on every axis (with room for the band) and the gains are sane.
bool CubeConfigValid(const CubeConfig& c);

// One period of the rule base.  x_cmd must be finite (the caller rejects NaN first); dt > 0.
void CubeStep(const CubeConfig& c, CubeState* s, const float x_cmd_m[3], float dt,
              CubeOutput* out);

}  // namespace giru
