#include <cmath>
#include <random>

#include "CppUTest/TestHarness.h"
#include "firmware/giru/giru_cube.hpp"

namespace {

giru::CubeConfig Test2Cube() {
  giru::CubeConfig c;
  c.min_m[0] = 0.08F;
  c.max_m[0] = 0.15F;
  c.min_m[1] = 0.10F;
  c.max_m[1] = 0.25F;
  return c;
}

// Nearest point of the box by brute force over a grid of the box (independent of the clamp).
void BruteNearest(const giru::CubeConfig& c, const float x[3], float out[3]) {
  double best = 1e9;
  const int n = 70;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= 20; ++k) {
        const double p[3] = {c.min_m[0] + (c.max_m[0] - c.min_m[0]) * i / n,
                             c.min_m[1] + (c.max_m[1] - c.min_m[1]) * j / n,
                             c.min_m[2] + (c.max_m[2] - c.min_m[2]) * k / 20.0};
        const double d = std::hypot(p[0] - x[0], p[1] - x[1], p[2] - x[2]);
        if (d < best) {
          best = d;
          for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(p[a]);
        }
      }
}

}  // namespace

TEST_GROUP(GiruCube){};

TEST(GiruCube, InsideIsFreeWithNoForce) {
  const giru::CubeConfig c = Test2Cube();
  giru::CubeState s;
  giru::CubeOutput o;
  const float x[3] = {0.12F, 0.2F, 0.0F};
  giru::CubeStep(c, &s, x, 1e-3F, &o);
  CHECK(o.mode == giru::CubeMode::kFree);
  for (int k = 0; k < 3; ++k) {
    DOUBLES_EQUAL(x[k], o.x_d_m[k], 0.0);
    DOUBLES_EQUAL(0.0, o.force_n[k], 0.0);
  }
  LONGS_EQUAL(0, s.switches);
}

TEST(GiruCube, OutsideProjectsToNearestBoxPointAndPushesBack) {
  const giru::CubeConfig c = Test2Cube();
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(0.0F, 0.35F);
  for (int n = 0; n < 30; ++n) {
    giru::CubeState s;
    giru::CubeOutput o;
    const float x[3] = {u(rng), u(rng), 0.0F};
    giru::CubeStep(c, &s, x, 1e-3F, &o);
    float ref[3];
    BruteNearest(c, x, ref);
    // Grid spacing 1-2 mm: the clamp must be at least as near as the best grid point.
    const double d_clamp = std::hypot(o.x_d_m[0] - x[0], o.x_d_m[1] - x[1], o.x_d_m[2] - x[2]);
    const double d_grid = std::hypot(ref[0] - x[0], ref[1] - x[1], ref[2] - x[2]);
    CHECK(d_clamp <= d_grid + 1e-7);
    for (int k = 0; k < 3; ++k) DOUBLES_EQUAL(ref[k], o.x_d_m[k], 2.2e-3);
    const bool outside = d_clamp > 0.0;
    CHECK(outside == (o.mode == giru::CubeMode::kAutomatic));
    if (outside) {
      // Spring on the penetration, pointing back inside (unless clipped).
      const double f = std::hypot(o.force_n[0], o.force_n[1], o.force_n[2]);
      const double expect = std::fmin(c.wall_stiffness_n_per_m * d_clamp, c.max_force_n);
      DOUBLES_EQUAL(expect, f, 1e-4);
      for (int k = 0; k < 3; ++k) CHECK(o.force_n[k] * (o.x_d_m[k] - x[k]) >= 0.0F);
    }
  }
}

TEST(GiruCube, NoChatterWhenHoveringAtAFace) {
  // The command dithers +-0.3 mm about the x = 0.15 face for 2000 periods: one switch in.
  const giru::CubeConfig c = Test2Cube();
  giru::CubeState s;
  giru::CubeOutput o;
  int raw_crossings = 0;
  bool was_out = false;
  for (int k = 0; k < 2000; ++k) {
    const float x[3] = {0.15F + 3e-4F * std::sin(0.37F * static_cast<float>(k)), 0.2F, 0.0F};
    giru::CubeStep(c, &s, x, 1e-3F, &o);
    const bool out = x[0] > 0.15F;
    if (out != was_out) ++raw_crossings;
    was_out = out;
  }
  CHECK(raw_crossings > 100);  // without hysteresis the flag would toggle this often
  LONGS_EQUAL(1, s.switches);
  CHECK(o.mode == giru::CubeMode::kAutomatic);
  // Inside by less than the band: stays automatic.
  for (int k = 0; k < 100; ++k) {
    const float x[3] = {0.15F - 0.5F * c.exit_band_m, 0.2F, 0.0F};
    giru::CubeStep(c, &s, x, 1e-3F, &o);
  }
  CHECK(o.mode == giru::CubeMode::kAutomatic);
  // Deeper than the band for N-1 periods: still automatic; the N-th releases.
  const float in[3] = {0.15F - 2.0F * c.exit_band_m, 0.2F, 0.0F};
  for (int k = 0; k < c.exit_periods - 1; ++k) giru::CubeStep(c, &s, in, 1e-3F, &o);
  CHECK(o.mode == giru::CubeMode::kAutomatic);
  giru::CubeStep(c, &s, in, 1e-3F, &o);
  CHECK(o.mode == giru::CubeMode::kFree);
  LONGS_EQUAL(2, s.switches);
}

TEST(GiruCube, ForceIsClipped) {
  const giru::CubeConfig c = Test2Cube();
  giru::CubeState s;
  giru::CubeOutput o;
  const float x[3] = {0.30F, 0.2F, 0.0F};  // 150 mm through the wall
  giru::CubeStep(c, &s, x, 1e-3F, &o);
  CHECK(o.force_limited);
  DOUBLES_EQUAL(-c.max_force_n, o.force_n[0], 1e-5);
}

TEST(GiruCube, ConfigValidation) {
  giru::CubeConfig c = Test2Cube();
  CHECK(giru::CubeConfigValid(c));
  c.max_m[0] = c.min_m[0];
  CHECK_FALSE(giru::CubeConfigValid(c));
  c = Test2Cube();
  c.min_m[2] = NAN;
  CHECK_FALSE(giru::CubeConfigValid(c));
}

// Eq. W1 checked by brute force: at d = u n (n + 1) / 2 the braking step is n u, and the
// steps n u, (n - 1) u, ..., u summed one by one (double, independent of the closed form)
// cover exactly d; below d = u the step is d itself (never past the face).
TEST(GiruCube, BrakingStepStopsAtTheFace) {
  const giru::CubeConfig c = Test2Cube();
  const double u = static_cast<double>(c.braking_m_s2) * 1e-6;  // a T^2 at 1 kHz
  for (int n : {1, 3, 10, 40}) {
    const double d = u * n * (n + 1) / 2.0;
    double covered = 0;
    for (int k = n; k >= 1; --k) covered += k * u;
    DOUBLES_EQUAL(d, covered, 1e-15);
    giru::ApproachState s;
    const float start[3] = {static_cast<float>(0.15 - d), 0.2F, 0.0F};
    giru::ApproachReset(&s, start);
    s.step_m[0] = 1.0F;  // arriving fast: only W4 limits the step
    const float target[3] = {0.15F, 0.2F, 0.0F};
    float out[3];
    giru::ApproachStep(c, &s, target, 1e-3F, out);
    DOUBLES_EQUAL(n * u, static_cast<double>(out[0]) - start[0], 2e-8);
  }
  giru::ApproachState s;
  const float start[3] = {0.15F - 2e-6F, 0.2F, 0.0F};
  giru::ApproachReset(&s, start);
  s.step_m[0] = 1.0F;
  const float target[3] = {0.15F, 0.2F, 0.0F};
  float out[3];
  giru::ApproachStep(c, &s, target, 1e-3F, out);
  DOUBLES_EQUAL(0.15, out[0], 1e-8);
}

TEST(GiruCube, ApproachIsTheIdentityForAHandInFreeSpace) {
  // A circle well inside the box, its speed ramped up to 0.25 m/s over 0.5 s (0.5 m/s^2
  // tangential, 1.25 m/s^2 centripetal, both < a): the filter returns the target.
  giru::CubeConfig c;
  giru::ApproachState s;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    const double a = t < 0.5 ? 5.0 * t * t : 1.25 + 5.0 * (t - 0.5);  // rad, r = 0.05 m
    const float x[3] = {static_cast<float>(0.16 + 0.05 * std::cos(a)),
                        static_cast<float>(0.27 + 0.05 * std::sin(a)), 0.0F};
    float out[3];
    CHECK_FALSE(giru::ApproachStep(c, &s, x, 1e-3F, out) && k > 0);
    for (int i = 0; i < 3; ++i) worst = std::fmax(worst, std::fabs(out[i] - x[i]));
  }
  CHECK(worst < 1e-7);
}

// The step changes by at most u, except the last step onto a face, which W1's min(d, .)
// shortens by up to u / 8 more (s in [u, 2u] leaves d' = s (s - u) / (2u) < s - u).  The
// 5e-8 m is float round-off of positions near 0.2 m.
constexpr float kStepChangeBound = 1.125F;

TEST(GiruCube, ApproachNeverLeavesTheBoxAndBoundsTheAcceleration) {
  // Random commands, jumps included, projected by the rule base and filtered: the output
  // stays in the box and its step changes by at most a T^2 per axis and period.
  const giru::CubeConfig c = Test2Cube();
  giru::CubeState cs;
  giru::ApproachState s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u01(0.0F, 0.35F);
  float x[3] = {0.12F, 0.2F, 0.0F};
  float last[3], last_step[3] = {0, 0, 0};
  const float u = c.braking_m_s2 * 1e-6F;
  for (int k = 0; k < 20000; ++k) {
    if (k % 400 == 0) {
      x[0] = u01(rng);
      x[1] = u01(rng);
    }
    giru::CubeOutput o;
    giru::CubeStep(c, &cs, x, 1e-3F, &o);
    float out[3];
    giru::ApproachStep(c, &s, o.x_d_m, 1e-3F, out);
    for (int i = 0; i < 3; ++i) {
      CHECK(out[i] >= c.min_m[i] - 1e-7F && out[i] <= c.max_m[i] + 1e-7F);
      if (k > 0) {
        const float step = out[i] - last[i];
        CHECK(std::fabs(step - last_step[i]) <= kStepChangeBound * u + 5e-8F);
        last_step[i] = step;
      }
      last[i] = out[i];
    }
  }
}
