// RLS estimate of rho (section 3) on a simulated fulcrum: convergence from a 50 mm error,
// excitation gate, in/out tracking, outliers, reacquisition, covariance bounds.
#include <cmath>

#include "CppUTest/TestHarness.h"
#include "firmware/erm/erm_rls.hpp"

using erm::Vec3;

namespace {
// A deterministic noise source (LCG), uniform in [-1, 1].
struct Noise {
  uint32_t s = 12345;
  float Next() {
    s = s * 1664525u + 1013904223u;
    return static_cast<float>(s >> 8) / 8388608.0F - 1.0F;
  }
};

struct Scene {
  Vec3<double> fulcrum{700.0, 50.0, 150.0};
  // Sample with the optic at (alpha, beta) and the wrist centre rho from the fulcrum.
  void Sample(double alpha, double beta, double rho, Vec3<float>* w, Vec3<float>* n, float noise_mm = 0,
              Noise* gen = nullptr) const {
    const Vec3<double> nd = erm::OpticDirection(alpha, beta);
    const Vec3<double> wd = erm::Add(fulcrum, erm::Scale(nd, rho));
    *w = {static_cast<float>(wd.x), static_cast<float>(wd.y), static_cast<float>(wd.z)};
    if (gen != nullptr) {
      w->x += noise_mm * gen->Next();
      w->y += noise_mm * gen->Next();
      w->z += noise_mm * gen->Next();
    }
    *n = {static_cast<float>(nd.x), static_cast<float>(nd.y), static_cast<float>(nd.z)};
  }
};
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}  // namespace

TEST_GROUP(ErmRls) {
  erm::RhoRlsConfig cfg;
  erm::RhoRlsState st;
  Scene scene;
  Vec3<float> w, n;
};

TEST(ErmRls, ConvergesFrom50mmInitialErrorDuringAnAltitudeMove) {
  for (double err : {-50.0, 50.0}) {
    erm::RhoRlsReset(cfg, &st, static_cast<float>(200.0 + err));
    Noise gen;
    // Fig. 14's move: beta -48.1 -> -43.1 deg in 3 s, sampled every 60 ms (50 samples).
    for (int k = 0; k <= 50; ++k) {
      const double beta = (-48.1 + 5.0 * k / 50.0) * kDeg;
      scene.Sample(0.2, beta, 200.0, &w, &n, 0.02F, &gen);
      erm::RhoRlsObserve(cfg, &st, w, n);
    }
    DOUBLES_EQUAL(200.0, st.rho_mm, 1.0);
    CHECK(st.updates > 5);
    CHECK(st.p_mm2 < cfg.p_init_mm2);
    CHECK(st.p_mm2 >= cfg.p_min_mm2);
  }
}

TEST(ErmRls, ExactDataConvergesInAFewUpdates) {
  erm::RhoRlsReset(cfg, &st, 250.0F);
  for (int k = 0; k <= 40; ++k) {
    scene.Sample(0.1 + 0.01 * k, -0.8, 180.0, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
  }
  DOUBLES_EQUAL(180.0, st.rho_mm, 0.3);
}

TEST(ErmRls, NoRegressionWithoutExcitationButInOutMotionIsFollowed) {
  erm::RhoRlsReset(cfg, &st, 250.0F);  // true 200
  CHECK(erm::RhoRlsObserve(cfg, &st, (scene.Sample(0.3, -0.7, 200.0, &w, &n), w), n) == erm::RlsResult::kFirstSample);
  for (int k = 1; k <= 30; ++k) {  // pull out 30 mm along the optic: no turning, no information
    scene.Sample(0.3, -0.7, 200.0 + k, &w, &n);
    CHECK(erm::RhoRlsObserve(cfg, &st, w, n) == erm::RlsResult::kPredicted);
  }
  LONGS_EQUAL(0, st.updates);
  DOUBLES_EQUAL(cfg.p_init_mm2, st.p_mm2, 1e-3);  // forgetting never inflates P without data
  DOUBLES_EQUAL(280.0, st.rho_mm, 1e-2);          // the time update moved it by exactly 30 mm
  // Holding still: nothing changes.
  for (int k = 0; k < 10; ++k) erm::RhoRlsObserve(cfg, &st, w, n);
  DOUBLES_EQUAL(280.0, st.rho_mm, 1e-2);
  LONGS_EQUAL(0, st.updates);
}

TEST(ErmRls, TracksRhoThroughAnInsertionAfterConverging) {
  erm::RhoRlsReset(cfg, &st, 240.0F);
  double beta = -0.9, rho = 200.0;
  for (int k = 0; k < 40; ++k) {  // turn and insert at once
    beta += 0.005;
    rho -= 0.5;
    scene.Sample(0.0, beta, rho, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
  }
  DOUBLES_EQUAL(rho, st.rho_mm, 0.3);
}

TEST(ErmRls, RejectsASingleOutlier) {
  erm::RhoRlsReset(cfg, &st, 200.0F);
  double beta = -0.8;
  for (int k = 0; k < 30; ++k) {
    beta += 0.005;
    scene.Sample(0.0, beta, 200.0, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
  }
  const float before = st.rho_mm;
  beta += 0.005;
  scene.Sample(0.0, beta, 200.0, &w, &n);
  w.x += 4.0F;  // a 4 mm glitch of the wrist centre
  w.y -= 3.0F;
  CHECK(erm::RhoRlsObserve(cfg, &st, w, n) == erm::RlsResult::kOutlier);
  LONGS_EQUAL(1, st.outliers);
  for (int k = 0; k < 5; ++k) {
    beta += 0.005;
    scene.Sample(0.0, beta, 200.0, &w, &n);
    CHECK(erm::RhoRlsObserve(cfg, &st, w, n) != erm::RlsResult::kOutlier);
  }
  LONGS_EQUAL(1, st.outliers);
  DOUBLES_EQUAL(before, st.rho_mm, 0.2);
}

TEST(ErmRls, ReacquiresWhenTheFulcrumMoves) {
  erm::RhoRlsReset(cfg, &st, 200.0F);
  double beta = -0.8;
  for (int k = 0; k < 30; ++k) {
    beta += 0.005;
    scene.Sample(0.0, beta, 200.0, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
  }
  // The trocar slips 15 mm sideways (the patient moved): the old window never fits again.
  scene.fulcrum.x += 15.0;
  for (int k = 0; k < 40; ++k) {
    beta += 0.005;
    scene.Sample(0.0, beta, 200.0, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
  }
  CHECK(st.reacquisitions >= 1);
  DOUBLES_EQUAL(200.0, st.rho_mm, 1.0);
}

TEST(ErmRls, CovarianceStaysWithinBoundsAndEstimateWithinRange) {
  erm::RhoRlsReset(cfg, &st, 200.0F);
  double beta = -1.0;
  for (int k = 0; k < 500; ++k) {  // a long, richly exciting motion
    beta += (k / 50) % 2 == 0 ? 0.01 : -0.01;
    scene.Sample(0.0, beta, 200.0, &w, &n);
    erm::RhoRlsObserve(cfg, &st, w, n);
    CHECK(st.p_mm2 >= cfg.p_min_mm2 && st.p_mm2 <= cfg.p_max_mm2);
  }
  // Inconsistent data that would push the estimate beyond the plausible range is clamped.
  erm::RhoRlsReset(cfg, &st, 60.0F);
  scene.Sample(0.0, -0.8, 20.0, &w, &n);
  erm::RhoRlsObserve(cfg, &st, w, n);
  bool clamped = false;
  for (int k = 1; k < 10; ++k) {
    scene.Sample(0.0, -0.8 + 0.01 * k, 20.0, &w, &n);
    clamped |= erm::RhoRlsObserve(cfg, &st, w, n) == erm::RlsResult::kClamped;
  }
  CHECK(clamped);
  CHECK(st.rho_mm >= cfg.rho_min_mm);
  // NaN input is ignored.
  const float r = st.rho_mm;
  CHECK(erm::RhoRlsObserve(cfg, &st, Vec3<float>{NAN, 0, 0}, n) == erm::RlsResult::kNotFinite);
  DOUBLES_EQUAL(r, st.rho_mm, 0.0);
}
