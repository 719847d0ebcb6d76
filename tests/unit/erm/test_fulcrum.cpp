// Fulcrum estimator (firmware/erm/erm_fulcrum.hpp) against ground truth: a scene in double
// precision that puts the optic through a true fulcrum (still, breathing, knocked) and reads
// the wrist the way the robot does, with 4096-count wrist encoders (the direction is
// quantised in theta4 and theta5, eq. 14).
#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdio>

#include "CppUTest/TestHarness.h"
#include "firmware/erm/erm_fulcrum.hpp"
#include "firmware/core/units.hpp"

using erm::Vec3;

namespace {

using fw::kPi;
constexpr double kDeg = fw::kDegToRad;
constexpr double kT = 0.06;  // PI period at tau = 0.6 s

double Quantise(double angle, int counts) {
  const double step = 2.0 * kPi / counts;
  return std::round(angle / step) * step;
}

struct Scene {
  Vec3<double> fulcrum0{650.0, 20.0, 150.0};
  Vec3<double> breath_dir{0.0, 0.0, 1.0};
  double breath_amp_mm = 0.0;
  double breath_period_s = 4.0;
  double breath_phase_rad = 0.0;
  Vec3<double> jump{0.0, 0.0, 0.0};
  double jump_time_s = 1e9;
  double jump_rise_s = 0.0;  // 0: a step; else a ramp over this long
  int counts = 4096;  // 0: exact direction

  Vec3<double> Fulcrum(double t) const {
    Vec3<double> f = fulcrum0;
    if (breath_amp_mm > 0.0) f = erm::Add(f, erm::Scale(breath_dir, breath_amp_mm * std::sin(2.0 * kPi * t / breath_period_s + breath_phase_rad)));
    if (t >= jump_time_s) f = erm::Add(f, erm::Scale(jump, jump_rise_s > 0.0 ? std::fmin(1.0, (t - jump_time_s) / jump_rise_s) : 1.0));
    return f;
  }
  // The robot puts the wrist centre w; the optic through the true fulcrum at t gives n, read
  // through the encoders.
  void Read(double t, const Vec3<double>& w, Vec3<float>* wf, Vec3<float>* nf) const {
    const erm::Spherical<double> s = erm::SphericalFromVector(erm::Sub(w, Fulcrum(t)));
    double a = s.alpha_rad, b = s.beta_rad;
    if (counts > 0) {
      a = Quantise(a, counts);
      b = Quantise(b, counts);
    }
    const Vec3<double> n = erm::OpticDirection(a, b);
    *wf = {static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)};
    *nf = {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
  }
  // Wrist centre that puts the optic at (alpha, beta) about the fulcrum at t, rho from where
  // the fulcrum started: what a perfect controller commands, following the fulcrum across the
  // optic (observable) and not along it (not).
  Vec3<double> WristFor(double t, double alpha, double beta, double rho) const {
    const Vec3<double> n = erm::OpticDirection(alpha, beta);
    Vec3<double> d = erm::Sub(Fulcrum(t), Fulcrum(0.0));
    d = erm::Sub(d, erm::Scale(n, erm::Dot(d, n)));
    return erm::Add(erm::Add(Fulcrum(0.0), d), erm::Scale(n, rho));
  }
};

// Along-optic and across-optic errors of the estimate against the true fulcrum.
struct Errors {
  double along, across;
};
Errors ErrorsOf(const erm::FulcrumState& s, const Vec3<double>& truth, const Vec3<float>& n) {
  const Vec3<double> e{s.f.x - truth.x, s.f.y - truth.y, s.f.z - truth.z};
  const Vec3<double> nd{n.x, n.y, n.z};
  const double along = erm::Dot(e, nd);
  const Vec3<double> across = erm::Sub(e, erm::Scale(nd, along));
  return {along, erm::Norm(across)};
}

}  // namespace

TEST_GROUP(ErmFulcrum) {
  erm::FulcrumConfig cfg;
  erm::FulcrumState st;
  Scene scene;
  Vec3<float> w, n;

  // Holds the optic at (alpha, beta, rho) about the true fulcrum for `seconds`, perfect tracking.
  void Hold(double* t, double seconds, double alpha, double beta, double rho, bool track = true) {
    const Vec3<double> w_fixed = scene.WristFor(*t, alpha, beta, rho);
    const int k_end = static_cast<int>(std::lround(seconds / kT));
    for (int k = 0; k < k_end; ++k) {
      *t += kT;
      scene.Read(*t, track ? scene.WristFor(*t, alpha, beta, rho) : w_fixed, &w, &n);
      erm::FulcrumObserve(cfg, &st, w, n, Desired(alpha, beta), static_cast<float>(kT), erm::FulcrumMotion::kHolding);
    }
  }
  // Moves the optic from (a0, b0) to (a1, b1) in `seconds` (smooth), perfect tracking.
  void Move(double* t, double seconds, double a0, double b0, double a1, double b1, double rho) {
    const int k_end = static_cast<int>(std::lround(seconds / kT));
    for (int k = 1; k <= k_end; ++k) {
      *t += kT;
      const double u = 0.5 - 0.5 * std::cos(kPi * k / k_end);
      const double a = a0 + (a1 - a0) * u, b = b0 + (b1 - b0) * u;
      scene.Read(*t, scene.WristFor(*t, a, b, rho), &w, &n);
      erm::FulcrumObserve(cfg, &st, w, n, Desired(a, b), static_cast<float>(kT), erm::FulcrumMotion::kCommanded);
    }
  }
  static Vec3<float> Desired(double alpha, double beta) {
    const Vec3<double> d = erm::OpticDirection(alpha, beta);
    return {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)};
  }
  void Start(double t, double alpha, double beta, double rho, double first_error_mm) {
    scene.Read(t, scene.WristFor(t, alpha, beta, rho), &w, &n);
    erm::FulcrumReset(cfg, &st, w, n, static_cast<float>(rho + first_error_mm));
  }
};

TEST(ErmFulcrum, StillPatientAFig14MoveFindsTheFulcrumFromAFarFirstGuess) {
  for (double err : {-60.0, -30.0, 30.0, 60.0, 90.0}) {
    double t = 0.0;
    Start(t, 0.0, -48.1 * kDeg, 200.0, err);
    DOUBLES_EQUAL(200.0 + err, st.rho_mm, 0.5);  // starts where it was told
    Hold(&t, 1.0, 0.0, -48.1 * kDeg, 200.0);
    CHECK(std::fabs(st.rho_mm - 200.0) > 0.5 * std::fabs(err));  // holding teaches nothing
    Move(&t, 3.0, 0.0, -48.1 * kDeg, 0.0, -43.1 * kDeg, 200.0);
    const Errors e = ErrorsOf(st, scene.Fulcrum(t), n);
    DOUBLES_EQUAL(0.0, e.along, 2.0);   // the campaign's bound after a move on a still patient
    DOUBLES_EQUAL(0.0, e.across, 0.3);
    CHECK(st.sigma_along_mm < 8.0F);
    CHECK(st.sigma_along_mm > std::fabs(e.along) / 2.0);  // the uncertainty covers the error
  }
}

TEST(ErmFulcrum, HoldingStillGrowsNoConfidenceAndNoDrift) {
  double t = 0.0;
  Start(t, 0.3, -40.0 * kDeg, 180.0, 25.0);
  const float sigma0 = st.sigma_along_mm;
  Hold(&t, 30.0, 0.3, -40.0 * kDeg, 180.0);
  DOUBLES_EQUAL(205.0, st.rho_mm, 1.0);  // a line alone says nothing along itself
  CHECK(st.sigma_along_mm >= sigma0 * 0.99F);
  DOUBLES_EQUAL(0.0, ErrorsOf(st, scene.Fulcrum(t), n).across, 0.3);
}

TEST(ErmFulcrum, BreathingWhileHoldingIsFollowedAcrossTheOpticAndNeverThrowsTheDepth) {
  // The robot holds the wrist still (worst case: no tracking) while the patient breathes
  // +-10 mm: every line turns about W, which looks like rho -> 0 to a naive fit.
  for (double amp : {2.0, 5.0, 10.0}) {
    for (double period : {2.0, 4.0, 8.0}) {
      scene = Scene{};
      scene.breath_amp_mm = amp;
      scene.breath_period_s = period;
      double t = 0.0;
      Start(t, 0.0, -48.1 * kDeg, 200.0, 0.0);
      double worst_across = 0.0;
      const Vec3<double> w_fixed = scene.WristFor(0.0, 0.0, -48.1 * kDeg, 200.0);
      for (int k = 0; k < 500; ++k) {  // 30 s
        t += kT;
        scene.Read(t, w_fixed, &w, &n);
        erm::FulcrumObserve(cfg, &st, w, n, Desired(0.0, -48.1 * kDeg), static_cast<float>(kT), erm::FulcrumMotion::kHolding);
        // What the controller uses: F_now on the present line.
        const Vec3<float> fn = erm::FulcrumNow(st, w, n);
        const Vec3<double> truth = scene.Fulcrum(t);
        const Vec3<double> e{fn.x - truth.x, fn.y - truth.y, fn.z - truth.z};
        const Vec3<double> nd{n.x, n.y, n.z};
        const double across = erm::Norm(erm::Sub(e, erm::Scale(nd, erm::Dot(e, nd))));
        if (k > 0 && across > worst_across) worst_across = across;
      }
      // Along the optic the breathing is unobservable (amp cos 48 deg); the estimate must stay
      // within it, not run to a bound.
      const double along_amp = amp * std::cos(48.1 * kDeg);
      CHECK_TRUE(std::fabs(st.rho_mm - 200.0) <= along_amp + 3.0);
      CHECK_TRUE(worst_across < 0.6);  // across: exact at every sample (quantisation only)
      CHECK_EQUAL(0u, st.clamps);
      // The margin covers the breathing the lines show.
      CHECK_TRUE(erm::FulcrumDepthMargin(cfg, st) >= 0.8 * amp * std::sin(48.1 * kDeg));
    }
  }
}

TEST(ErmFulcrum, BreathingDuringAMoveSlowsLearningButNeverThrowsTheEstimate) {
  for (double amp : {2.0, 5.0, 10.0}) {
    for (double err : {-60.0, 0.0, 60.0}) {
      scene = Scene{};
      scene.breath_amp_mm = amp;
      scene.breath_period_s = 4.0;
      double t = 0.0;
      Start(t, 0.0, -48.1 * kDeg, 200.0, err);
      Hold(&t, 4.0, 0.0, -48.1 * kDeg, 200.0);  // the robot tracks; the estimator learns the motion level
      Move(&t, 3.0, 0.0, -48.1 * kDeg, 0.0, -43.1 * kDeg, 200.0);
      const Errors e = ErrorsOf(st, scene.Fulcrum(t), n);
      // One move cannot tell a breath from a wrong depth: the estimate may move, but the
      // uncertainty it reports covers where the fulcrum is (plus the unobservable breath along
      // the optic), and it is never thrown to a bound.
      CHECK_TRUE(std::fabs(e.along) <= 2.0 * st.sigma_along_mm + amp);
      CHECK_TRUE(st.sigma_along_mm > 20.0F);
      CHECK_EQUAL(0u, st.clamps);
      CHECK_TRUE(st.rho_mm > 100.0F && st.rho_mm < 300.0F);
    }
  }
}

TEST(ErmFulcrum, KnockedTrocarIsTakenAtOnceAcrossTheOpticAndWidensTheDepthUncertainty) {
  for (double mm : {3.0, 8.0, 15.0}) {
    scene = Scene{};
    scene.jump = {0.0, mm, -0.3 * mm};
    scene.jump_time_s = 2.0;
    double t = 0.0;
    Start(t, 0.0, -48.1 * kDeg, 200.0, 20.0);
    Move(&t, 1.5, 0.0, -48.1 * kDeg, 0.2, -44.0 * kDeg, 200.0);  // learn first
    const float sigma_before = st.sigma_along_mm;
    // The robot holds the wrist still through the knock.
    const Vec3<double> w_fixed = scene.WristFor(t, 0.2, -44.0 * kDeg, 200.0);
    for (int k = 0; k < 20; ++k) {
      t += kT;
      scene.Read(t, w_fixed, &w, &n);
      erm::FulcrumObserve(cfg, &st, w, n, Desired(0.2, -44.0 * kDeg), static_cast<float>(kT), erm::FulcrumMotion::kHolding);
    }
    const Errors e = ErrorsOf(st, scene.Fulcrum(t), n);
    CHECK_TRUE(e.across < 0.6);
    CHECK_TRUE(st.jumps >= 1u);
    CHECK_TRUE(st.sigma_along_mm > sigma_before);
    CHECK_TRUE(std::fabs(e.along) < mm + 3.0);
  }
}

TEST(ErmFulcrum, AKnockRampedDuringAMoveTeachesNoDepth) {
  // A knock ramped over 0.1-0.3 s while a 3 deg beta move runs, the first guess 47 mm short or
  // 40 mm long, the wrist planned about the fulcrum where it was (the controller cannot follow
  // a knock it has not seen).  The jump gate flags the samples whose across step passes its
  // floor; what the ramp moves under it, the next window would read as depth (in erm_sim: a
  // 7.6 mm knock over 0.17 s, rho taught 21 mm long with sigma 6 mm).  With the hold-off no
  // window teaches until the ramp is over: the depth is never thrown past its first error and
  // the uncertainty covers what is left.
  double knock_along = 0.0;
  auto run = [&](float holdoff_s, double mm, double rise_s, double first) {
    cfg = erm::FulcrumConfig{};
    cfg.jump_holdoff_s = holdoff_s;
    cfg.unobserved_excursion_mm = 0.0F;  // the hold-off alone (no hold was seen before the knock)
    scene = Scene{};
    scene.counts = 16384;  // the virtual board's wrist encoders
    scene.jump = {mm, -0.15 * mm, -0.03 * mm};
    scene.jump_time_s = 0.6;
    scene.jump_rise_s = rise_s;
    Scene planned = scene;
    planned.jump = {0.0, 0.0, 0.0};
    double t = 0.0;
    const double a = 18.7 * kDeg, b0 = -37.6 * kDeg, b1 = -34.5 * kDeg, rho = 200.0;
    Start(t, a, b0, rho, first);
    const int k_end = static_cast<int>(std::lround(3.0 / kT));
    for (int k = 1; k <= k_end; ++k) {
      t += kT;
      const double b = b0 + (b1 - b0) * (0.5 - 0.5 * std::cos(kPi * k / k_end));
      scene.Read(t, planned.WristFor(t, a, b, rho), &w, &n);
      erm::FulcrumObserve(cfg, &st, w, n, Desired(a, b), static_cast<float>(kT), erm::FulcrumMotion::kCommanded);
    }
    const Vec3<double> nd{n.x, n.y, n.z};
    knock_along = std::fabs(erm::Dot(scene.jump, nd));  // unobservable: no line shows it
    return ErrorsOf(st, scene.Fulcrum(t), n).along;
  };
  int thrown_without = 0;
  for (double mm : {5.0, 7.6, 12.0}) {
    for (double rise : {0.1, 0.17, 0.3}) {
      for (double first : {-47.0, 40.0}) {
        const double e = run(0.3F, mm, rise, first);
        CHECK_TRUE(std::fabs(e) <= std::fabs(first) + knock_along);  // never thrown further
        CHECK_TRUE(std::fabs(e) <= 3.0 * st.sigma_along_mm);         // honest about what is left
        const double e0 = run(0.0F, mm, rise, first);
        if (std::fabs(e0) > 3.0 * st.sigma_along_mm || std::fabs(e0) > std::fabs(first) + knock_along) ++thrown_without;
      }
    }
  }
  std::printf("\nknock ramped during a move: %d of 18 cases thrown without the hold-off\n", thrown_without);
  CHECK_TRUE(thrown_without > 0);  // what the hold-off is for
}

TEST(ErmFulcrum, PoorExcitationTeachesLittle) {
  // A 0.1 deg turn with a 50 mm first error: the estimate may move, but not past the truth
  // and not far.
  double t = 0.0;
  Start(t, 0.0, -48.1 * kDeg, 200.0, 50.0);
  Move(&t, 1.0, 0.0, -48.1 * kDeg, 0.0, -48.0 * kDeg, 200.0);
  CHECK_TRUE(st.rho_mm > 200.0F);
  CHECK_TRUE(st.rho_mm <= 251.0F);
  CHECK_TRUE(st.sigma_along_mm > 10.0F);  // and says it does not know
}

TEST(ErmFulcrum, NoisyEncodersStillConvergeOverAnAlphaMove) {
  scene.counts = 4096;
  double t = 0.0;
  Start(t, -0.3, -35.0 * kDeg, 170.0, -40.0);
  Move(&t, 3.0, -0.3, -35.0 * kDeg, 0.5, -35.0 * kDeg, 170.0);
  const Errors e = ErrorsOf(st, scene.Fulcrum(t), n);
  DOUBLES_EQUAL(0.0, e.along, 2.0);
  DOUBLES_EQUAL(0.0, e.across, 0.3);
}

TEST(ErmFulcrum, RefusesNonFiniteInputAndChangesNothing) {
  double t = 0.0;
  Start(t, 0.0, -48.1 * kDeg, 200.0, 10.0);
  const erm::FulcrumState before = st;
  const float nan = std::nanf("");
  CHECK(erm::FulcrumObserve(cfg, &st, Vec3<float>{nan, 0.0F, 0.0F}, n, n, 0.06F, erm::FulcrumMotion::kHolding) == erm::FulcrumResult::kNotFinite);
  CHECK(erm::FulcrumObserve(cfg, &st, w, Vec3<float>{0.0F, nan, 1.0F}, n, 0.06F, erm::FulcrumMotion::kHolding) == erm::FulcrumResult::kNotFinite);
  CHECK(erm::FulcrumObserve(cfg, &st, w, n, n, 0.0F, erm::FulcrumMotion::kHolding) == erm::FulcrumResult::kNotFinite);
  CHECK_EQUAL(3u, st.refused);
  DOUBLES_EQUAL(before.rho_mm, st.rho_mm, 0.0);
  DOUBLES_EQUAL(before.f.x, st.f.x, 0.0);
  DOUBLES_EQUAL(before.var_mm2, st.var_mm2, 0.0);
}

TEST(ErmFulcrum, RhoStaysInsideItsPlausibleRange) {
  // Lines that all cross near W (a fulcrum that seems to sit at the wrist) pull rho down; the
  // range holds it and counts.
  double t = 0.0;
  cfg.gate_sigma = 1e6F;  // no jump gate: the range must hold alone
  Start(t, 0.0, -48.1 * kDeg, 60.0, 0.0);
  const Vec3<double> w_fixed = scene.WristFor(0.0, 0.0, -48.1 * kDeg, 60.0);
  for (int k = 0; k < 50; ++k) {
    t += kT;
    // The optic swings about W (as if the fulcrum were at W), and the instrument agrees (it
    // is the measured direction here): nothing but the range stops rho.
    const Vec3<double> nd = erm::OpticDirection(0.3 * std::sin(k * 0.3), (-48.1 + 10.0 * std::sin(k * 0.2)) * kDeg);
    w = {static_cast<float>(w_fixed.x), static_cast<float>(w_fixed.y), static_cast<float>(w_fixed.z)};
    n = {static_cast<float>(nd.x), static_cast<float>(nd.y), static_cast<float>(nd.z)};
    erm::FulcrumObserve(cfg, &st, w, n, n, static_cast<float>(kT), erm::FulcrumMotion::kCommanded);
    CHECK_TRUE(st.rho_mm >= cfg.rho_min_mm);
  }
  CHECK_TRUE(st.clamps > 0u);
}

namespace {

// The acquisition (lock-in) on the scene: 12 cycles of a 2 Hz alpha wiggle of amplitude
// amp_rad inside a Hann envelope over 6 s, the optic following one PI period late (the
// planner's lag), while a beta move of beta_move_rad runs meanwhile; the depth the lock-in
// returns against the true one about the mean fulcrum (ground truth from the scene).
struct LockInRun {
  bool taken;
  double error_mm;  // rho - true rho about the breath's mean fulcrum, at the end
  float sigma_mm;
  uint16_t inconsistent;
  // The breath along the optic as the window weighs it (Hann, by time), from the scene: what the
  // lock-in's weighted mean depth carries of it, rho short by this much (ground truth).
  double window_along_mm;
};
// extra_s: samples taken besides the PI's regular ones (the controller samples at once when a
// command arrives); count_equally: pass every sample the regular period as its dt (the lock-in
// as it was, counting samples rather than time).
LockInRun RunLockIn(Scene scene, double first_error_mm, double amp_rad, double beta_move_rad,
                    const std::vector<double>& extra_s = {}, bool count_equally = false) {
  erm::FulcrumConfig cfg;
  erm::FulcrumState st;
  const double a0 = 10.0 * kDeg, b0 = -45.0 * kDeg, rho = 200.0;
  const double duration = 6.0;
  auto wiggle = [&](double t) {
    if (t <= 0.0 || t >= duration) return 0.0;
    const double e = std::sin(kPi * t / duration);
    return amp_rad * e * e * std::sin(2.0 * kPi * 2.0 * t);
  };
  auto beta_at = [&](double t) { return b0 + beta_move_rad * (0.5 - 0.5 * std::cos(kPi * std::fmin(t / 3.0, 1.0))); };
  Vec3<float> w, n;
  scene.Read(0.0, scene.WristFor(0.0, a0, b0, rho), &w, &n);
  erm::FulcrumReset(cfg, &st, w, n, static_cast<float>(rho + first_error_mm));
  erm::FulcrumLockIn l;
  erm::FulcrumLockInBegin(cfg, &l, w, n);
  Vec3<double> w_end{};
  std::vector<double> times;
  for (int k = 1; k * kT <= duration + 1e-9; ++k) times.push_back(k * kT);
  times.insert(times.end(), extra_s.begin(), extra_s.end());
  std::sort(times.begin(), times.end());
  double t_prev = 0.0, along_sum = 0.0, weight_sum = 0.0;
  for (const double t : times) {
    const double dt = count_equally ? kT : t - t_prev;
    t_prev = t;
    const double b = beta_at(t), b_late = beta_at(t - kT);
    w_end = scene.WristFor(t, a0 + wiggle(t - kT), b_late, rho);
    scene.Read(t, w_end, &w, &n);
    const double hann = std::sin(kPi * t / duration) * std::sin(kPi * t / duration) * dt;
    const Vec3<double> n_true = erm::Scale(erm::Sub(w_end, scene.Fulcrum(t)), 1.0 / erm::Norm(erm::Sub(w_end, scene.Fulcrum(t))));
    along_sum += hann * erm::Dot(erm::Sub(scene.Fulcrum(t), scene.fulcrum0), n_true);
    weight_sum += hann;
    const Vec3<double> d1 = erm::OpticDirection(a0 + wiggle(t), b), d0 = erm::OpticDirection(a0, b);
    const Vec3<float> dn{static_cast<float>(d1.x - d0.x), static_cast<float>(d1.y - d0.y), static_cast<float>(d1.z - d0.z)};
    erm::FulcrumObserve(cfg, &st, w, n, erm::OpticDirection(static_cast<float>(a0), static_cast<float>(b)),
                        static_cast<float>(dt), erm::FulcrumMotion::kAcquiring);
    erm::FulcrumLockInSample(&l, w, n, dn, static_cast<float>(t / duration), static_cast<float>(dt), st.rho_mm);
  }
  const bool taken = erm::FulcrumLockInEnd(cfg, &l, &st, 1.0F);
  const Vec3<double> nd{n.x, n.y, n.z};
  const double rho_true_mean = erm::Dot(erm::Sub(w_end, scene.fulcrum0), nd);
  return {taken, st.rho_mm - rho_true_mean, st.sigma_along_mm, l.inconsistent, along_sum / weight_sum};
}

}  // namespace

TEST(ErmFulcrum, LockInFindsTheDepthWhileAMoveRunsAndThePatientBreathes) {
  // 0.4 deg of wiggle; breaths of 2.5-8 s up to 10 mm, vertical and lateral; first estimates
  // 60 mm off either way; a 6 deg beta move during the acquisition or none.  The depth found is
  // the window's weighted mean depth: with exact directions it is within 1.5 mm of the truth
  // about the mean fulcrum less the breath along the optic as the window weighs it (computed
  // from the scene; up to 4 mm for a 10 mm breath of 8 s, longer than the 6 s window).  Read
  // through 4096-count encoders the wiggle spans only a few counts, and their quantisation,
  // which follows the wiggle, biases D by a few per cent (7-9 mm here): the stated sigma must
  // cover it.
  const Vec3<double> dirs[] = {{0.0, 0.0, 1.0}, {0.0, 0.96, 0.29}};
  for (int counts : {0, 4096})
  for (const Vec3<double>& dir : dirs) {
    for (double amp : {0.0, 5.0, 10.0}) {
      for (double period : {2.5, 4.0, 8.0}) {
        for (double beta_move : {0.0, 6.0 * kDeg}) {
          for (double first : {-60.0, 60.0}) {
            Scene s;
            s.counts = counts;
            s.breath_dir = dir;
            s.breath_amp_mm = amp;
            s.breath_period_s = period;
            const LockInRun r = RunLockIn(s, first, 0.4 * kDeg, beta_move);
            // Against the depth the window weighs (the truth about the mean fulcrum less the
            // breath along the optic as the window weighs it).
            const double own = r.error_mm + r.window_along_mm;
            const double bound = counts == 0 ? 1.5 : 15.0;  // measured: -0.5..0.8 exact, -8.6..-7.1 quantised
            if (!r.taken || std::fabs(own) > bound) std::printf("lockin: counts %d dir %.2f amp %.0f period %.1f move %.0f first %.0f: taken %d error %.2f own %.2f sigma %.2f inconsistent %u\n", counts, dir.y, amp, period, beta_move / kDeg, first, r.taken, r.error_mm, own, r.sigma_mm, r.inconsistent);
            CHECK_TRUE(r.taken);
            CHECK_TRUE(std::fabs(own) <= bound);
            CHECK_TRUE(std::fabs(r.error_mm) <= 3.0 * r.sigma_mm);  // the uncertainty it states covers it
          }
        }
      }
    }
  }
}

TEST(ErmFulcrum, LockInWeighsItsSamplesByTimeSoThatExtraSamplesLeakNoBreath) {
  // The controller's PI samples every T and also at once when a command arrives; a few such
  // samples near the wiggle's peaks give the instrument a mean, and counted as samples (not as
  // time) the breath across the optic leaks through it into the depth (erm_sim: an "out" word
  // during the acquisition on a patient breathing 8.6 mm at 4.3 s put the depth 24 mm short).
  // Weighed by the time they stand for, the same samples change the depth by little.
  const std::vector<double> extra = {2.135, 3.135, 3.645, 4.135, 4.645, 5.135};  // 10 ms past a regular sample, near a peak
  double worst_time = 0.0, worst_counted = 0.0;
  for (double period : {3.0, 4.3, 6.0}) {
    for (double phase : {0.0, 1.5}) {
      Scene s;
      s.counts = 0;  // exact directions: the leak alone (the quantisation's bias is the test above's)
      s.breath_dir = {0.0, 0.96, 0.29};
      s.breath_amp_mm = 8.6;
      s.breath_period_s = period;
      s.breath_phase_rad = phase;
      const LockInRun plain = RunLockIn(s, 30.0, 0.4 * kDeg, 0.0);
      const LockInRun timed = RunLockIn(s, 30.0, 0.4 * kDeg, 0.0, extra);
      const LockInRun counted = RunLockIn(s, 30.0, 0.4 * kDeg, 0.0, extra, true);
      CHECK_TRUE(plain.taken && timed.taken);
      // Six extra samples, each at a peak of the wiggle, move the depth by up to 3.1 mm (the
      // trapezoidal rule's error on the uneven intervals; 1.6x that with each sample standing for
      // the interval before it); counted as samples, by 29-108 mm.
      DOUBLES_EQUAL(plain.error_mm, timed.error_mm, 3.5);
      worst_time = std::fmax(worst_time, std::fabs(timed.error_mm));
      if (counted.taken) worst_counted = std::fmax(worst_counted, std::fabs(counted.error_mm));
    }
  }
  std::printf("\nlock-in with extra samples: worst %.2f mm weighed by time, %.2f mm counted\n", worst_time, worst_counted);
  CHECK_TRUE(worst_time <= 3.0 + 0.1 * 8.6);
  CHECK_TRUE(worst_counted > 10.0 * worst_time);  // what the weighting removes
}

TEST(ErmFulcrum, LockInRefusesBadSamplesCountedAndChangesNothing) {
  erm::FulcrumLockIn l;
  const Vec3<float> w0{500.0F, 0.0F, 300.0F}, n0{-0.7F, 0.0F, 0.714F}, dn{0.0F, 0.001F, 0.0F};
  erm::FulcrumLockInBegin(cfg, &l, w0, n0);
  erm::FulcrumLockInSample(&l, w0, n0, dn, 0.1F, 0.06F, 200.0F);
  const erm::FulcrumLockIn before = l;
  const float nan = std::nanf("");
  erm::FulcrumLockInSample(&l, Vec3<float>{nan, 0.0F, 0.0F}, n0, dn, 0.2F, 0.06F, 200.0F);
  erm::FulcrumLockInSample(&l, w0, n0, Vec3<float>{0.0F, nan, 0.0F}, 0.2F, 0.06F, 200.0F);
  erm::FulcrumLockInSample(&l, w0, n0, dn, 0.2F, 0.0F, 200.0F);   // no time passed
  erm::FulcrumLockInSample(&l, w0, n0, dn, 0.2F, -0.06F, 200.0F);
  erm::FulcrumLockInSample(&l, w0, n0, dn, 0.2F, 0.06F, nan);
  CHECK_EQUAL(5u, static_cast<unsigned>(l.refused));
  CHECK_EQUAL(static_cast<unsigned>(before.samples), static_cast<unsigned>(l.samples));
  DOUBLES_EQUAL(before.whole.weights, l.whole.weights, 0.0);
  DOUBLES_EQUAL(before.held.dt_s, l.held.dt_s, 0.0);
}

TEST(ErmFulcrum, LockInRefusesAKnockDuringTheAcquisition) {
  // A 3 mm step of the fulcrum across the optic at 2 s, the patient otherwise still: the halves
  // disagree and the depth is not taken (the estimate keeps its first guess and its sigma).
  int refused = 0, cases = 0;
  for (double step : {2.0, 3.0, 5.0}) {
    for (double when : {1.5, 2.2, 4.0}) {
      Scene s;
      s.jump = {0.0, step, 0.0};
      s.jump_time_s = when;
      const LockInRun r = RunLockIn(s, 30.0, 0.4 * kDeg, 0.0);
      ++cases;
      if (!r.taken) {
        ++refused;
        CHECK_TRUE(r.inconsistent == 1);
      } else {
        CHECK_TRUE(std::fabs(r.error_mm) <= 3.0 * r.sigma_mm);  // if taken, honest about it
      }
    }
  }
  CHECK_TRUE(refused * 3 >= cases * 2);
}
