#pragma once
// Online estimate of the fulcrum (the trocar), for a patient who breathes and a trocar that is
// knocked (ERM paper, section 3: the outer distance rho is unknown and estimated online;
// section 6: the robot adapts "to the insertion point and to perturbations such as the
// patient's breathing").  Replaces the paper's RLS of rho as a static gain, which a moving
// fulcrum throws across its range.
//
// What is measured.  The encoders give the wrist centre W (the arm, eq. 15) and the optic
// direction n (eq. 14) exactly, up to quantisation.  The optic passes through the fulcrum F,
// so every sample says: F lies on the line {W + t n}.  Across the line F is known at once (two
// of its three coordinates); along it, F = W - rho n with rho unknown.  rho becomes observable
// only when the line turns about F, i.e. when the robot moves the wrist across the optic.
//
// Estimator.  The fulcrum is held as F_now = W - rho n: on the present line (exact across
// the optic, whatever the patient does) at the estimated depth rho along it.  rho is learnt
// from a window: between its first sample r and the present one k, for a fulcrum that did not
// move,
//     y = P (W_k - W_r) = rho_r x,      x = -P n_r,   P = I - n_k n_k^T       (*)
// (the wrist's motion across the new optic is rho times the optic's turn); a time update
// rho_k = rho_j + (W_k - W_j) . n_j + rho_j (1 - n_k . n_j) follows in/out motion exactly
// between samples, so rho_r = rho_k - (the time updates since r).  A window closes (and
// teaches) once the desired optic has turned window_turn_rad since r, or is dropped after
// window_max_s: long baselines, so the encoders' quantisation is small against the turn.
// The patient breaks (*) by dF, the fulcrum's own motion across the optic:  y = rho x + P dF.
// With the robot holding, the line turns about W (x != 0, y = 0): an ordinary least-squares
// fit reads that as "the fulcrum sits at the wrist" and runs rho to zero.  So (*) is fitted
// with an instrumental variable, z = the turn of the *desired* optic direction over the window
// (what the surgeon commanded, which the patient's breathing does not know about): a scalar
// Kalman update of rho on the innovation z . (y - rho_r x) / |z|.  A hold (z = 0) teaches
// nothing, whatever the patient does, and the encoders' noise on x does not bias it.
// The noise of (*) is the encoders' (sigma_angle rho, sigma_w) plus the fulcrum's own motion
// over the window, v^2 dt^2 (v^2: the mean squared speed of the fulcrum across the optic,
// measured while the robot holds), and no less than twice the squared excursion (breathing is
// slow against a window, so the windows of one move see the same breath and their errors add
// up): a breathing patient makes each window weigh less instead of biasing the estimate.
//
// Uncertainty.  sigma_along, the standard deviation of rho (the fulcrum along the optic), plus
// the fulcrum's observed excursion (a patient who breathes +-5 mm across the optic may breathe
// as much along it, which no line shows): depth_margin_mm = k sigma_along + excursion.  The
// controller checks the insertion limit against rho - depth_margin (the deepest the tip may
// really be).
//
// Safeguards.  A sample whose fulcrum moved across the optic by more than gate_sigma standard
// deviations of what is expected (a knocked trocar), or a window whose innovation is beyond
// gate_sigma of what a wrong depth and the patient's known motion explain, or whose residual
// lies aside the turn (a wrong depth moves the wrist only along the turn: a knock slower than
// a sample, during a move), teaches no rho, restarts the window and widens sigma_along
// by the jump (the fulcrum may have moved as far along the optic, which no
// line shows); F_now follows the new line at once.  Only windows where the optic turned the
// way it was told (z . x > 0) teach.  rho is kept inside [rho_min, rho_max] (counted);
// sigma_along is capped at sigma_along_max.  Non-finite inputs are refused and change nothing.
#include <cstdint>

#include "firmware/erm/erm_kinematics.hpp"

namespace erm {

struct FulcrumConfig {
  float sigma0_along_mm = 60.0F;     // first estimate's standard deviation along the optic
  float drift_mm2_per_s = 0.02F;     // random walk of the fulcrum along the optic (variance growth)
  float angle_noise_rad = 0.0006F;   // direction noise: 4096-count wrist encoders (1.53 mrad / sqrt 12) + arm
  float position_noise_mm = 0.05F;   // wrist-centre noise (arm encoders, servo ripple)
  float motion_time_constant_s = 3.0F;  // memory of the fulcrum's speed level
  float gate_sigma = 6.0F;           // across motion beyond this many sigmas: a jump of the fulcrum
  float jump_floor_mm = 1.5F;        // ... and beyond this size
  float side_floor_mm = 0.5F;        // a window whose wrist moved this far across the turn: a knock
  // No window teaches until this long after the last jump: a knock is a ramp as often as a step,
  // and the part of it under jump_floor_mm per sample would otherwise read as depth in the next
  // window (a 7.6 mm knock over 0.17 s during a beta move: two samples flagged, the remaining
  // 3.6 mm in the next window taught rho 21 mm long with sigma 6 mm).
  float jump_holdoff_s = 0.3F;
  // The patient's motion level is learnt while the robot holds.  A knock with less than
  // motion_observed_min_s of hold seen since the start leaves the windows after it with no idea
  // how the patient breathes (a 9.4 mm breath taken for 0.9 mm: two windows of a beta move read
  // the breath as 55 mm of depth); then the windows are weighed (not gated) as if the patient
  // breathed this much until a hold has shown what it does.
  float motion_observed_min_s = 2.0F;
  float unobserved_excursion_mm = 5.0F;
  float window_turn_rad = 0.01F;     // desired turn that closes a window (0.57 deg)
  float window_max_s = 2.0F;         // a window older than this is dropped
  float sigma_along_max_mm = 80.0F;  // cap on the along-axis standard deviation
  float excursion_time_constant_s = 10.0F;  // decay of the observed excursion envelope
  float margin_sigmas = 2.0F;        // depth margin = margin_sigmas * sigma_along + excursion
  // Share of a breath's excursion the lock-in (2 Hz, 6 s, Hann-weighted, its instrument in the
  // controller's tapered envelope) lets through: < 7e-4 computed for a sinusoidal breath of
  // 0.125-0.75 Hz (4e-5 in a Hann envelope); 0.002
  // leaves room for a breath's harmonics near 2 Hz (0.2 % of its excursion).
  float lockin_leakage = 0.002F;
  float lockin_half_leakage = 0.005F;  // the same for a half (3 s): < 2.2e-3 computed
  // The whole acquisition's weights: a Tukey window with sin^2 ramps over this fraction at
  // each end (0: uniform, 0.5: Hann, shipped).  The depth found is the breath's mean weighted by
  // these weights times the wiggle's envelope squared.  Uniform weights keep less of a slow
  // breath along the optic (share of a 5 / 6 / 7 / 8 s breath that stays in a 6 s acquisition
  // with the 0.3 envelope: 0.28 / 0.44 / 0.57 / 0.65, against 0.47 / 0.61 / 0.70 / 0.76 with
  // Hann) and leak a little more of the breath across it (8.7e-4 computed against 6.2e-4, both
  // under lockin_leakage), but on the campaign they were no better: seeds 1 and 2 passed
  // 194 and 192 of 200 against Hann's 196 and 191; the window's bias is not what is left of the
  // depth error while breathing, the lock-in's noise on a small wiggle is.
  float lockin_window_taper = 0.5F;
  float rho_min_mm = 40.0F;          // plausible outer distances; outside: clamped
  float rho_max_mm = 450.0F;
};

enum class FulcrumResult : uint8_t {
  kFirstSample, // no pair yet
  kPredicted,   // time update only (the window is still open, or nothing was commanded)
  kUpdated,     // rho learnt from this pair
  kJump,        // the fulcrum jumped across the optic: rho not taught, sigma widened
  kClamped,     // rho left the plausible range and was put back
  kNotFinite,   // input NaN/inf: refused, nothing changed
};

struct FulcrumState {
  float rho_mm = 0.0F;         // outer distance W -> F along the optic (the fulcrum's depth)
  float var_mm2 = 0.0F;        // its variance
  float sigma_along_mm = 0.0F; // sqrt(var)
  float speed_var_mm2_s2 = 0.0F;  // mean squared speed of the fulcrum across the optic (holding)
  float excursion_mm = 0.0F;   // envelope of the fulcrum's observed excursion across the optic
  Vec3<float> f;               // F_now at the last sample (mm)
  Vec3<float> f_hold_mean;     // slow mean of F_now while holding (excursion)
  Vec3<float> w_prev, n_prev;          // last sample (time update, motion)
  Vec3<float> w_ref, n_ref, n_desired_ref;  // window start
  float rho_since_ref_mm = 0.0F;       // time updates since the window start
  float window_age_s = 0.0F;
  float since_jump_s = 1e9F;           // since the last jump (jump_holdoff_s)
  float held_s = 0.0F;                 // holding time seen since the start (motion_observed_min_s)
  bool motion_unknown = false;         // knocked before the patient's motion level was seen
  bool have_prev = false;
  bool have_ref = false;               // a window is open (needs a desired direction)
  float last_innovation_mm = 0.0F;
  float last_time_update_mm = 0.0F;  // the time update of the last sample
  uint32_t updates = 0;
  uint32_t acquisitions = 0;         // lock-in results taken
  uint32_t jumps = 0;
  uint32_t clamps = 0;
  uint32_t refused = 0;
};

// Starts at rho0 (the first guess) on the line of the first sample.
void FulcrumReset(const FulcrumConfig& c, FulcrumState* s, const Vec3<float>& w, const Vec3<float>& n,
                  float rho0_mm);

// What the robot is doing at a sample.
enum class FulcrumMotion : uint8_t {
  kHolding,    // no commanded motion: the line moves because the patient does (motion level)
  kCommanded,  // a commanded move: windows of commanded turn teach rho
  kAcquiring,  // the acquisition wiggle: only the lock-in teaches (its windows would see the
               // breath and the wiggle together)
};

// One sample dt seconds after the previous: measured wrist centre (mm), optic direction (unit),
// the desired optic direction (unit: the instrument; the controller's commanded trajectory,
// never a measurement), and what the robot is doing.
FulcrumResult FulcrumObserve(const FulcrumConfig& c, FulcrumState* s, const Vec3<float>& w,
                             const Vec3<float>& n, const Vec3<float>& n_desired, float dt_s,
                             FulcrumMotion motion);

// Acquisition (lock-in).  A commanded wiggle of the optic (a sinusoid of known frequency added
// to whatever the surgeon commands) is the instrument z_k = P_k dn_k, dn_k the turn the wiggle
// alone adds to the desired optic direction.  Referred to the window's weighted means (bars),
// with y_k = W_k - W_0 and m_k = n_k - n_0, weighted by a Hann window w_k,
//     N = sum w z . (y - ybar),   D = sum w z . (m - mbar)
// give rhobar = N / D, the depth of the mean wrist centre from the mean fulcrum.  For a still
// fulcrum z . (y - ybar) = rhobar z . (m - mbar) to first order in the turn, whatever the optic
// does (the wiggle, a move commanded meanwhile, the servo's lag): commanded motion does not
// bias the ratio.  The breath adds z . (b - bbar): at its own frequency it leaks into N only
// through the window's side lobes.  rhobar is the window's weighted mean depth; the part of the
// breath along the optic is in it as the window weights it, which for a breath longer than
// about a third of the window is not the breath's own mean (the campaign's largest depth
// errors while breathing, 2-4.5 mm for 8-10 mm breaths of 5-8 s).
// rho at the end = rhobar + the in/out motion since the weighted mean (FulcrumLockInSample).
// The residual's RMS across the optic (from five more sums) is the fulcrum's own motion during
// the acquisition, which bounds what the breath can have leaked in.
// Weights: the whole acquisition's Hann window sin^2(pi u), u = t / duration; and two halves,
// each with its own Hann window sin^2(2 pi u), whose estimates must agree: a knock during the
// acquisition (a step of the fulcrum, which leaks into the ratio far more than a breath) puts
// one half far from the other, and the result is refused.
// A Tukey window at u in [0, 1]: sin^2 ramps over the fraction r at each end, 1 between
// (r <= 0: 1 everywhere; r = 0.5: the Hann window sin^2(pi u)).  The acquisition's envelope
// and the lock-in's weights.
inline float TukeyWindow(float u, float r) {
  if (!(r > 0.0F)) return 1.0F;
  const float s = u < r ? std::sin(0.5F * kPi * u / r) : u > 1.0F - r ? std::sin(0.5F * kPi * (1.0F - u) / r) : 1.0F;
  return s * s;
}

struct FulcrumLockInSums {
  float zy = 0.0F, zm = 0.0F;       // sum w z.y, sum w z.m
  Vec3<float> z, y, m;              // sum w z, sum w y, sum w m
  float zz = 0.0F, weights = 0.0F;  // sum w z.z, sum w: the instrument's RMS turn
  float zz_w2 = 0.0F;               // sum w^2 z.z: how the encoders' noise adds up in D
  float depth = 0.0F;               // sum w (rho_filter - rho_filter at the start)
};
struct FulcrumLockIn {
  bool active = false;
  float window_taper = 0.0F;  // FulcrumConfig::lockin_window_taper at the start
  Vec3<float> w0, n0;
  FulcrumLockInSums whole, half[2];
  // The residual across the optic (whole window): u = P y, v = P m.
  float uu = 0.0F, uv = 0.0F, vv = 0.0F;
  Vec3<float> u, v;
  // The last sample, added to the sums once the next one says how long it stood for.
  struct Held {
    Vec3<float> z, y, m, pu, pv;  // instrument, wrist and optic since the start, their across parts
    float u = 0.0F, dt_s = 0.0F;
    float depth_mm = 0.0F;        // the filter's time updates since the start
  } held;
  float rho_filter0_mm = 0.0F;    // the filter's rho at the first sample
  uint16_t samples = 0;
  uint16_t inconsistent = 0;  // results refused because the halves disagreed
  uint16_t refused = 0;       // samples refused: non-finite input or a non-positive interval
};

// The lock-in's standard deviation for a wiggle of RMS turn turn_rms_rad against a fulcrum
// excursion excursion_mm across the optic (also what the controller expects of one before it
// starts it, with the excursion seen while holding).
float FulcrumLockInSigma(float leakage, float excursion_mm, float turn_rms_rad, float sigma_floor_mm);

void FulcrumLockInBegin(const FulcrumConfig& c, FulcrumLockIn* l, const Vec3<float>& w, const Vec3<float>& n);
// One sample at u = t / duration in [0, 1] of the acquisition, dt_s after the previous one:
// measured wrist centre and optic direction, dn_instrument the turn the wiggle alone adds to the
// desired optic direction (never a measurement), rho_filter_mm the filter's rho after this
// sample's FulcrumObserve (during an acquisition it only follows the time updates, so its
// changes are the in/out motion: what refers rhobar, a weighted mean of the depth over the
// window, to the depth at the end).  Each sample weighs its window value times the time it
// stands for (the trapezoidal rule: half the interval on each side), so the sums are integrals
// over time whatever the sampling: the controller's PI samples every T but also at once when a
// command arrives, and counted unweighted, one extra sample near a peak of the wiggle gave the
// instrument a mean (sum w z of 0.003 against 0.0005), through which the breath across the
// optic leaked into N (an "out" word during the acquisition on a patient breathing 8.6 mm put
// the depth 24 mm short).
void FulcrumLockInSample(FulcrumLockIn* l, const Vec3<float>& w, const Vec3<float>& n,
                         const Vec3<float>& dn_instrument, float u, float dt_s, float rho_filter_mm);
// Ends the acquisition: on a clean result (the turn followed the instrument, the two halves
// agree within three standard deviations of their difference, each half's deviation as below
// with lockin_half_leakage) sets rho and its standard deviation: the breath's part,
// sigma_floor + lockin_leakage * excursion / (RMS turn), the excursion the larger of the one
// seen while holding and twice the residual's RMS (what the breath can leak through the window,
// against the wiggle's own size), and the encoders' part, (rhobar sigma_angle + sigma_w)
// sqrt(sum w^2 z.z) / D, added in quadrature; returns true if that knows more than the filter,
// otherwise changes nothing and returns false.
bool FulcrumLockInEnd(const FulcrumConfig& c, FulcrumLockIn* l, FulcrumState* s, float sigma_floor_mm);

// The fulcrum on the current line: W - rho n.
inline Vec3<float> FulcrumNow(const FulcrumState& s, const Vec3<float>& w, const Vec3<float>& n) {
  return FulcrumFromRho(w, n, s.rho_mm);
}

// How much shallower than the estimate the fulcrum may really be (mm): the tip may be this much
// deeper than the estimate says.
inline float FulcrumDepthMargin(const FulcrumConfig& c, const FulcrumState& s) {
  return c.margin_sigmas * s.sigma_along_mm + s.excursion_mm;
}

}  // namespace erm
